"""Verdict tables: the terminal table and the Markdown report of :class:`~recurrence.sweep.Verdicts`.

Whatever a table shows that was read from a results store or a claims file (a witness note, a claim's
sentences) has its control characters escaped (:func:`recurrence._text.printable`)."""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import secrets
import shlex
import stat
import tempfile
from pathlib import Path
from typing import Any

from recurrence._text import printable
from recurrence.errors import ModelError
from recurrence.model import Ring
from recurrence.records import Witness
from recurrence.sweep import DIAGRAM_SITES, GROUPS, Grid, Tally, Verdict, Verdicts, witness_diagram

__all__ = ["FOLD", "check_witness_folder", "sampled_markdown", "sampled_table", "verdicts_markdown", "verdicts_table",
           "witness_file"]

_WORD = {"held": "held", "failed": "FAILS", "unchecked": "UNCHECKED", "refuted": "REFUTED",
         "no counterexample": "no counterexample", "incomplete": "INCOMPLETE"}
"""The verdict column's word for each status; the JSON says the status itself and Markdown its lower case."""

_EXPLAINED = ("unchecked", "incomplete")
"""Statuses whose reason follows the table: what was not checked."""

FOLD = 100
"""States longer than this many characters are folded (or written to a file) in the sampled table."""


def _cell(t: Tally) -> str:
    if t.checked == 0:
        return "-"
    return f"{t.failed}/{t.checked}" if t.failed else f"ok {t.checked}"


def _waits(r: Ring) -> str:
    """``t_wait = W`` (a list of one per booth when they differ), and the rule when it is not the paper's."""
    waits = r.t_wait if r.equal_waits else list(r.waits)
    return f"t_wait = {waits}" + ("" if r.rule == "tollbooth" else f", rule {r.rule}")


def _witness_line(w: Witness) -> str:
    r = w.ring
    cars = "" if w.cars is None else f", n = {w.cars}"
    state = "" if w.state is None else f": {w.to_dict()['state']}"
    return f"N = {r.sites}, booths {list(r.booths)}, V_max = {r.vmax}, {_waits(r)}{cars}{state}"


def _ring_words(w: Witness) -> str:
    r, k = w.ring, len(w.ring.booths)
    booths = str(list(r.booths)) if k <= 12 else f"K = {k} (sites 0, {r.booths[1]}, ..., {r.booths[-1]})"
    cars = "" if w.cars is None else f", n = {w.cars}"
    return f"N = {r.sites}, booths {booths}, V_max = {r.vmax}, {_waits(r)}{cars}"


def witness_file(w: Witness, claim: str, directory: str | os.PathLike[str], *, start: bool = False) -> Path:
    """Write a witness's state (or its ``start``) to a file ``recurrence orbit --state-file`` reads back.

    The file holds the state in text notation, with ``#`` comment lines naming
    the claim, the ring and the note.  Its name gives the claim and the ring,
    then 12 hex digits of a digest of everything the file says (the ring, its
    waits and rule, the states and the note), so that witnesses of two runs
    never share a name unless they are the same.  The file is written to a
    temporary name and renamed, in a folder made by this function or found to
    be a directory (not a link): no link is followed and no other file written.

    Raises
    ------
    ModelError
        If ``directory`` is not a directory (a file or a link of that name is in
        the way) or cannot be written.

    >>> import tempfile
    >>> from recurrence.model import Ring, parse_state
    >>> ring = Ring.uniform(5, 1, vmax=2, t_wait=1)
    >>> path = witness_file(Witness(ring, 3, parse_state(ring, "[1]0101"), "blocked"), "lemma2", tempfile.mkdtemp())
    >>> path.name, path.read_text().splitlines()[-1]
    ('lemma2-N5-K1-V2-t1-n3-...txt', '[1]0101')
    """
    r = w.ring
    which = w.start if start else w.state
    assert which is not None
    text = Witness(r, w.cars, which, w.note).to_dict()["state"]
    what = "the start of the orbit of the witness" if start else "the witness"
    body = f"# {claim}: {what}; {_ring_words(w)}\n# {printable(w.note, newlines=False)}\n{text}\n"
    record = json.dumps({"claim": claim, "start": start, **w.to_dict()}, sort_keys=True)
    digest = hashlib.sha256(record.encode()).hexdigest()[:12]
    name = f"{claim}-N{r.sites}-K{len(r.booths)}-V{r.vmax}-t{r.t_wait}-n{w.cars}{'-start' if start else ''}-{digest}"
    return _write_new(_witness_folder(directory), f"{name}.txt", body)


