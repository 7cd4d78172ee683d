"""Tidy tables of exact results: one row per (ring, car count, attractor), for analysis and plotting.

:func:`scan` explores ``S(N, n)`` for every ring and car count asked and returns
a :class:`Scan`: rows with the ring's parameters, the attractor's period, exact
``⟨V⟩``, flux and basin size, the sector's ensemble ``⟨V⟩`` and the prediction
of Theorem 1 where it applies.  Exact values are ``Fraction`` in Python and
``"p/q"`` strings in CSV and JSON; :meth:`Scan.to_pandas` adds a float column
beside each exact one for plotting.

Examples
--------
>>> from recurrence.model import Ring
>>> table = scan([Ring.uniform(6, 2, vmax=2, t_wait=1)], cars=[2, 3])
>>> [(r.cars, r.period, str(r.mean_speed), r.basin_size, str(r.prediction)) for r in table]
[(2, 6, '1', 18, '1'), (2, 3, '1', 8, '1'), (3, 2, '1', 44, '1')]
>>> print(table.to_csv().splitlines()[1])
6,0 3,2,1,tollbooth,2,1/3,6,1,1/3,18,1,1,[0]00[1:1]01
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import asdict, dataclass, fields
from fractions import Fraction
from typing import Any

from recurrence._exact import exact
from recurrence._progress import Progress, sector_note
from recurrence._resources import memory_limit
from recurrence.costs import announce, check_time, explore_estimate, time_limit
from recurrence.errors import MemoryLimitError, ModelError
from recurrence.exploration import explore, largest_sector
from recurrence.indexing import state_space_size
from recurrence.model import Ring, format_state
from recurrence.predictions import predicted_speed

__all__ = ["COLUMNS", "Scan", "ScanRow", "scan"]

RULE = "tollbooth"
"""The name of the paper's rule (the default of every ring)."""


@dataclass(frozen=True)
class ScanRow:
    """One attractor of one sector ``S(N, n)``, with the ring's parameters.

    Attributes
    ----------
    sites, booth_sites, vmax, t_wait, rule
        The ring.
    cars : int
    density : Fraction
    period : int
    mean_speed : Fraction or None
        ``⟨V⟩`` on the attractor (``None`` without cars).
    flux : Fraction
    basin_size : int
        States of ``S(N, n)`` whose orbit ends on it.
    ensemble_mean_speed : Fraction or None
        ``⟨V⟩`` averaged over all of ``S(N, n)`` (the same on every row of the sector).
    prediction : Fraction or None
        The known result's ``⟨V⟩`` at ``ρ = n/N`` (:func:`recurrence.predictions.predict`: Theorem 1
        for the paper's rule on uniform booths, Fukui–Ishibashi for ``fi`` without booths), else ``None``.
    state : str
        A state of the attractor in text notation (its smallest index).
    """

    sites: int
    booth_sites: tuple[int, ...]
    vmax: int
    t_wait: int | tuple[int, ...]
    rule: str
    cars: int
    density: Fraction
    period: int
    mean_speed: Fraction | None
    flux: Fraction
    basin_size: int
    ensemble_mean_speed: Fraction | None
    prediction: Fraction | None
    state: str

    def to_dict(self, *, exact: bool = False) -> dict[str, Any]:
        """The row with exact values as ``Fraction`` (``booth_sites`` as a list); ``exact=True``: as ``"p/q"``
        strings, ready for JSON."""
        d = asdict(self)
        d["booth_sites"] = list(self.booth_sites)
        if isinstance(self.t_wait, tuple):
            d["t_wait"] = list(self.t_wait)
        return {k: str(v) if exact and isinstance(v, Fraction) else v for k, v in d.items()}  # "p/q" or "p"

    def to_json(self) -> str:
        """:meth:`to_dict` with ``exact=True`` as JSON text."""
        return json.dumps(self.to_dict(exact=True))


COLUMNS: tuple[str, ...] = tuple(f.name for f in fields(ScanRow))
"""The columns of a scan, in order."""

_EXACT = ("density", "mean_speed", "flux", "ensemble_mean_speed", "prediction")


