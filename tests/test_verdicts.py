"""Tests of recurrence.verify.verdicts and the words the report shows for them: one spelling of each
status in the table, the JSON and the Markdown report; records that print readably."""

from __future__ import annotations

import json
import re

import pytest

from recurrence.claims import claim
from recurrence.model import Ring, format_state
from recurrence.verify import Grid, SampledGrid, Verdicts, verify
from recurrence.verify.report import verdicts_markdown, verdicts_table
from recurrence.verify.verdicts import STATUSES

EXHAUSTIVE = (Grid(max_sites=6, vmax=(2,), t_wait=(1,), max_states=30), ["lemma2", "continuity", "prop3", "theorem1"])
"""Sectors above 30 states skipped: lemma2 fails, continuity holds, prop3 is unchecked, theorem1 incomplete."""

SAMPLED = (SampledGrid(sites=(20,), spacing=(5,), vmax=(2,), t_wait=(1,), samples=8, max_steps=6),
           ["lemma2", "prop4_flux", "theorem1_ensemble", "theorem1"])
"""lemma2 refuted, theorem1_ensemble unchecked, and the others incomplete or without a counterexample."""


def _table_words(v: Verdicts) -> dict[str, str]:
    """Each claim's verdict word in the terminal table, read from the row by the column of the header."""
    lines = verdicts_table(v, diagrams=False).splitlines()
    head = next(line for line in lines if line.startswith("claim "))
    start = head.index("verdict")
    ends = [m.start() for m in re.finditer(r"(fails|refuted) up to", head)]
    end = ends[0] if ends else None
    rows = lines[lines.index(head) + 1:]
    rows = rows[:rows.index("")] if "" in rows else rows  # the table ends at the first blank line
    return {line.split()[0]: line[start:end].strip() for line in rows}


def _markdown_words(v: Verdicts) -> dict[str, str]:
    rows = [line.split(" | ") for line in verdicts_markdown(v).splitlines() if line.startswith("| `")]
    return {row[0].strip("| `"): row[-2].strip("*") for row in rows}


@pytest.mark.parametrize("case", [EXHAUSTIVE, SAMPLED], ids=["exhaustive", "sampled"])
def test_each_status_is_spelled_alike_in_table_json_and_markdown(case: tuple[object, list[str]]) -> None:
    grid, names = case
    v = verify(grid, names)  # type: ignore[arg-type]
    statuses = {name: entry["status"] for name, entry in json.loads(v.to_json())["claims"].items()}
    assert _table_words(v) == statuses == _markdown_words(v)
    assert set(statuses.values()) <= set(STATUSES[v.mode])
    assert len(set(statuses.values())) >= 3  # the words of several statuses are compared, not one
    if v.mode == "exhaustive":
        assert set(statuses.values()) == set(STATUSES["exhaustive"])


def test_the_report_names_the_grid_in_words_and_the_witness_its_diagram_follows() -> None:
    v = verify(Grid(max_sites=5, vmax=(2,), t_wait=(1,)), ["lemma2"])
    text, md = verdicts_table(v), verdicts_markdown(v)
    assert "{" not in md.splitlines()[2] and md.splitlines()[2].startswith("grid: N = 1..5, every K | N")
    group = next(g for g, t in v["lemma2"].groups.items() if t.witness is v["lemma2"].witness)
    listed = f"smallest witness, {group}: "
    assert listed in text and f"orbit of the smallest witness, {group} (the one listed for that group):" in text
    assert f"The orbit of the smallest witness, {group} (the one listed for that group):" in md


def test_a_verdict_prints_its_witness_state_in_text_notation() -> None:
    v = verify(Grid(max_sites=5, vmax=(2,), t_wait=(1,)), ["lemma2", "prop1"])
    w = v["lemma2"].witness
    assert w is not None and w.state is not None
    shown = repr(v["lemma2"])
    assert shown.startswith("Verdict(lemma2: failed, 1 of ") and format_state(w.ring, w.state) in shown
    assert "State(" not in shown and "cells=" not in shown
    assert repr(v["prop1"]).startswith("Verdict(prop1: held, ") and str(Ring) not in repr(v["prop1"])
    assert repr(claim("prop1")) not in repr(v["prop1"])
