"""Verdict tables: the terminal table, the Markdown report and the JSON of ``recurrence verify``."""

from __future__ import annotations

from typing import Any

from recurrence.claims import CLAIMS
from recurrence.verify import GROUPS, Grid, Tally, Verdict, witness_diagram

__all__ = ["verdicts_json", "verdicts_markdown", "verdicts_table"]


def _cell(t: Tally) -> str:
    if t.checked == 0:
        return "-"
    return f"{t.failed}/{t.checked}" if t.failed else f"ok {t.checked}"


def _witness_line(w: dict[str, Any]) -> str:
    cars = "" if w["cars"] is None else f", n = {w['cars']}"
    state = "" if w["state"] is None else f": {w['state']}"
    return (f"N = {w['sites']}, booths {w['booth_sites']}, V_max = {w['vmax']}, t_wait = {w['t_wait']}"
            f"{cars}{state}")


def verdicts_table(verdicts: dict[str, Verdict], grid: Grid, *, diagrams: bool = True) -> str:
    """The terminal table: one row per claim, failures as ``failed/checked`` overall and per group.

    >>> from recurrence.verify import verdicts
    >>> print(verdicts_table(verdicts([], ["prop1"]), Grid(max_sites=3)).splitlines()[3])
    prop1              -          -          -          -          -          held
    """
    head = (f"{'claim':<18} {'all':<10} " + " ".join(f"{g:<10}" for g in GROUPS)
            + f" {'skipped':<8} {'verdict':<7} fails up to")
    lines = [f"grid: N = {grid.min_sites}..{grid.max_sites}, every K | N, V_max {list(grid.vmax)}, "
             f"t_wait {list(grid.t_wait)}, n = 1..N, sectors above {grid.max_states:,} states skipped",
             "cases per piece of Theorem 1: " + ", ".join(f"{k} {v}" for k, v in grid.regime_counts().items()),
             head]
    for name, v in verdicts.items():
        cells = " ".join(f"{_cell(v.groups.get(g, Tally())):<10}" for g in GROUPS)
        skipped = str(v.total.skipped) if v.total.skipped else "-"
        upto = "" if v.held else f"N = {v.total.largest_failing_sites}"
        lines.append(f"{name:<18} {_cell(v.total):<10} {cells} {skipped:<8} "
                     f"{'held' if v.held else 'FAILS':<7} {upto}".rstrip())
    for name, v in verdicts.items():
        if v.held:
            continue
        lines.append("")
        lines.append(f"{name} fails: {CLAIMS[name].precise}")
        for g in GROUPS:
            t = v.groups.get(g, Tally())
            if t.witness is not None:
                lines.append(f"  smallest witness, {g}: {_witness_line(t.witness)}")
                lines.append(f"    {t.witness['note']}")
        w = v.total.witness
        diagram = witness_diagram(w) if (w is not None and diagrams) else None
        if diagram:
            lines.append("  orbit of the smallest witness:")
            lines.extend("    " + row for row in diagram.splitlines())
    return "\n".join(lines)


def verdicts_markdown(verdicts: dict[str, Verdict], grid: Grid) -> str:
    """The same verdicts as a Markdown report."""
    out = ["# recurrence verify", "", f"Grid: `{grid.as_json()}`", "",
           "Cells: failed/checked (ring, car count) cases, or ok with the number checked.", "",
           "| claim | all | " + " | ".join(GROUPS) + " | skipped | verdict | fails up to |",
           "|---|---|" + "---|" * len(GROUPS) + "---|---|---|"]
    for name, v in verdicts.items():
        cells = " | ".join(_cell(v.groups.get(g, Tally())) for g in GROUPS)
        upto = "" if v.held else f"N = {v.total.largest_failing_sites}"
        out.append(f"| `{name}` | {_cell(v.total)} | {cells} | {v.total.skipped} | "
                   f"{'held' if v.held else '**fails**'} | {upto} |")
    for name, v in verdicts.items():
        if v.held:
            continue
        out += ["", f"## `{name}` fails", "", f"> {CLAIMS[name].quote}", "", f"Checked as: {CLAIMS[name].precise}.", ""]
        for g in GROUPS:
            t = v.groups.get(g, Tally())
            if t.witness is not None:
                out.append(f"- smallest witness, {g} ({t.failed} of {t.checked} failed): "
                           f"{_witness_line(t.witness)} — {t.witness['note']}")
        w = v.total.witness
        diagram = witness_diagram(w) if w is not None else None
        if diagram:
            out += ["", "```", diagram, "```"]
    return "\n".join(out) + "\n"


def verdicts_json(verdicts: dict[str, Verdict], grid: Grid) -> dict[str, Any]:
    """``{"claims": {name: {"checked", "failed", "skipped", "witness", "groups"}}, "grid": …}``."""
    claims = {}
    for name, v in verdicts.items():
        data = v.as_json()
        for part in [data, *data["groups"].values()]:
            w = part["witness"]
            if w is not None:
                diagram = witness_diagram(w)
                w["diagram"] = None if diagram is None else diagram.splitlines()
        claims[name] = data
    return {"claims": claims, "grid": grid.as_json()}