class Scan(Sequence[ScanRow]):
    """The rows of a scan; renders as CSV, JSON or a pandas ``DataFrame``."""

    def __init__(self, rows: Iterable[ScanRow]) -> None:
        self.rows = tuple(rows)

    def __getitem__(self, i: int) -> ScanRow:  # type: ignore[override]
        return self.rows[i]

    def __len__(self) -> int:
        return len(self.rows)

    def __iter__(self) -> Iterator[ScanRow]:
        return iter(self.rows)

    def to_dicts(self) -> list[dict[str, Any]]:
        """Every row as a dict of exact Python values."""
        return [r.to_dict() for r in self.rows]

    def to_dict(self, *, exact: bool = False) -> dict[str, Any]:
        """``{"columns": [...], "rows": [{...}, ...]}``; ``exact=True``: exact values as ``"p/q"``."""
        return {"columns": list(COLUMNS), "rows": [r.to_dict(exact=exact) for r in self.rows]}

    def to_json(self) -> str:
        """:meth:`to_dict` with ``exact=True`` as JSON text."""
        return json.dumps(self.to_dict(exact=True), indent=2)

    def to_csv(self) -> str:
        """CSV text with a header; exact values as ``p/q``, booth sites (and per-booth waits) space-separated."""
        out = io.StringIO()
        writer = csv.writer(out, lineterminator="\n")
        writer.writerow(COLUMNS)
        for r in self.rows:
            d = r.to_dict(exact=True)
            d["booth_sites"] = " ".join(map(str, r.booth_sites))
            if isinstance(r.t_wait, tuple):
                d["t_wait"] = " ".join(map(str, r.t_wait))
            writer.writerow(["" if d[c] is None else d[c] for c in COLUMNS])
        return out.getvalue()

    def compare(self) -> str:
        """The rules side by side: per ring and car count, each rule's distinct attractor ``⟨V⟩`` and its ensemble mean.

        >>> rings = [Ring.uniform(6, 2, vmax=2, t_wait=1, rule=r) for r in ("tollbooth", "fi")]
        >>> print(scan(rings, cars=[2, 3]).compare())
        N = 6, booths at [0, 3], V_max = 2, t_wait = 1
          n  rho   tollbooth <V>  (ensemble)  fi <V>  (ensemble)
          2  1/3   1              1           1       1
          3  1/2   1              1           2/3    2/3
        <BLANKLINE>
        """
        rules = list(dict.fromkeys(r.rule for r in self.rows))
        groups: dict[tuple[Any, ...], dict[int, dict[str, list[ScanRow]]]] = {}
        for r in self.rows:
            key = (r.sites, r.booth_sites, r.vmax, r.t_wait)
            groups.setdefault(key, {}).setdefault(r.cars, {}).setdefault(r.rule, []).append(r)
        lines: list[str] = []
        for (sites, booths, vmax, t_wait), by_cars in groups.items():
            t = list(t_wait) if isinstance(t_wait, tuple) else t_wait
            table = [["n", "rho"] + [c for rule in rules for c in (f"{rule} <V>", "(ensemble)")]]
            for cars, by_rule in sorted(by_cars.items()):
                row = [str(cars), str(Fraction(cars, sites))]
                for rule in rules:
                    found = by_rule.get(rule, [])
                    speeds = sorted({x.mean_speed for x in found if x.mean_speed is not None})
                    row += [", ".join(map(str, speeds)) or "-",
                            exact(found[0].ensemble_mean_speed) or "-" if found else "-"]
                table.append(row)
            widths = [max(len(r[i]) for r in table) for i in range(len(table[0]))]
            lines.append(f"N = {sites}, booths at {list(booths)}, V_max = {vmax}, t_wait = {t}")
            lines += ["  " + "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in table]
        return "\n".join(lines) + "\n"

    def to_pandas(self) -> Any:
        """A ``pandas.DataFrame``: exact columns of ``Fraction`` objects, and ``<name>_float`` beside each.

        Needs pandas (``pip install "recurrence[pandas]"``).
        """
        try:
            import pandas as pd
        except ImportError:
            raise ModelError("to_pandas needs pandas: pip install 'recurrence[pandas]'") from None
        frame = pd.DataFrame(self.to_dicts(), columns=list(COLUMNS))
        for name in _EXACT:
            frame.insert(frame.columns.get_loc(name) + 1, f"{name}_float",
                         [None if v is None else float(v) for v in frame[name]])
        return frame


def scan(
    rings: Ring | Iterable[Ring],
    cars: Iterable[int] | None = None,
    *,
    max_memory: int | None = None,
    progress: bool | None = False,
    max_time: int | None = None,
) -> Scan:
    """Every attractor of every ``S(N, n)`` asked: one :class:`ScanRow` each.

    Parameters
    ----------
    rings : Ring or iterable of Ring
    cars : iterable of int, optional
        Car counts; default ``1 … N`` of each ring.  A count above a ring's sites is left out on that
        ring; one above the sites of every ring is refused.
    max_memory : int, optional
        Refuse, before exploring anything, when the largest sector's estimate exceeds this many
        bytes (default: 80% of the memory available).
    progress : bool or None
        A progress bar over the states of the sectors (``None``: only on a terminal); the time estimate is printed
        with it when it is long (:func:`recurrence.costs.announce`).
    max_time : int, optional
        Refuse, before exploring anything, a scan estimated (:func:`recurrence.costs.explore_estimate`)
        above this many seconds (default :data:`recurrence.costs.DEFAULT_MAX_TIME`).

    Raises
    ------
    MemoryLimitError
        If a sector would not fit (nothing is computed).
    recurrence.errors.TimeLimitError
        If the scan is estimated to take longer than ``max_time`` (nothing is computed).
    ModelError
        If a car count is above the sites of every ring.
    """
    todo = _sectors(rings, cars)
    _check_sectors(todo, max_memory)
    time_limit(max_time)
    if todo:
        announce(check_time(explore_estimate(todo), max_time), progress)
    rows: list[ScanRow] = []
    sizes = [state_space_size(ring, n) for ring, n in todo]
    with Progress(sum(sizes), "states", progress) as bar:
        for (ring, n), size in zip(todo, sizes, strict=True):
            bar.note(sector_note(ring, n, size))
            rows.extend(_rows(ring, n, max_memory))
            bar.advance(size)
        bar.note("")
    return Scan(rows)


def _sectors(rings: Ring | Iterable[Ring], cars: Iterable[int] | None) -> list[tuple[Ring, int]]:
    ring_list = [rings] if isinstance(rings, Ring) else list(rings)
    if not ring_list or not all(isinstance(r, Ring) for r in ring_list):
        raise ModelError("scan needs at least one Ring")
    counts = None if cars is None else sorted(set(cars))
    if counts is not None and (not counts or any(isinstance(n, bool) or not isinstance(n, int) or n < 0
                                                 for n in counts)):
        raise ModelError(f"car counts must be integers of at least 0, got {counts}")
    largest = max(r.sites for r in ring_list)
    if counts is not None and counts[-1] > largest:
        raise ModelError(f"cars {counts[-1]} is more than the {largest} sites of "
                         f"{'the ring' if len(ring_list) == 1 else 'the largest ring'}: no sector S(N, n) has it")
    return [(r, n) for r in ring_list for n in (counts if counts is not None else range(1, r.sites + 1))
            if n <= r.sites]


def _check_sectors(todo: list[tuple[Ring, int]], max_memory: int | None) -> None:
    worst = largest_sector(todo)
    if worst is None:
        return
    need, ring, n = worst
    limit = memory_limit(max_memory)
    if need > limit:
        raise MemoryLimitError(
            f"the scan's largest sector S({ring.sites}, {n}) has {state_space_size(ring, n):,} states and needs "
            f"about {need / 2**30:.2f} GiB of memory; the limit is {limit / 2**30:.2f} GiB (raise it with "
            "--max-memory); nothing was computed")


def _rows(ring: Ring, n: int, max_memory: int | None) -> list[ScanRow]:
    summary = explore(ring, n, max_memory=max_memory).summary()
    prediction = predicted_speed(ring, n)
    waits = ring.t_wait if ring.equal_waits else ring.waits
    return [ScanRow(ring.sites, ring.booths, ring.vmax, waits, ring.rule, n, Fraction(n, ring.sites), a.period,
                    a.mean_speed, a.flux, a.basin_size, summary.ensemble_mean_speed, prediction,
                    format_state(ring, a.state))
            for a in summary.attractors]
