"""The verdict records: what each claim came to over a grid, overall and per spacing group.

A :class:`Tally` counts the cases checked, failed and skipped with the smallest
witness; a :class:`Verdict` is one claim's status over a grid with its tallies;
:class:`Verdicts` holds the verdicts of one sweep, by claim name, with the grid,
its :attr:`~Verdicts.exit_code` and its JSON.  The tables and the Markdown
report of verdicts are :mod:`recurrence.verify.report`.

A status is spelled one way wherever it is shown (the table, the JSON, the
report): ``held``, ``failed``, ``incomplete`` or ``unchecked`` for an
exhaustive sweep; ``refuted``, ``no counterexample``, ``incomplete`` or
``unchecked`` for a sampled one.

Examples
--------
>>> from recurrence.claims import claim
>>> v = Verdict(claim("prop1"), "held", None, Tally(checked=3))
>>> v
Verdict(prop1: held, 3 cases checked)
>>> Verdicts([v], Grid(max_sites=2)).exit_code
0
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field, replace
from typing import Any, Literal

from recurrence.claims import Claim
from recurrence.model import Ring, format_state
from recurrence.orbits import analyze_orbit, spacetime_diagram
from recurrence.records import Outcome, RingResult, Witness, ring_to_dict
from recurrence.verify.grid import GROUPS, Grid, group_of
from recurrence.verify.sampled_grid import SampledGrid

__all__ = ["DIAGRAM_SITES", "EXIT_CODES", "STATUSES", "Tally", "Verdict", "VerdictStatus", "Verdicts", "tally",
           "witness_diagram"]

VerdictStatus = Literal["held", "failed", "unchecked", "refuted", "no counterexample", "incomplete"]
"""``held``/``failed``/``unchecked`` for an exhaustive sweep; a sampled one says ``refuted``, ``no
counterexample`` or ``unchecked``, never ``held``.  Either says ``incomplete`` when no case failed but some
were not examined (sectors skipped, sampled orbits that did not close): a verdict with cases left out is
never a clean one."""

STATUSES: dict[str, tuple[VerdictStatus, ...]] = {
    "exhaustive": ("held", "failed", "incomplete", "unchecked"),
    "sampled": ("refuted", "no counterexample", "incomplete", "unchecked")}
"""The statuses of each mode, the one vocabulary every output uses."""

EXIT_CODES = {0: "every claim was checked on every case and held (sampled: has no counterexample)",
              1: "a claim failed (sampled: was refuted) or could not be checked at all (unchecked)",
              2: "bad input",
              3: "no claim failed, but some cases were left out (incomplete: skipped or not closed)"}
"""The exit codes of a sweep (:attr:`Verdicts.exit_code`, and of ``recurrence verify``)."""

DIAGRAM_SITES = 40
"""Rings up to this many sites get a witness's space-time diagram in the table and the JSON."""


def witness_diagram(witness: Witness) -> str | None:
    """The space-time diagram of a witness's orbit (from its ``start``), or ``None`` without a state.

    >>> from recurrence.model import parse_state
    >>> ring = Ring.uniform(5, 1, vmax=2, t_wait=1)
    >>> print(witness_diagram(Witness(ring, 3, parse_state(ring, "[1]0101"), "")))
     t  state      moves
     0  [1]  0101      3 <- cycle
     1  [1:1]1010      2
    """
    if witness.start is None:
        return None
    return spacetime_diagram(analyze_orbit(witness.ring, witness.start))


def _witness_json(w: Witness) -> dict[str, Any]:
    diagram = witness_diagram(w) if w.ring.sites <= DIAGRAM_SITES else None
    return {**w.to_dict(), "diagram": None if diagram is None else diagram.splitlines()}


