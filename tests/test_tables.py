"""Tests of recurrence.tables and ``recurrence scan``: rows against orbits of every state, CSV, JSON, pandas."""

from __future__ import annotations

import csv
import io
import json
from collections import Counter
from fractions import Fraction
from pathlib import Path

import pytest

from recurrence.cli import main
from recurrence.errors import MemoryLimitError
from recurrence.indexing import StateIndex
from recurrence.model import Ring
from recurrence.orbits import analyze_orbit
from recurrence.tables import COLUMNS, scan
from recurrence.theorem import ring_theorem_speed

RINGS = [Ring.uniform(6, 2, vmax=2, t_wait=1), Ring.uniform(5, 1, vmax=3, t_wait=0), Ring(6, (0, 1), 2, 2)]


def _naive(ring: Ring, cars: int) -> Counter[tuple[int, Fraction | None, int]]:
    """(period, <V>, basin size) of every attractor, from the orbit of every state."""
    index = StateIndex(ring, cars)
    basins: Counter[frozenset[object]] = Counter()
    speed: dict[frozenset[object], tuple[int, Fraction | None]] = {}
    for i in range(index.size):
        orbit = analyze_orbit(ring, index.unrank(i))
        key = frozenset(orbit.cycle)
        basins[key] += 1
        speed[key] = (orbit.period, orbit.mean_speed)
    return Counter((*speed[k], basins[k]) for k in basins)


@pytest.mark.parametrize("ring", RINGS, ids=str)
def test_rows_equal_the_orbits_of_every_state(ring: Ring) -> None:
    table = scan(ring)
    for cars in range(1, ring.sites + 1):
        rows = [r for r in table if r.cars == cars]
        assert Counter((r.period, r.mean_speed, r.basin_size) for r in rows) == _naive(ring, cars)
        size = StateIndex(ring, cars).size
        assert sum(r.basin_size for r in rows) == size
        mean = sum((r.basin_size * (r.mean_speed or 0) for r in rows), Fraction(0)) / size
        assert {r.ensemble_mean_speed for r in rows} == {mean}
        assert {r.prediction for r in rows} == {ring_theorem_speed(ring, cars)}
        assert all(r.flux == Fraction(cars, ring.sites) * (r.mean_speed or 0) for r in rows)


def test_csv_and_json_carry_exact_values() -> None:
    table = scan(RINGS[0], [2, 3])
    rows = list(csv.DictReader(io.StringIO(table.to_csv())))
    assert tuple(rows[0]) == COLUMNS and len(rows) == len(table)
    assert [Fraction(r["mean_speed"]) for r in rows] == [r.mean_speed for r in table]
    data = json.loads(table.to_json())
    assert data["columns"] == list(COLUMNS) and data["rows"][0]["density"] == "1/3"
    assert all(isinstance(v, (str, int, list)) for row in data["rows"] for v in row.values())


def test_to_pandas_has_exact_and_float_columns() -> None:
    pytest.importorskip("pandas")
    frame = scan(RINGS[0], [3]).to_pandas()
    assert frame["mean_speed"].tolist() == [r.mean_speed for r in scan(RINGS[0], [3])]
    assert frame["mean_speed_float"].tolist() == [float(x) for x in frame["mean_speed"]]
    assert list(frame.columns[:9]) == ["sites", "booth_sites", "vmax", "t_wait", "rule", "cars", "density",
                                       "density_float", "period"]


def test_refuses_up_front_what_would_not_fit() -> None:
    with pytest.raises(MemoryLimitError, match=r"largest sector S\(6, 4\).*nothing was computed"):
        scan(RINGS[0], max_memory=1024)


@pytest.mark.parametrize(("rings", "cars", "message"), [
    ([], None, "at least one Ring"),
    ([RINGS[0]], [-1], "car counts must be integers"),
    (["ring"], None, "at least one Ring"),
])
def test_bad_arguments(rings: list[Ring], cars: list[int] | None, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        scan(rings, cars)


def test_cli_csv_file_and_table(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    out = tmp_path / "scan.csv"
    argv = ["scan", "--sites", "6,8", "--booths", "2", "--vmax", "2", "--t-wait", "1", "--quiet"]
    assert main([*argv, "--csv", str(out)]) == 0
    assert "wrote" in capsys.readouterr().err
    rows = list(csv.DictReader(out.open()))
    assert {r["sites"] for r in rows} == {"6", "8"} and all(r["prediction"] for r in rows)
    assert main([*argv, "--cars", "3"]) == 0
    text = capsys.readouterr().out.splitlines()
    assert text[0].split("\t") == list(COLUMNS) and len(text) > 1
    assert main(["scan", "--sites", "6", "--booths", "4", "--vmax", "2", "--t-wait", "1"]) == 2
    assert "does not divide" in capsys.readouterr().err


@pytest.mark.parametrize(("rings", "cars", "message"), [
    ([Ring.uniform(10, 2, 2, 1)], [3, 70], "cars 70 is more than the 10 sites of the ring"),
    ([Ring.uniform(10, 2, 2, 1)], [11], "cars 11 is more than the 10 sites of the ring"),
    ([Ring.uniform(4, 1, 2, 1), Ring.uniform(6, 2, 2, 1)], [2, 7], "cars 7 is more than the 6 sites of the largest"),
])
def test_scan_refuses_car_counts_no_ring_has(rings: list[Ring], cars: list[int], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        scan(rings, cars)


def test_scan_leaves_out_on_each_ring_the_counts_above_its_sites() -> None:
    small, large = Ring.uniform(4, 1, 2, 1), Ring.uniform(6, 2, 2, 1)
    table = scan([small, large], [2, 5])
    assert {(r.sites, r.cars) for r in table} == {(4, 2), (6, 2), (6, 5)}
