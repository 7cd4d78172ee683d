"""Witness files: a witness's state written to a file ``recurrence orbit --state-file`` reads back.

A sampled witness on a ring of thousands of sites is too long for a table; the
table names a file instead.  Each file is written to a temporary name and
renamed, in a folder made here or found to be a directory (not a link), and is
named by a digest of everything it says, so that two runs' witnesses never share
a name unless they are the same.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import secrets
import stat
import tempfile
from pathlib import Path

from recurrence._text import printable
from recurrence.errors import ModelError
from recurrence.model import Ring
from recurrence.records import Witness

__all__ = ["check_witness_folder", "ring_words", "waits_words", "witness_file"]


def waits_words(r: Ring) -> str:
    """``t_wait = W`` (a list of one per booth when they differ), and the rule when it is not the paper's.

    >>> waits_words(Ring(6, (0, 3), 2, (1, 0), rule="fi"))
    't_wait = [1, 0], rule fi'
    """
    waits = r.t_wait if r.equal_waits else list(r.waits)
    return f"t_wait = {waits}" + ("" if r.rule == "tollbooth" else f", rule {r.rule}")


def ring_words(w: Witness) -> str:
    """The ring and the car count of a witness, its booths listed when there are at most 12.

    >>> ring_words(Witness(Ring.uniform(5, 1, vmax=2, t_wait=1), 3, None, ""))
    'N = 5, booths [0], V_max = 2, t_wait = 1, n = 3'
    """
    r, k = w.ring, len(w.ring.booths)
    booths = str(list(r.booths)) if k <= 12 else f"K = {k} (sites 0, {r.booths[1]}, ..., {r.booths[-1]})"
    cars = "" if w.cars is None else f", n = {w.cars}"
    return f"N = {r.sites}, booths {booths}, V_max = {r.vmax}, {waits_words(r)}{cars}"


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
    body = f"# {claim}: {what}; {ring_words(w)}\n# {printable(w.note, newlines=False)}\n{text}\n"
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


