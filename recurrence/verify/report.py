"""Verdict tables: the terminal table and the Markdown report of :class:`~recurrence.verify.verdicts.Verdicts`.

A leaf: the command line calls it, nothing of the sweep imports it.  Each status
is spelled as the JSON spells it (:data:`~recurrence.verify.verdicts.STATUSES`),
in the table, the Markdown report (bold when it is not a clean one) and the
sentences after them.  Whatever a table shows that was read from a results store
or a claims file (a witness note, a claim's sentences) has its control
characters escaped (:func:`recurrence._text.printable`)."""

from __future__ import annotations

import os
import shlex

from recurrence._text import printable
from recurrence.records import Witness
from recurrence.verify.grid import GROUPS
from recurrence.verify.verdicts import DIAGRAM_SITES, Tally, Verdict, Verdicts, witness_diagram
from recurrence.verify.witness_files import ring_words, waits_words, witness_file

__all__ = ["FOLD", "sampled_markdown", "sampled_table", "verdicts_markdown", "verdicts_table"]

_CLEAN = ("held", "no counterexample")
"""Statuses the Markdown report writes plain; the others are bold (the same word)."""

_EXPLAINED = ("unchecked", "incomplete")
"""Statuses whose reason follows the table: what was not checked."""

FOLD = 100
"""States longer than this many characters are folded (or written to a file) in the sampled table."""


def _cell(t: Tally) -> str:
    if t.checked == 0:
        return "-"
    return f"{t.failed}/{t.checked}" if t.failed else f"ok {t.checked}"


def _witness_line(w: Witness) -> str:
    r = w.ring
    cars = "" if w.cars is None else f", n = {w.cars}"
    state = "" if w.state is None else f": {w.to_dict()['state']}"
    return f"N = {r.sites}, booths {list(r.booths)}, V_max = {r.vmax}, {waits_words(r)}{cars}{state}"


def _replay(w: Witness, source: str) -> str:
    """The command that replays a witness's orbit, its rule and per-booth waits included.

    >>> from recurrence.model import Ring
    >>> _replay(Witness(Ring(6, (0, 3), 2, (1, 0), rule="fi"), 2, None, ""), "--state-file w.txt")
    'recurrence orbit --sites 6 --booths 2 --vmax 2 --t-wait 1,0 --rule fi --state-file w.txt'
    """
    r = w.ring
    booths = f"--booths {len(r.booths)}" if r.is_uniform and (not r.booths or r.booths[0] == 0) \
        else "--booth-sites " + ",".join(map(str, r.booths))
    waits = str(r.t_wait) if r.equal_waits else ",".join(map(str, r.waits))
    rule = "" if r.rule == "tollbooth" else f" --rule {r.rule}"
    return f"recurrence orbit --sites {r.sites} {booths} --vmax {r.vmax} --t-wait {waits}{rule} {source}"


def _fold(text: str, indent: str) -> list[str]:
    return [indent + text[i:i + FOLD] for i in range(0, len(text), FOLD)]


def _sampled_witness(name: str, g: str, w: Witness, witness_dir: str | os.PathLike[str] | None) -> list[str]:
    """The lines of one sampled witness: the ring, the state (inline, folded or in a file), the note, a replay."""
    data = w.to_dict()
    state, start = data["state"], data["start"]
    lines = [f"  smallest witness, {g}: {ring_words(w)}" + (f": {state}" if len(state) <= FOLD else "")]
    pairs = [("state", state, False)] + ([("start", start, True)] if start != state else [])
    sources = []
    for what, text, is_start in pairs:
        if len(text) <= FOLD:
            sources.append(f'--state "{text}"')
            if is_start:
                lines.append(f"    its orbit from: {text}")
        elif witness_dir is not None:
            path = witness_file(w, name, witness_dir, start=is_start)
            sources.append(f"--state-file {shlex.quote(str(path))}")
            lines.append(f"    {what} ({len(w.state.cells) if w.state else 0} sites) written to {path}")
        else:
            lines.append(f"    {what}, folded every {FOLD} characters:")
            lines.extend(_fold(text, "      "))
    lines.append(f"    {w.note}")
    if sources:
        lines.append(f"    replay: {_replay(w, sources[-1])}")
    return lines


