"""``conjecture(...)``: the exact data of a family, the piecewise fit of each branch, the held-out checks.

Examples
--------
>>> c = conjecture(spacing=0, vmax=2, rule="fi", max_sites=10, held_out=False)
>>> [(p.interval_text(), p.function.text()) for p in c.branches[0].pieces]
[('(0, 1/3]', '2'), ('(1/3, 1]', '(1 - ρ)/ρ')]
>>> c.branches[0].comparison.verdict
'recovered exactly'
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction

from recurrence.conjecture.data import DataPoint, Family, default_max_sites, family_points
from recurrence.conjecture.fit import Fit, Mobius, fit_pieces
from recurrence.conjecture.heldout import (
    EXHAUSTIVE_CLASSES,
    LARGE_SITES,
    Check,
    Locate,
    exhaustive_checks,
    probe_densities,
    sampled_checks,
)
from recurrence.conjecture.known import compare
from recurrence.conjecture.record import Branch, Conjecture, Exception_, Piece
from recurrence.validate import check_int

__all__ = ["MAX_PIECES", "build_branch", "conjecture"]

MAX_PIECES = 8
"""More regular pieces than this is no small formula: the branch is reported as resisting the fit."""

ONE = Fraction(1)
Value = tuple[int, int, Fraction]


def conjecture(
    *, spacing: int, vmax: int, t_wait: int | Sequence[int] = 0, rule: str = "tollbooth",
    max_sites: int | None = None, held_out: bool = True, held_out_rings: int = 1, large_sites: int = LARGE_SITES,
    samples: int = 4, seed: int = 0, held_out_classes: int = EXHAUSTIVE_CLASSES, max_memory: int | None = None,
    progress: bool | None = False,
) -> Conjecture:
    """The piecewise formula of ``⟨V⟩(ρ)`` found from the exact data of a family, and checked on held-out rings.

    Parameters
    ----------
    spacing : int
        Sites between consecutive booths (``0``: no booths).
    vmax, rule : int, str
    t_wait : int or sequence of int
        One wait for every booth, or the waits of consecutive booths, repeating along the ring.
    max_sites : int, optional
        The largest ring fitted on; default the largest within :data:`~recurrence.conjecture.data.DEFAULT_CLASSES`.
    held_out : bool
        Test the conjecture on ``held_out_rings`` larger exhaustive rings and on sampled states of a ring of
        about ``large_sites`` sites (``samples`` per density, ``seed``); a held-out exhaustive sector of more
        than ``held_out_classes`` rotation classes is skipped (and listed).
    max_memory, progress
        As for :func:`recurrence.exploration.explore`.

    Raises
    ------
    ModelError
        For a family that is not well defined, or a run beyond memory or time (refused before computing).
    """
    waits = (t_wait,) if isinstance(t_wait, int) else tuple(t_wait)
    family = Family(spacing, vmax, waits if spacing else (), rule)
    default = max_sites is None
    top = default_max_sites(family) if max_sites is None else check_int("max_sites", max_sites, minimum=1)
    sizes = family.sizes(top)
    data = family_points(family, top, max_memory=max_memory, progress=progress)
    multistable = any(p.multistable for p in data)
    names = ("lowest", "highest") if multistable else ("single",)
    branches = [build_branch(family, name, data) for name in names]
    if not held_out:
        return Conjecture(family, sizes, default, data, tuple(branches))
    check_int("samples", samples, minimum=1)
    check_int("held_out_rings", held_out_rings, minimum=0)
    big = max(family.unit, round(large_sites / family.unit) * family.unit)
    extra = tuple(sizes[-1] + family.unit * k for k in range(1, held_out_rings + 1)) if sizes else ()
    locate: dict[str, Locate] = {b.branch: b.locate for b in branches}
    checks, skipped = exhaustive_checks(family, extra, locate, max_memory=max_memory, budget=held_out_classes)
    intervals = sorted({(p.lower, p.upper) for b in branches for p in b.pieces if p.lower < p.upper})
    counts = probe_densities(intervals, big)
    checks += sampled_checks(family, big, counts, locate, samples=samples, seed=seed, max_memory=max_memory)
    branches = [_with_checks(b, [c for c in checks if c.branch == b.branch], data) for b in branches]
    return Conjecture(family, sizes, default, data, tuple(branches), extra, skipped, big, samples)


def _value(point: DataPoint, branch: str) -> Fraction:
    return point.speeds[-1] if branch == "highest" else point.speeds[0]


def build_branch(family: Family, name: str, data: Sequence[DataPoint]) -> Branch:
    """Fit one branch (``"single"``, ``"lowest"``, ``"highest"``) of the data and settle its claimed pieces.

    >>> fam = Family(spacing=0, vmax=1, rule="fi")
    >>> data = [DataPoint(12, k, (v := min(Fraction(1), Fraction(12 - k, k)),), v, 1) for k in range(1, 13)]
    >>> [(p.interval_text(), p.function.text()) for p in build_branch(fam, "single", data).pieces]
    [('(0, 1/2]', '1'), ('(1/2, 1]', '(1 - ρ)/ρ')]
    """
    values: list[Value] = [(p.sites, p.cars, _value(p, name)) for p in data]
    below = [v for v in values if v[1] < v[0]]
    jam = [v for v in values if v[1] == v[0]]
    fit = fit_pieces([(Fraction(k, n), y) for n, k, y in below])
    pieces, off = _claimed(fit, below, jam)
    exceptions = tuple(_exception(v, pieces, values, ()) for v in off)
    regular = [p for p in pieces if not p.lower == p.upper == 1]
    found = 1 <= len(regular) <= MAX_PIECES and 4 * len(exceptions) <= len(values)
    comparison = compare(family, [(p.lower, p.upper, p.closed[0], p.closed[1], p.function) for p in pieces],
                         sorted({Fraction(k, n) for n, k, _ in values}), len(exceptions))
    return Branch(name, tuple(pieces), fit.breakpoints, exceptions, tuple(values), found, comparison)


def _claimed(fit: Fit, below: list[Value], jam: list[Value]) -> tuple[list[Piece], list[Value]]:
    """The pieces with the intervals they claim: from 0 when the first holds the lowest density, to 1 when the
    last holds the highest below 1 (closed there if its function gives the jam's 0), the jam apart otherwise."""
    def key(i: int) -> tuple[int, int]:
        return below[i][0], below[i][1]

    intervals = list(fit.intervals())
    pieces = []
    densities = [Fraction(k, n) for n, k, _ in below]
    for k, (p, (lo, hi, lo_c, hi_c)) in enumerate(zip(fit.pieces, intervals, strict=True)):
        if k == 0 and densities and lo == min(densities):
            lo, lo_c = Fraction(0), False
        pieces.append(Piece(lo, hi, (lo_c, hi_c), p.function, tuple(sorted(key(i) for i in p.points))))
    off = [below[i] for i in fit.exceptions]
    jam_on = [v for v in jam if v[2] == 0]
    off += [v for v in jam if v[2] != 0]
    if pieces and densities and pieces[-1].upper == max(densities):
        last = pieces[-1]
        if last.function(ONE) == 0 and jam_on:
            pieces[-1] = Piece(last.lower, ONE, (last.closed[0], True), last.function,
                               last.points + tuple((n, k) for n, k, _ in jam_on))
            return pieces, off
        pieces[-1] = Piece(last.lower, ONE, (last.closed[0], False), last.function, last.points)
    if jam_on:
        pieces.append(Piece(ONE, ONE, (True, True), Mobius.constant(Fraction(0)), tuple((n, k) for n, k, _ in jam_on)))
    return pieces, off


def _exception(v: Value, pieces: Sequence[Piece], values: Sequence[Value], checks: Sequence[Check]) -> Exception_:
    """Classify a point on no piece: finite-size when every larger ring at its density (data or held-out
    exhaustive) lies on the piece claiming that density, and at least one does."""
    n, k, y = v
    rho = Fraction(k, n)
    claim = next((p for p in pieces if p.contains(rho)), None)
    formula = None if claim is None else claim.function(rho)
    larger: list[Fraction | None] = [w[2] for w in values if w[0] > n and Fraction(w[1], w[0]) == rho]
    larger += [c.expected if c.verdict == "agrees" else None for c in checks
               if c.source == "exhaustive" and c.sites > n and c.density == rho]
    finite = formula is not None and bool(larger) and all(x == formula for x in larger)
    return Exception_(n, k, y, "finite-size" if finite else "exception", formula)


def _with_checks(b: Branch, checks: list[Check], data: Sequence[DataPoint]) -> Branch:
    """The branch with its held-out checks, each piece's status and the exceptions reclassified."""
    pieces = []
    for k, p in enumerate(b.pieces):
        mine = [c for c in checks if c.piece == k]
        refuted = next((c for c in mine if c.verdict == "refutes"), None)
        rings = {(c.source, c.sites) for c in mine if c.verdict == "agrees"}
        if refuted is not None:
            status = (f"refuted: N = {refuted.sites}, n = {refuted.cars} ({refuted.source}) has <V> "
                      f"{', '.join(map(str, refuted.observed))}, the formula {refuted.expected}")
        elif rings:
            status = f"confirmed on {len(rings)} ring{'s' if len(rings) > 1 else ''}"
        else:
            status = "not checked"
        pieces.append(Piece(p.lower, p.upper, p.closed, p.function, p.points, status, len(rings)))
    values = [(p.sites, p.cars, _value(p, b.branch)) for p in data]
    exceptions = tuple(_exception((e.sites, e.cars, e.value), pieces, values, checks) for e in b.exceptions)
    return Branch(b.branch, tuple(pieces), b.breakpoints, exceptions, b.points, b.found, b.comparison,
                  tuple(checks))

