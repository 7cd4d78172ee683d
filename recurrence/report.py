"""Verdict tables: the terminal table and the Markdown report of :class:`~recurrence.sweep.Verdicts`."""

from __future__ import annotations

from recurrence.records import Witness
from recurrence.sweep import GROUPS, Grid, Tally, Verdict, Verdicts, witness_diagram

__all__ = ["verdicts_markdown", "verdicts_table"]

_WORD = {"held": "held", "failed": "FAILS", "unchecked": "UNCHECKED"}


def _cell(t: Tally) -> str:
    if t.checked == 0:
        return "-"
    return f"{t.failed}/{t.checked}" if t.failed else f"ok {t.checked}"


def _witness_line(w: Witness) -> str:
    r = w.ring
    cars = "" if w.cars is None else f", n = {w.cars}"
    state = "" if w.state is None else f": {w.to_json()['state']}"
    return f"N = {r.sites}, booths {list(r.booths)}, V_max = {r.vmax}, t_wait = {r.t_wait}{cars}{state}"


def _grid_lines(grid: Grid) -> list[str]:
    return [f"grid: N = {grid.min_sites}..{grid.max_sites}, every K | N, V_max {list(grid.vmax)}, "
            f"t_wait {list(grid.t_wait)}, n = 1..N, sectors above {grid.max_states:,} states skipped",
            "cases per piece of Theorem 1: " + ", ".join(f"{k} {v}" for k, v in grid.regime_counts().items())]


def _upto(v: Verdict) -> str:
    return f"N = {v.total.largest_failing_sites}" if v.status == "failed" else ""


def verdicts_table(verdicts: Verdicts, *, diagrams: bool = True) -> str:
    """The terminal table: one row per claim, failures as ``failed/checked`` overall and per group,
    then each unchecked claim with the reason and each failed claim with its smallest witnesses.

    >>> from recurrence.sweep import verify
    >>> print(verdicts_table(verify(Grid(max_sites=3, vmax=(2,), t_wait=(0,)), ["prop2"])))
    grid: N = 1..3, every K | N, V_max [2], t_wait [0], n = 1..N, sectors above 250,000 states skipped
    cases per piece of Theorem 1: a1 3, a2 1, a3 2, a4 5
    claim              all        L=1        L<=Vmax    L>Vmax     skipped  verdict   fails up to
    prop2              -          -          -          -          -        UNCHECKED
    <BLANKLINE>
    prop2 unchecked: no case of the grid meets its hypothesis (pieces c2 and c3)
    """
    width = max([18, *(len(n) + 1 for n in verdicts)])
    head = (f"{'claim':<{width}} {'all':<10} " + " ".join(f"{g:<10}" for g in GROUPS)
            + f" {'skipped':<8} {'verdict':<9} fails up to")
    lines = [*_grid_lines(verdicts.grid), head]
    for name, v in verdicts.items():
        cells = " ".join(f"{_cell(v.groups.get(g, Tally())):<10}" for g in GROUPS)
        skipped = str(v.total.skipped) if v.total.skipped else "-"
        lines.append(f"{name:<{width}} {_cell(v.total):<10} {cells} {skipped:<8} {_WORD[v.status]:<9} "
                     f"{_upto(v)}".rstrip())
    for name, v in verdicts.items():
        if v.status == "unchecked":
            lines += ["", f"{name} unchecked: {v.reason}"]
    for name, v in verdicts.items():
        if v.status != "failed":
            continue
        lines += ["", f"{name} fails: {v.claim.precise}"]
        for g in GROUPS:
            t = v.groups.get(g, Tally())
            if t.witness is not None:
                lines.append(f"  smallest witness, {g}: {_witness_line(t.witness)}")
                lines.append(f"    {t.witness.note}")
        diagram = witness_diagram(v.witness) if (v.witness is not None and diagrams) else None
        if diagram:
            lines.append("  orbit of the smallest witness:")
            lines.extend("    " + row for row in diagram.splitlines())
    return "\n".join(lines)


def verdicts_markdown(verdicts: Verdicts) -> str:
    """The same verdicts as a Markdown report.

    >>> from recurrence.sweep import verify
    >>> print(verdicts_markdown(verify(Grid(max_sites=4, vmax=(2,), t_wait=(0,)), ["lemma3"])).splitlines()[8])
    | `lemma3` | 1/23 | 1/10 | ok 6 | ok 7 | 0 | **fails** | N = 4 |
    """
    grid = verdicts.grid
    out = ["# recurrence verify", "", f"Grid: `{grid.as_json()}`", "",
           "Cells: failed/checked (ring, car count) cases, or ok with the number checked.", "",
           "| claim | all | " + " | ".join(GROUPS) + " | skipped | verdict | fails up to |",
           "|---|---|" + "---|" * len(GROUPS) + "---|---|---|"]
    for name, v in verdicts.items():
        cells = " | ".join(_cell(v.groups.get(g, Tally())) for g in GROUPS)
        word = {"held": "held", "failed": "**fails**", "unchecked": "**unchecked**"}[v.status]
        out.append(f"| `{name}` | {_cell(v.total)} | {cells} | {v.total.skipped} | {word} | {_upto(v)} |")
    for name, v in verdicts.items():
        if v.status == "unchecked":
            out += ["", f"## `{name}` is unchecked", "", f"{v.reason}."]
        if v.status != "failed":
            continue
        out += ["", f"## `{name}` fails", "", f"> {v.claim.quote}", "", f"Checked as: {v.claim.precise}.", ""]
        for g in GROUPS:
            t = v.groups.get(g, Tally())
            if t.witness is not None:
                out.append(f"- smallest witness, {g} ({t.failed} of {t.checked} failed): "
                           f"{_witness_line(t.witness)} — {t.witness.note}")
        diagram = witness_diagram(v.witness) if v.witness is not None else None
        if diagram:
            out += ["", "```", diagram, "```"]
    return "\n".join(out) + "\n"