def _name_width(verdicts: Verdicts) -> int:
    """The width of the claim column: every name and a space, at least 18."""
    return max([18, *(len(n) + 1 for n in verdicts)])


def _unchecked_lines(verdicts: Verdicts) -> list[str]:
    return [line for name, v in verdicts.items() if v.status in _EXPLAINED
            for line in ("", f"{name} {v.status}: {v.reason}")]


def _unchecked_section(name: str, v: Verdict) -> list[str]:
    return ["", f"## `{name}` is {v.status}", "", f"{v.reason}."] if v.status in _EXPLAINED else []


def _smallest_group(v: Verdict) -> str:
    """The spacing group whose listed witness is the verdict's smallest one."""
    return next((g for g in GROUPS if v.groups.get(g, Tally()).witness is v.witness), "")


def _orbit_title(v: Verdict) -> str:
    """What the diagram follows: the smallest witness, named by its group as it is listed above.

    >>> from recurrence.claims import claim
    >>> from recurrence.model import Ring, parse_state
    >>> ring = Ring.uniform(5, 1, vmax=2, t_wait=1)
    >>> t = Tally(1, 1, witness=Witness(ring, 3, parse_state(ring, "[1]0101"), ""))
    >>> _orbit_title(Verdict(claim("lemma2"), "failed", None, t, {"L>Vmax": t}))
    'orbit of the smallest witness, L>Vmax (the one listed for that group)'
    """
    group = _smallest_group(v)
    return "orbit of the smallest witness" + (f", {group} (the one listed for that group)" if group else "")


def _orbit_lines(v: Verdict) -> list[str]:
    """The space-time diagram of the smallest witness's orbit, indented (nothing without a state)."""
    diagram = None if v.witness is None else witness_diagram(v.witness)
    if not diagram:
        return []
    return [f"  {_orbit_title(v)}:", *("    " + row for row in diagram.splitlines())]


def _markdown_word(status: str) -> str:
    """A status as the Markdown report writes it: the same word, bold unless it is a clean one."""
    return status if status in _CLEAN else f"**{status}**"


def _upto(v: Verdict) -> str:
    return f"N = {v.total.largest_failing_sites}" if v.status == "failed" else ""


def verdicts_table(verdicts: Verdicts, *, diagrams: bool = True,
                   witness_dir: str | os.PathLike[str] | None = None) -> str:
    """The terminal table: one row per claim, failures as ``failed/checked`` overall and per group,
    then each unchecked claim with the reason and each failed claim with its smallest witnesses.

    >>> from recurrence.verify import Grid, verify
    >>> print(verdicts_table(verify(Grid(max_sites=3, vmax=(2,), t_wait=(0,)), ["prop2"])))
    grid: N = 1..3, every K | N, V_max [2], t_wait [0], n = 1..N, sectors above 1,000,000,000 states skipped
    cases per piece of Theorem 1: a1 3, a2 1, a3 2, a4 5
    claim              all        L=1        L<=Vmax    L>Vmax     skipped  verdict   fails up to
    prop2              -          -          -          -          -        unchecked
    <BLANKLINE>
    prop2 unchecked: no case of the grid meets its hypothesis (pieces c2 and c3)

    A sampled sweep's table (:func:`sampled_table`) is returned for sampled verdicts.
    """
    if verdicts.mode == "sampled":
        return sampled_table(verdicts, diagrams=diagrams, witness_dir=witness_dir)
    width = _name_width(verdicts)
    word = max([9, *(len(v.status) + 1 for v in verdicts.values())])
    head = (f"{'claim':<{width}} {'all':<10} " + " ".join(f"{g:<10}" for g in GROUPS)
            + f" {'skipped':<8} {'verdict':<{word}} fails up to")
    lines = [*verdicts.grid.describe(), head]
    for name, v in verdicts.items():
        cells = " ".join(f"{_cell(v.groups.get(g, Tally())):<10}" for g in GROUPS)
        skipped = str(v.total.skipped) if v.total.skipped else "-"
        lines.append(f"{name:<{width}} {_cell(v.total):<10} {cells} {skipped:<8} {v.status:<{word}} "
                     f"{_upto(v)}".rstrip())
    lines += _unchecked_lines(verdicts)
    for name, v in verdicts.items():
        if v.status != "failed":
            continue
        lines += ["", f"{name} failed: {v.claim.precise}"]
        for g in GROUPS:
            t = v.groups.get(g, Tally())
            if t.witness is not None:
                lines.append(f"  smallest witness, {g}: {_witness_line(t.witness)}")
                lines.append(f"    {t.witness.note}")
        if diagrams:
            lines += _orbit_lines(v)
    return printable("\n".join(lines))