def check_witness_folder(directory: str | os.PathLike[str]) -> None:
    """Refuse a witness folder that is something else than a directory (a file, a link), before writing.

    >>> check_witness_folder("/dev/null")
    Traceback (most recent call last):
    ...
    recurrence.errors.ModelError: cannot write witness files into /dev/null: it is not a directory ...
    """
    folder = Path(directory)
    try:
        mode = os.lstat(folder).st_mode
    except FileNotFoundError:
        return
    except OSError as exc:
        raise ModelError(f"cannot write witness files into {folder}: {exc.strerror or exc}") from None
    if not stat.S_ISDIR(mode):
        raise ModelError(f"cannot write witness files into {folder}: it is not a directory (a file or a link of "
                         "that name is in the way)")


def _witness_folder(directory: str | os.PathLike[str]) -> Path:
    folder = Path(directory)
    check_witness_folder(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ModelError(f"cannot make the witness folder {folder}: {exc.strerror or exc}") from None
    check_witness_folder(folder)  # made, or found, as a directory
    return folder


_AT_FOLDER = {os.open, os.rename, os.unlink} <= os.supports_dir_fd and hasattr(os, "O_NOFOLLOW") \
    and hasattr(os, "O_DIRECTORY")
"""Whether files can be made relative to an open folder (POSIX): the folder is then opened once, not
followed if it became a link, and every name resolved in it."""


def _write_new(folder: Path, name: str, text: str) -> Path:
    """Write ``text`` to ``folder / name`` through a new temporary file renamed over it (a link of that
    name is replaced, never followed; the folder is opened without following a link)."""
    path = folder / name
    try:
        if _AT_FOLDER:
            _write_at(folder, name, text)
        else:  # pragma: no cover - a system without descriptor-relative calls
            fd, temporary = tempfile.mkstemp(dir=folder, prefix=f".{name}.", suffix=".tmp")
            try:
                with os.fdopen(fd, "w", encoding="utf-8") as f:
                    f.write(text)
                os.replace(temporary, path)
            except OSError:
                with contextlib.suppress(OSError):
                    os.unlink(temporary)
                raise
    except OSError as exc:
        raise ModelError(f"cannot write the witness file {path}: {exc.strerror or exc}") from None
    return path


def _write_at(folder: Path, name: str, text: str) -> None:
    where = os.open(folder, os.O_RDONLY | os.O_DIRECTORY | os.O_NOFOLLOW)
    try:
        temporary = f".{name}.{secrets.token_hex(8)}.tmp"
        fd = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o644, dir_fd=where)
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(text)
            os.replace(temporary, name, src_dir_fd=where, dst_dir_fd=where)
        except OSError:
            with contextlib.suppress(OSError):
                os.unlink(temporary, dir_fd=where)
            raise
    finally:
        os.close(where)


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
    lines = [f"  smallest witness, {g}: {_ring_words(w)}" + (f": {state}" if len(state) <= FOLD else "")]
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


def _grid_lines(grid: Grid) -> list[str]:
    return [f"grid: N = {grid.min_sites}..{grid.max_sites}, every K | N, V_max {list(grid.vmax)}, "
            f"t_wait {list(grid.t_wait)}, n = 1..N, sectors above {grid.max_states:,} states skipped",
            "cases per piece of Theorem 1: " + ", ".join(f"{k} {v}" for k, v in grid.regime_counts().items())]


def _name_width(verdicts: Verdicts) -> int:
    """The width of the claim column: every name and a space, at least 18."""
    return max([18, *(len(n) + 1 for n in verdicts)])


def _unchecked_lines(verdicts: Verdicts) -> list[str]:
    return [line for name, v in verdicts.items() if v.status in _EXPLAINED
            for line in ("", f"{name} {v.status}: {v.reason}")]


