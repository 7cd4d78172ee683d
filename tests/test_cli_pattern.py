"""Tests of recurrence.cli.pattern: each car count's row, as text and as the pattern result's own JSON."""

from __future__ import annotations

import pytest

from recurrence.exploration import explore
from recurrence.model import Ring
from recurrence.patterns import check_pattern
from tests.cli_runs import EXAMPLE, run_json


def test_pattern_json_is_each_results_record_with_survives(capsys: pytest.CaptureFixture[str]) -> None:
    data = run_json(capsys, ["pattern", *EXAMPLE, "--pattern", "[1]01", "--cars", "3", "--json", "--quiet"])
    record = check_pattern(explore(Ring.uniform(12, 2, vmax=3, t_wait=2), 3), "[1]01").to_dict(exact=True)
    assert data["results"] == [{**record, "survives": record["matching"] > 0 and record["absent_from"] is None}]
    assert data["pattern"] == "[1]01" and data["ring"] == record["ring"]
