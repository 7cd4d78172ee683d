"""Tests of recurrence.cli.scan: the tidy table as text, CSV and JSON."""

from __future__ import annotations

import csv
import io
import json
from fractions import Fraction
from pathlib import Path

import pytest

from recurrence.cli import main
from recurrence.cli.scan import CSV_COLUMNS, EXACT_COLUMNS
from recurrence.model import Ring
from recurrence.tables import scan


def test_scan_compares_rules_side_by_side(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["scan", "--sites", "4", "--booths", "1", "--vmax", "2", "--t-wait", "0", "--rule", "tollbooth,fi",
            "--compare", "--quiet"]
    assert main(argv) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "N = 4, booths at [0], V_max = 2, t_wait = 0"
    assert lines[1].split() == ["n", "rho", "tollbooth", "<V>", "(ensemble)", "fi", "<V>", "(ensemble)"]
    # one car: 0 -> 2 -> 0 (b = 4, then 2), <V> = 2 under both rules; two cars: every state reaches a cycle of
    # period 2 on which each car moves one site a step (<V> = 1 under both rules); three cars: fi moves only
    # the car with the empty site ahead (1/3), the green wave moves the whole cluster one site (1); a full
    # ring stays
    assert [line.split() for line in lines[2:]] == [
        ["1", "1/4", "2", "2", "2", "2"], ["2", "1/2", "1", "1", "1", "1"], ["3", "3/4", "1", "1", "1/3", "1/3"],
        ["4", "1", "0", "0", "0", "0"]]


SCAN = ["scan", "--sites", "6,8", "--booths", "2", "--vmax", "2", "--t-wait", "1", "--quiet"]


def test_csv_has_a_float_column_beside_each_exact_one_and_lists_as_json_arrays(
    capsys: pytest.CaptureFixture[str], tmp_path: Path,
) -> None:
    out = tmp_path / "scan.csv"
    assert main([*SCAN, "--csv", str(out)]) == 0
    assert capsys.readouterr() == ("", f"wrote 32 rows to {out}\n")  # the message on stderr, not among results
    rows = list(csv.DictReader(out.open()))
    assert list(rows[0]) == list(CSV_COLUMNS) and len(rows) == 32
    for row in rows:
        assert json.loads(row["booth_sites"]) == [0, int(row["sites"]) // 2]
        for name in EXACT_COLUMNS:
            assert (row[name] == "") == (row[f"{name}_float"] == "")
            if row[name]:
                assert float(row[f"{name}_float"]) == float(Fraction(row[name]))


def test_csv_matches_the_pandas_frame(capsys: pytest.CaptureFixture[str]) -> None:
    pd = pytest.importorskip("pandas")
    assert main([*SCAN, "--csv", "-"]) == 0
    frame = pd.read_csv(io.StringIO(capsys.readouterr().out), keep_default_na=False, dtype=str)
    want = scan([Ring.uniform(n, 2, 2, 1) for n in (6, 8)]).to_pandas()
    assert list(frame.columns) == list(want.columns)
    for name in EXACT_COLUMNS:
        assert [float(x) if x else None for x in frame[f"{name}_float"]] == \
            [None if v is None or v != v else float(v) for v in want[f"{name}_float"]]