def verdicts_markdown(verdicts: Verdicts) -> str:
    """The same verdicts as a Markdown report.

    >>> from recurrence.verify import Grid, verify
    >>> print(verdicts_markdown(verify(Grid(max_sites=4, vmax=(2,), t_wait=(0,)), ["lemma3"])).splitlines()[9])
    | `lemma3` | 1/23 | 1/10 | ok 6 | ok 7 | 0 | **failed** | N = 4 |
    """
    if verdicts.mode == "sampled":
        return sampled_markdown(verdicts)
    out = ["# recurrence verify", "", *[f"{line}  " for line in verdicts.grid.describe()], "",
           "Cells: failed/checked (ring, car count) cases, or ok with the number checked.", "",
           "| claim | all | " + " | ".join(GROUPS) + " | skipped | verdict | fails up to |",
           "|---|---|" + "---|" * len(GROUPS) + "---|---|---|"]
    for name, v in verdicts.items():
        cells = " | ".join(_cell(v.groups.get(g, Tally())) for g in GROUPS)
        out.append(f"| `{name}` | {_cell(v.total)} | {cells} | {v.total.skipped} | {_markdown_word(v.status)} "
                   f"| {_upto(v)} |")
    for name, v in verdicts.items():
        out += _unchecked_section(name, v)
        if v.status != "failed":
            continue
        out += ["", f"## `{name}` failed", "", f"> {v.claim.quote}", "", f"Checked as: {v.claim.precise}.", ""]
        for g in GROUPS:
            t = v.groups.get(g, Tally())
            if t.witness is not None:
                out.append(f"- smallest witness, {g} ({t.failed} of {t.checked} failed): "
                           f"{_witness_line(t.witness)} — {t.witness.note}")
        diagram = witness_diagram(v.witness) if v.witness is not None else None
        if diagram:
            out += ["", f"The {_orbit_title(v)}:", "", "```", diagram, "```"]
    return printable("\n".join(out) + "\n")


# --- sampled verdicts ----------------------------------------------------------------------------


def _sampled_upto(v: Verdict) -> str:
    return f"N = {v.total.largest_failing_sites}" if v.status == "refuted" else ""


def _sampled_rows(verdicts: Verdicts) -> list[tuple[str, ...]]:
    rows = []
    for name, v in verdicts.items():
        cells = tuple(_cell(v.groups.get(g, Tally())) for g in GROUPS)
        seen = ("-", "-") if v.claim.level == "ring" else (f"{v.attractors:,}", f"{v.states:,}")
        rows.append((name, _cell(v.total), *cells, *seen, v.status, _sampled_upto(v)))
    return rows