def _unchecked_section(name: str, v: Verdict) -> list[str]:
    return ["", f"## `{name}` is {v.status}", "", f"{v.reason}."] if v.status in _EXPLAINED else []


def _orbit_lines(w: Witness | None) -> list[str]:
    """The space-time diagram of the smallest witness's orbit, indented (nothing without a state)."""
    diagram = None if w is None else witness_diagram(w)
    if not diagram:
        return []
    return ["  orbit of the smallest witness:", *("    " + row for row in diagram.splitlines())]


def _upto(v: Verdict) -> str:
    return f"N = {v.total.largest_failing_sites}" if v.status == "failed" else ""


def verdicts_table(verdicts: Verdicts, *, diagrams: bool = True,
                   witness_dir: str | os.PathLike[str] | None = None) -> str:
    """The terminal table: one row per claim, failures as ``failed/checked`` overall and per group,
    then each unchecked claim with the reason and each failed claim with its smallest witnesses.

    >>> from recurrence.sweep import verify
    >>> print(verdicts_table(verify(Grid(max_sites=3, vmax=(2,), t_wait=(0,)), ["prop2"])))
    grid: N = 1..3, every K | N, V_max [2], t_wait [0], n = 1..N, sectors above 1,000,000,000 states skipped
    cases per piece of Theorem 1: a1 3, a2 1, a3 2, a4 5
    claim              all        L=1        L<=Vmax    L>Vmax     skipped  verdict   fails up to
    prop2              -          -          -          -          -        UNCHECKED
    <BLANKLINE>
    prop2 unchecked: no case of the grid meets its hypothesis (pieces c2 and c3)

    A sampled sweep's table (:func:`sampled_table`) is returned for sampled verdicts.
    """
    if verdicts.mode == "sampled":
        return sampled_table(verdicts, diagrams=diagrams, witness_dir=witness_dir)
    assert isinstance(verdicts.grid, Grid)
    width = _name_width(verdicts)
    word = max([9, *(len(_WORD[v.status]) + 1 for v in verdicts.values())])
    head = (f"{'claim':<{width}} {'all':<10} " + " ".join(f"{g:<10}" for g in GROUPS)
            + f" {'skipped':<8} {'verdict':<{word}} fails up to")
    lines = [*_grid_lines(verdicts.grid), head]
    for name, v in verdicts.items():
        cells = " ".join(f"{_cell(v.groups.get(g, Tally())):<10}" for g in GROUPS)
        skipped = str(v.total.skipped) if v.total.skipped else "-"
        lines.append(f"{name:<{width}} {_cell(v.total):<10} {cells} {skipped:<8} {_WORD[v.status]:<{word}} "
                     f"{_upto(v)}".rstrip())
    lines += _unchecked_lines(verdicts)
    for name, v in verdicts.items():
        if v.status != "failed":
            continue
        lines += ["", f"{name} fails: {v.claim.precise}"]
        for g in GROUPS:
            t = v.groups.get(g, Tally())
            if t.witness is not None:
                lines.append(f"  smallest witness, {g}: {_witness_line(t.witness)}")
                lines.append(f"    {t.witness.note}")
        if diagrams:
            lines += _orbit_lines(v.witness)
    return printable("\n".join(lines))


def verdicts_markdown(verdicts: Verdicts) -> str:
    """The same verdicts as a Markdown report.

    >>> from recurrence.sweep import verify
    >>> print(verdicts_markdown(verify(Grid(max_sites=4, vmax=(2,), t_wait=(0,)), ["lemma3"])).splitlines()[8])
    | `lemma3` | 1/23 | 1/10 | ok 6 | ok 7 | 0 | **fails** | N = 4 |
    """
    if verdicts.mode == "sampled":
        return sampled_markdown(verdicts)
    grid = verdicts.grid
    out = ["# recurrence verify", "", f"Grid: `{grid.as_json()}`", "",
           "Cells: failed/checked (ring, car count) cases, or ok with the number checked.", "",
           "| claim | all | " + " | ".join(GROUPS) + " | skipped | verdict | fails up to |",
           "|---|---|" + "---|" * len(GROUPS) + "---|---|---|"]
    for name, v in verdicts.items():
        cells = " | ".join(_cell(v.groups.get(g, Tally())) for g in GROUPS)
        word = {"held": "held", "failed": "**fails**", "unchecked": "**unchecked**",
                "incomplete": "**incomplete**"}[v.status]
        out.append(f"| `{name}` | {_cell(v.total)} | {cells} | {v.total.skipped} | {word} | {_upto(v)} |")
    for name, v in verdicts.items():
        out += _unchecked_section(name, v)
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
    return printable("\n".join(out) + "\n")


