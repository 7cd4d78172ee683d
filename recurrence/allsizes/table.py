"""The claims stated as patterns, decided for every ring size of each family of a grid.

For each claim with pattern forms (:class:`recurrence.claims.PatternForm`) and each family it applies to,
:func:`all_sizes_table` runs the proof of every form — :func:`~recurrence.allsizes.image.prove_image` for a
form about ``T^k(S)``, :func:`~recurrence.allsizes.recurrent.prove_recurrent` for one about recurrent
states — and answers

- ``proved``: every form is proved for every ring size ``K``;
- ``fails``: the exhaustive sweep of the family's small rings (the claim's own check on every sector)
  found a witness, or a form's image proof found rings where the pattern occurs;
- ``unknown``: neither, with the reasons.

A proved cell whose small rings the sweep refutes would be a bug; it is reported as ``conflict``.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

from recurrence.allsizes.lifted import Family
from recurrence.allsizes.proof import Proof
from recurrence.claims import Claim
from recurrence.errors import ModelError, ResourceError
from recurrence.model import State, format_state
from recurrence.records import Witness

__all__ = ["AllSizesCell", "all_sizes_table", "families"]

Answer = Literal["proved", "fails", "unknown", "conflict"]


@dataclass(frozen=True)
class AllSizesCell:
    """One claim on one family: the answer, the proofs tried, and a witness when it fails."""

    claim: str
    family: Family
    answer: Answer
    proofs: tuple[Proof, ...]
    witness: Witness | None
    note: str

    def describe(self) -> str:
        """The cell in words."""
        if self.answer == "proved":
            return "proved for every K"
        w = self.witness
        if w is not None and w.state is not None:
            return (f"{self.answer}: N = {w.ring.sites}, n = {w.cars}, {format_state(w.ring, w.state)} "
                    f"({w.note})")
        return f"{self.answer}: {self.note}"

    def to_dict(self) -> dict[str, Any]:
        """The claim, family, answer, witness and the proofs' records."""
        return {"claim": self.claim, "family": self.family.to_dict(), "answer": self.answer, "note": self.note,
                "witness": None if self.witness is None else self.witness.to_dict(),
                "proofs": [p.to_dict() for p in self.proofs]}

    def to_json(self) -> str:
        """:meth:`to_dict` as JSON text."""
        return json.dumps(self.to_dict(), ensure_ascii=False)


def families(spacings: Iterable[int], vmaxes: Iterable[int], t_waits: Iterable[int]) -> tuple[Family, ...]:
    """Every family of the grid, rule ``tollbooth`` (the paper's claims speak of it alone).

    >>> [f.describe() for f in families([2], [2], [0, 1])]
    ['booths every 2 sites, V_max = 2, t_wait = 0', 'booths every 2 sites, V_max = 2, t_wait = 1']
    """
    return tuple(Family(s, v, t) for s in spacings for v in vmaxes for t in t_waits)


def _applies(claim: Claim, family: Family, blocks: int = 4) -> bool:
    if family.rule not in claim.rules:
        return False
    return any(claim.applies(family.ring(k), n) for k in range(1, blocks + 1)
               for n in range(family.ring(k).sites + 1))


def _sweep(claim: Claim, family: Family, max_sites: int) -> Witness | None:
    """The first witness of the claim's own check on the family's rings of at most ``max_sites`` sites."""
    from recurrence.exploration import Sector, explore

    for k in range(1, max_sites // family.period + 1):
        ring = family.ring(k)
        for n in range(ring.sites + 1):
            if claim.applies(ring, n):
                witness = claim.check(Sector.from_exploration(explore(ring, n)))
                if witness is not None:
                    return witness
    return None


MAX_TILES = 64
"""The most copies of an image proof's witness ring tried to meet a claim's hypothesis."""


def _within(claim: Claim, family: Family, witness: Witness | None) -> Witness | None:
    """The image proof's witness repeated round the fewest copies of its ring that the claim applies to.

    A proof's smallest witness may be a ring so small that the pattern wraps round it, outside the claim's
    hypothesis. ``T`` commutes with the rotation by a ring's length, so the state repeated ``m`` times on the
    ring of ``m`` times the blocks has ``T^k`` of it repeated too, and shows the pattern without wrapping.

    >>> from recurrence.claims import CLAIMS
    >>> from recurrence.allsizes.image import prove_image
    >>> small = prove_image(Family(2, 2, 1), ["[1]01"], 2).witness
    >>> small.ring.sites, _within(CLAIMS["lemma2_key_step"], Family(2, 2, 1), small).ring.sites
    (2, 4)
    """
    if witness is None or witness.state is None or witness.cars is None:
        return witness
    blocks = witness.ring.sites // family.period
    for m in range(1, MAX_TILES + 1):
        ring = family.ring(blocks * m)
        if claim.applies(ring, witness.cars * m):
            start = None if witness.start is None else State(witness.start.cells * m)
            return Witness(ring, witness.cars * m, State(witness.state.cells * m), witness.note, start)
    return witness


def _prove(family: Family, form: Any, max_window: int) -> Proof | str:
    from recurrence.allsizes.image import prove_image
    from recurrence.allsizes.recurrent import prove_recurrent

    try:
        if form.steps is not None:
            return prove_image(family, list(form.patterns), form.steps)
        return prove_recurrent(family, list(form.patterns), density=form.density, max_window=max_window)
    except (ModelError, ResourceError) as exc:  # a pattern the family cannot hold, or refused up front: too large
        return str(exc)


def _cell(claim: Claim, family: Family, max_window: int, max_sites: int) -> AllSizesCell:
    done = [_prove(family, form, max_window) for form in claim.patterns]
    proofs = tuple(p for p in done if isinstance(p, Proof))
    witness = _sweep(claim, family, max_sites)
    if len(proofs) == len(done) and all(p.status == "proved" for p in proofs):
        if witness is not None:
            return AllSizesCell(claim.name, family, "conflict", proofs, witness, "proved, yet the sweep refutes it")
        return AllSizesCell(claim.name, family, "proved", proofs, None, "every pattern form proved for every K")
    if witness is not None:
        return AllSizesCell(claim.name, family, "fails", proofs, witness, "the sweep's witness")
    occurs = [p for p in proofs if p.status == "occurs"]
    if occurs:
        return AllSizesCell(claim.name, family, "fails", proofs, _within(claim, family, occurs[0].witness),
                            f"{', '.join(occurs[0].patterns)} {occurs[0].summary()}")
    reasons = {f"{form.describe()}: {p if isinstance(p, str) else p.reason}": None
               for form, p in zip(claim.patterns, done, strict=True) if isinstance(p, str) or p.status != "proved"}
    return AllSizesCell(claim.name, family, "unknown", proofs, None, " | ".join(reasons))


def all_sizes_table(claims: Sequence[Claim], grid: Iterable[Family], *, max_window: int = 3,
                    max_sites: int = 8) -> tuple[AllSizesCell, ...]:
    """One cell per claim with pattern forms and family of ``grid`` it applies to (module docstring).

    Examples
    --------
    >>> from recurrence.claims import CLAIMS
    >>> [c.answer for c in all_sizes_table([CLAIMS["lemma3"]], families([1], [2], [0]), max_window=2)]
    ['fails']
    """
    return tuple(_cell(c, f, max_window, max_sites) for c in claims if c.patterns for f in grid if _applies(c, f))