def sampled_table(verdicts: Verdicts, *, diagrams: bool = True,
                  witness_dir: str | os.PathLike[str] | None = None) -> str:
    """The terminal table of a sampled sweep: per claim ``refuted/checked`` cases overall and per spacing
    group, the attractors and states examined, the verdict and the largest ring refuted; then the
    reasons for unchecked claims and each refuted claim's smallest witness per group.  A state longer
    than :data:`FOLD` characters is written to a file in ``witness_dir`` (its path printed), or folded.

    >>> from recurrence.verify import SampledGrid, verify
    >>> grid = SampledGrid(sites=(20,), spacing=(10,), vmax=(3,), t_wait=(0,), samples=2)
    >>> print(sampled_table(verify(grid, ["prop2"])))
    sampled grid: N [20], spacing L [10] (K = N/L), V_max [3], t_wait [0]; 1 rings
    per ring: the lowest, middle and highest n inside each piece of Theorem 1; 2 random states ...
    claim              all        L=1        L<=Vmax    L>Vmax     attractors  states     verdict ...
    prop2              -          -          -          -          0           0          unchecked
    <BLANKLINE>
    prop2 unchecked: no case of the grid meets its hypothesis (pieces c2 and c3)
    """
    width = _name_width(verdicts)
    head = (f"{'claim':<{width}} {'all':<10} " + " ".join(f"{g:<10}" for g in GROUPS)
            + f" {'attractors':<11} {'states':<10} {'verdict':<18} refuted up to")
    lines = [*verdicts.grid.describe(), head]
    for row in _sampled_rows(verdicts):
        name, total, *cells, att, states, word, upto = row
        lines.append(f"{name:<{width}} {total:<10} " + " ".join(f"{c:<10}" for c in cells)
                     + f" {att:<11} {states:<10} {word:<18} {upto}".rstrip())
    lines += _unchecked_lines(verdicts)
    for name, v in verdicts.items():
        if v.status != "refuted":
            continue
        lines += ["", f"{name} refuted: {v.claim.precise}"]
        for g in GROUPS:
            t = v.groups.get(g, Tally())
            if t.witness is not None:
                lines += _sampled_witness(name, g, t.witness, witness_dir)
        if diagrams and v.witness is not None and v.witness.ring.sites <= DIAGRAM_SITES:
            lines += _orbit_lines(v)
    return printable("\n".join(lines))


def sampled_markdown(verdicts: Verdicts) -> str:
    """A sampled sweep's verdicts as a Markdown report, every witness state in full (folded).

    >>> from recurrence.verify import SampledGrid, verify
    >>> grid = SampledGrid(sites=(20,), spacing=(5,), vmax=(2,), t_wait=(1,), samples=4)
    >>> print(sampled_markdown(verify(grid, ["lemma2"])).splitlines()[9])
    | `lemma2` | 1/7 | - | - | 1/7 | 18 | 105 | **refuted** | N = 20 |
    """
    out = ["# recurrence verify --sampled", "", *[f"{line}  " for line in verdicts.grid.describe()], "",
           "Cells: refuted/checked (ring, car count) cases, or ok with the number checked.", "",
           "| claim | all | " + " | ".join(GROUPS) + " | attractors | states | verdict | refuted up to |",
           "|---|---|" + "---|" * len(GROUPS) + "---|---|---|---|"]
    for name, total, *cells, att, states, word, upto in _sampled_rows(verdicts):
        bold = _markdown_word(word)
        out.append(f"| `{name}` | {total} | " + " | ".join(cells) + f" | {att} | {states} | {bold} | {upto} |")
    for name, v in verdicts.items():
        out += _unchecked_section(name, v)
        if v.status != "refuted":
            continue
        out += ["", f"## `{name}` is refuted", "", f"> {v.claim.quote}", "", f"Checked as: {v.claim.precise}.", ""]
        for g in GROUPS:
            t = v.groups.get(g, Tally())
            if t.witness is not None and t.witness.state is not None:
                w = t.witness
                out += [f"- smallest witness, {g} ({t.failed} of {t.checked} cases refuted): {ring_words(w)} — "
                        f"{w.note}", "", "  ```", *_fold(w.to_dict()["state"], "  "), "  ```", ""]
    return printable("\n".join(out) + "\n")