# --- sampled verdicts ----------------------------------------------------------------------------


def _sampled_upto(v: Verdict) -> str:
    return f"N = {v.total.largest_failing_sites}" if v.status == "refuted" else ""


def _sampled_rows(verdicts: Verdicts) -> list[tuple[str, ...]]:
    rows = []
    for name, v in verdicts.items():
        cells = tuple(_cell(v.groups.get(g, Tally())) for g in GROUPS)
        seen = ("-", "-") if v.claim.level == "ring" else (f"{v.attractors:,}", f"{v.states:,}")
        rows.append((name, _cell(v.total), *cells, *seen, _WORD[v.status], _sampled_upto(v)))
    return rows


def sampled_table(verdicts: Verdicts, *, diagrams: bool = True,
                  witness_dir: str | os.PathLike[str] | None = None) -> str:
    """The terminal table of a sampled sweep: per claim ``refuted/checked`` cases overall and per spacing
    group, the attractors and states examined, the verdict and the largest ring refuted; then the
    reasons for unchecked claims and each refuted claim's smallest witness per group.  A state longer
    than :data:`FOLD` characters is written to a file in ``witness_dir`` (its path printed), or folded.

    >>> from recurrence.sampled import SampledGrid, verify_sampled
    >>> grid = SampledGrid(sites=(20,), spacing=(10,), vmax=(3,), t_wait=(0,), samples=2)
    >>> print(sampled_table(verify_sampled(grid, ["prop2"])))
    sampled grid: N [20], spacing L [10] (K = N/L), V_max [3], t_wait [0]; 1 rings
    per ring: the lowest, middle and highest n inside each piece of Theorem 1; 2 random states ...
    claim              all        L=1        L<=Vmax    L>Vmax     attractors  states     verdict ...
    prop2              -          -          -          -          0           0          UNCHECKED
    <BLANKLINE>
    prop2 unchecked: no case of the grid meets its hypothesis (pieces c2 and c3)
    """
    grid: Any = verdicts.grid
    width = _name_width(verdicts)
    head = (f"{'claim':<{width}} {'all':<10} " + " ".join(f"{g:<10}" for g in GROUPS)
            + f" {'attractors':<11} {'states':<10} {'verdict':<18} refuted up to")
    lines = [*grid.describe(), head]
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
            lines += _orbit_lines(v.witness)
    return printable("\n".join(lines))


def sampled_markdown(verdicts: Verdicts) -> str:
    """A sampled sweep's verdicts as a Markdown report, every witness state in full (folded).

    >>> from recurrence.sampled import SampledGrid, verify_sampled
    >>> grid = SampledGrid(sites=(20,), spacing=(5,), vmax=(2,), t_wait=(1,), samples=4)
    >>> print(sampled_markdown(verify_sampled(grid, ["lemma2"])).splitlines()[9])
    | `lemma2` | 1/7 | - | - | 1/7 | 18 | 105 | **refuted** | N = 20 |
    """
    grid: Any = verdicts.grid
    out = ["# recurrence verify --sampled", "", *[f"{line}  " for line in grid.describe()], "",
           "Cells: refuted/checked (ring, car count) cases, or ok with the number checked.", "",
           "| claim | all | " + " | ".join(GROUPS) + " | attractors | states | verdict | refuted up to |",
           "|---|---|" + "---|" * len(GROUPS) + "---|---|---|---|"]
    for name, total, *cells, att, states, word, upto in _sampled_rows(verdicts):
        bold = word if word == "no counterexample" else f"**{word.lower()}**"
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
                out += [f"- smallest witness, {g} ({t.failed} of {t.checked} cases refuted): {_ring_words(w)} — "
                        f"{w.note}", "", "  ```", *_fold(w.to_dict()["state"], "  "), "  ```", ""]
    return printable("\n".join(out) + "\n")