@dataclass(frozen=True)
class Tally:
    """Cases checked, failed and skipped; the smallest witness; the largest ring that failed; for a
    sampled sweep, the attractors and states examined.

    >>> Tally().add(Outcome(3, "ok")).checked
    1
    """

    checked: int = 0
    failed: int = 0
    skipped: int = 0
    witness: Witness | None = None
    largest_failing_sites: int | None = None
    attractors: int = 0
    states: int = 0
    unclosed: int = 0

    def add(self, o: Outcome) -> Tally:
        """This tally with one more outcome."""
        seen = replace(self, attractors=self.attractors + (o.attractors or 0), states=self.states + (o.states or 0),
                       unclosed=self.unclosed + (o.unclosed or 0))
        if o.status == "skipped":
            return replace(seen, skipped=self.skipped + 1)
        if o.status == "ok":
            return replace(seen, checked=self.checked + 1)
        w = o.witness
        assert w is not None
        best = w if self.witness is None or w.size < self.witness.size else self.witness
        largest = max(self.largest_failing_sites or 0, w.ring.sites)
        return replace(seen, checked=self.checked + 1, failed=self.failed + 1, witness=best,
                       largest_failing_sites=largest)

    def to_dict(self, *, sampled: bool = False) -> dict[str, Any]:
        """The counts and the witness as ``--json`` gives them (the attractors and states when ``sampled``)."""
        out = {"checked": self.checked, "failed": self.failed, "skipped": self.skipped,
               "witness": None if self.witness is None else _witness_json(self.witness),
               "largest_failing_sites": self.largest_failing_sites}
        return {**out, "attractors": self.attractors, "states": self.states, "unclosed": self.unclosed} \
            if sampled else out


def tally(results: Iterable[RingResult]) -> tuple[Tally, dict[str, Tally]]:
    """Every outcome of the results, overall and per spacing group (:func:`~recurrence.verify.grid.group_of`).

    >>> r = RingResult("c", "f", Ring.uniform(4, 2, 2, 0), 10, (Outcome(1, "ok"), Outcome(2, "skipped")))
    >>> total, groups = tally([r])
    >>> total.checked, total.skipped, list(groups)
    (1, 1, ['L<=Vmax'])
    """
    total, groups = Tally(), dict[str, Tally]()
    for r in results:
        g = group_of(r.ring)
        for o in r.outcomes:
            total, groups[g] = total.add(o), groups.get(g, Tally()).add(o)
    return total, groups


@dataclass(frozen=True, repr=False)
class Verdict:
    """One claim's result over a grid, overall and per spacing group.

    Attributes
    ----------
    claim : Claim
    status : {"held", "failed", "incomplete", "unchecked"}
        ``held`` only when checked on every case it applies to (at least one),
        never failed, and no ring of the grid is missing; ``incomplete`` when it
        held on the cases checked but others were skipped (sampled:
        ``refuted``, ``no counterexample``, ``incomplete`` or ``unchecked``).
    reason : str or None
        Why the claim is ``unchecked`` or ``incomplete`` (what was left out), or what is missing.
    total : Tally
    groups : mapping of str to Tally
        Per spacing group (:data:`~recurrence.verify.grid.GROUPS`).
    missing : int
        Rings of the grid whose result was not available (``from_store``).
    mode : {"exhaustive", "sampled"}
    unclosed : tuple of (Ring, int, int)
        A sampled sweep's cases with orbits that did not close: ``(ring, cars, how many)``.

    Examples
    --------
    >>> from recurrence.claims import claim
    >>> from recurrence.model import parse_state
    >>> ring = Ring.uniform(5, 1, vmax=2, t_wait=1)
    >>> w = Witness(ring, 3, parse_state(ring, "[1]0101"), "blocked")
    >>> Verdict(claim("lemma2"), "failed", None, Tally(checked=9, failed=1, witness=w))
    Verdict(lemma2: failed, 1 of 9 cases failed, smallest witness N = 5, booths [0], V_max = 2, t_wait = 1,
    n = 3: [1]0101)
    """

    claim: Claim
    status: VerdictStatus
    reason: str | None
    total: Tally
    groups: Mapping[str, Tally] = field(default_factory=dict)
    missing: int = 0
    fingerprint: str = ""
    mode: Literal["exhaustive", "sampled"] = "exhaustive"
    unclosed: tuple[tuple[Ring, int, int], ...] = ()

    @property
    def name(self) -> str:
        return self.claim.name

    @property
    def attractors(self) -> int:
        """Distinct attractors examined over the grid (a sampled sweep)."""
        return self.total.attractors

    @property
    def states(self) -> int:
        """States examined over the grid (a sampled sweep)."""
        return self.total.states

    @property
    def witness(self) -> Witness | None:
        """The smallest witness (fewest sites, then cars), or ``None``."""
        return self.total.witness

    def __repr__(self) -> str:
        t = self.total
        words = [f"{t.failed} of {t.checked} cases {'refuted' if self.mode == 'sampled' else 'failed'}"
                 if t.failed else f"{t.checked} cases checked"]
        if t.skipped:
            words.append(f"{t.skipped} skipped")
        w = t.witness
        if w is not None:
            r = w.ring
            state = "" if w.state is None else f": {format_state(r, w.state)}"
            cars = "" if w.cars is None else f", n = {w.cars}"
            words.append(f"smallest witness N = {r.sites}, booths {list(r.booths)}, V_max = {r.vmax}, "
                         f"t_wait = {r.t_wait}{cars}{state}")
        return f"Verdict({self.name}: {self.status}, {', '.join(words)})"

    def to_dict(self) -> dict[str, Any]:
        """The verdict as ``--json`` gives it."""
        sampled = self.mode == "sampled"
        out = {"status": self.status, "reason": self.reason, **self.total.to_dict(sampled=sampled),
               "missing_rings": self.missing,
               "groups": {g: self.groups.get(g, Tally()).to_dict(sampled=sampled) for g in GROUPS},
               "source": self.claim.source, "fingerprint": self.fingerprint}
        if sampled:
            out["unclosed_cases"] = [{"ring": ring_to_dict(r), "cars": n, "unclosed": k} for r, n, k in self.unclosed]
        return out

    def to_json(self) -> str:
        """:meth:`to_dict` as JSON text.

        >>> from recurrence.verify import Grid, verify
        >>> json.loads(verify(Grid(max_sites=3, vmax=(1,), t_wait=(0,)), ["prop1"])["prop1"].to_json())["status"]
        'held'
        """
        return json.dumps(self.to_dict())


class Verdicts(Mapping[str, Verdict]):
    """The verdicts of a sweep, by claim name, with the grid; as a dict or JSON here, and as a table or
    Markdown by :mod:`recurrence.verify.report`.

    ``grid`` is a :class:`~recurrence.verify.grid.Grid`, or a
    :class:`~recurrence.verify.sampled_grid.SampledGrid` for a sampled sweep; :attr:`mode` is the grid's.

    >>> Verdicts([], Grid(max_sites=1)).mode
    'exhaustive'
    """

    def __init__(self, verdicts: Iterable[Verdict], grid: Grid | SampledGrid) -> None:
        self._by_name = {v.name: v for v in verdicts}
        self.grid = grid
        self.mode: Literal["exhaustive", "sampled"] = grid.mode

    def __getitem__(self, name: str) -> Verdict:
        return self._by_name[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._by_name)

    def __len__(self) -> int:
        return len(self._by_name)

    def __repr__(self) -> str:
        return "Verdicts(" + ", ".join(f"{k}={v.status}" for k, v in self.items()) + ")"

    @property
    def exit_code(self) -> int:
        """``0`` when every claim was checked on every case and held (sampled: has no counterexample);
        ``1`` when one failed, was refuted or is unchecked (or there is no claim); else ``3``: some are
        ``incomplete`` (:data:`EXIT_CODES`).

        >>> Verdicts([], Grid(max_sites=1)).exit_code
        1
        """
        statuses = {v.status for v in self.values()}
        if not statuses or statuses & {"failed", "refuted", "unchecked"}:
            return 1
        return 3 if "incomplete" in statuses else 0

    def to_dict(self) -> dict[str, Any]:
        """``{"claims": {name: {"status", "checked", "failed", "skipped", "witness", "groups", …}}, "grid"}``,
        and ``"mode": "sampled"`` with per claim ``"attractors"`` and ``"states"`` for a sampled sweep.

        >>> Verdicts([], Grid(max_sites=1)).to_dict()["claims"]
        {}
        """
        out = {"claims": {k: v.to_dict() for k, v in self.items()}, "grid": self.grid.as_json()}
        return out if self.mode == "exhaustive" else {"mode": self.mode, **out}

    def to_json(self) -> str:
        """:meth:`to_dict` as indented JSON text.

        >>> Verdicts([], Grid(max_sites=1)).to_json().startswith("{")
        True
        """
        return json.dumps(self.to_dict(), indent=2)
