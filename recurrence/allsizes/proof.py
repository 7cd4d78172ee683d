"""The record every proof for all ring sizes returns, and the sets of ring sizes it speaks of.

A :class:`BlockSet` is a set of ring sizes ``K >= 1`` (counted in blocks of the family): a finite part and
finitely many arithmetic progressions, kept in one canonical form (:meth:`BlockSet.of`) so that two equal
sets compare equal.  A :class:`Proof` says what was asked of a :class:`~recurrence.allsizes.lifted.Family`
(a pattern in ``T^k(S)``, or never in a recurrent state), the answer for every ``K`` at once and, when the
pattern occurs, the smallest witness, replayable with the reference step.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any, Literal

from recurrence.allsizes.lifted import Family
from recurrence.errors import ModelError, ResourceError
from recurrence.records import Witness

__all__ = ["BlockSet", "GraphSize", "Progression", "Proof", "ResourceError"]

MAX_MODULUS = 10**6
"""The largest common modulus a :class:`BlockSet` is brought to its canonical form with."""


@dataclass(frozen=True)
class Progression:
    """``{K >= start : K ≡ residue (mod modulus)}``.

    >>> 7 in Progression(5, 2, 1), 6 in Progression(5, 2, 1), 3 in Progression(5, 2, 1)
    (True, False, False)
    """

    start: int
    modulus: int
    residue: int

    def __post_init__(self) -> None:
        if self.start < 1 or self.modulus < 1 or not 0 <= self.residue < self.modulus:
            raise ModelError(f"a progression needs start >= 1, modulus >= 1 and 0 <= residue < modulus, "
                             f"got {self.start}, {self.modulus}, {self.residue}")

    def __contains__(self, k: object) -> bool:
        return isinstance(k, int) and k >= self.start and k % self.modulus == self.residue

    def first(self) -> int:
        """Its least element.

        >>> Progression(4, 3, 2).first()
        5
        """
        return self.start + (self.residue - self.start) % self.modulus

    def describe(self) -> str:
        """``{K ≥ 5 : K ≡ 1 mod 2}`` (from its least element), ``{K ≥ 5}`` for modulus 1.

        >>> Progression(4, 2, 1).describe()
        '{K ≥ 5 : K ≡ 1 mod 2}'
        """
        if self.modulus == 1:
            return f"{{K ≥ {self.start}}}"
        return f"{{K ≥ {self.first()} : K ≡ {self.residue} mod {self.modulus}}}"


@dataclass(frozen=True)
class BlockSet:
    """A set of ring sizes ``K >= 1``: ``finite`` and the union of ``progressions``.

    Build it with :meth:`of`, which brings it to its canonical form: the progressions share one start
    and one modulus, both as small as possible, and ``finite`` lies below that start.

    Examples
    --------
    >>> s = BlockSet.of([2, 3, 7], [Progression(5, 2, 1)])
    >>> s.describe(), 9 in s, 4 in s, s.smallest()
    ('K ∈ {2} ∪ {K ≥ 3 : K ≡ 1 mod 2}', True, False, 2)
    >>> BlockSet.of([1], [Progression(2, 1, 0)]).describe(), BlockSet.of([], []).describe()
    ('every K ≥ 1', 'no K')
    >>> BlockSet.of([], [Progression(3, 4, 1), Progression(3, 4, 3)]).to_dict()
    {'finite': [], 'progressions': [{'from': 2, 'mod': 2, 'residue': 1}]}
    """

    finite: tuple[int, ...]
    progressions: tuple[Progression, ...]

    @classmethod
    def of(cls, finite: Iterable[int], progressions: Iterable[Progression]) -> BlockSet:
        """The canonical :class:`BlockSet` of a finite part and progressions (any overlaps)."""
        fin = sorted({k for k in finite if k >= 1})
        progs = list(progressions)
        if not progs:
            return cls(tuple(fin), ())
        modulus = math.lcm(*(p.modulus for p in progs))
        if modulus > MAX_MODULUS:
            raise ResourceError(f"a set of ring sizes with common modulus {modulus:,} is above {MAX_MODULUS:,}")
        start = max([p.start for p in progs] + [k + 1 for k in fin])
        pattern = [any((start + r) in p for p in progs) for r in range(modulus)]
        period = next(q for q in range(1, modulus + 1)
                      if modulus % q == 0 and all(pattern[r] == pattern[r % q] for r in range(modulus)))

        def inside(k: int) -> bool:
            return k in fin or any(k in p for p in progs)

        while start > 1 and inside(start - 1) == inside(start - 1 + period):
            start -= 1  # the periodic tail reaches one further back
        residues = sorted({k % period for k in range(start, start + period) if inside(k)})
        below = tuple(k for k in range(1, start) if inside(k))
        return cls(below, tuple(Progression(start, period, r) for r in residues))

    def __contains__(self, k: object) -> bool:
        return isinstance(k, int) and (k in self.finite or any(k in p for p in self.progressions))

    def is_empty(self) -> bool:
        """Whether no ``K`` is in the set."""
        return not self.finite and not self.progressions

    def smallest(self) -> int | None:
        """The least ``K`` of the set (``None`` when empty)."""
        firsts = [*self.finite, *(p.first() for p in self.progressions)]
        return min(firsts) if firsts else None

    def up_to(self, most: int) -> tuple[int, ...]:
        """The elements ``K <= most``, increasing.

        >>> BlockSet.of([1], [Progression(4, 3, 0)]).up_to(10)
        (1, 6, 9)
        """
        return tuple(k for k in range(1, most + 1) if k in self)

    def to_dict(self) -> dict[str, Any]:
        """``{"finite": [...], "progressions": [{"from": K0, "mod": p, "residue": r}, ...]}``."""
        return {"finite": list(self.finite),
                "progressions": [{"from": p.start, "mod": p.modulus, "residue": p.residue}
                                 for p in self.progressions]}

    @classmethod
    def from_dict(cls, d: Any) -> BlockSet:
        """The inverse of :meth:`to_dict`.

        >>> s = BlockSet.of([2], [Progression(4, 2, 0)])
        >>> BlockSet.from_dict(s.to_dict()) == s
        True
        """
        try:
            return cls.of(d["finite"], [Progression(p["from"], p["mod"], p["residue"]) for p in d["progressions"]])
        except (KeyError, TypeError):
            raise ModelError("a set of ring sizes needs 'finite' and 'progressions' of 'from', 'mod', "
                             "'residue'") from None

    def describe(self) -> str:
        """``K ∈ {2, 3} ∪ {K ≥ 5 : K ≡ 1 mod 2}``; ``every K ≥ 1``; ``no K``."""
        if self.is_empty():
            return "no K"
        if not self.finite and self.progressions == (Progression(1, 1, 0),):
            return "every K ≥ 1"
        parts = ([("{" + ", ".join(map(str, self.finite)) + "}")] if self.finite else []) + [
            p.describe() for p in self.progressions]
        return "K ∈ " + " ∪ ".join(parts)


@dataclass(frozen=True)
class GraphSize:
    """The size of the graph a proof was decided on."""

    nodes: int
    edges: int

    def to_dict(self) -> dict[str, int]:
        """``{"nodes", "edges"}``.

        >>> GraphSize(3, 6).to_dict()
        {'nodes': 3, 'edges': 6}
        """
        return {"nodes": self.nodes, "edges": self.edges}


Question = Literal["image", "recurrent"]
Status = Literal["proved", "occurs", "unknown"]


@dataclass(frozen=True)
class Proof:
    """What was asked of a family, and the answer for every ring size ``K`` at once.

    Attributes
    ----------
    question : {"image", "recurrent"}
        A pattern in ``T^k(S)`` (``steps`` = k), or never in a recurrent state.
    family : Family
    patterns : tuple of str
        In the notation of :mod:`recurrence.patterns`.
    steps : int or None
    density : str or None
        A density restriction such as ``"<=1/2"``.
    status : {"proved", "occurs", "unknown"}
        ``proved``: no ring of the family shows a pattern; ``occurs``: the rings of :attr:`occurs_for` do.
    occurs_for : BlockSet
        Empty unless ``occurs``.
    witness : Witness or None
        The smallest: ``state`` is a state ``x`` whose ``T^k(x)`` shows a pattern (its note says where).
    graph : GraphSize
    reason : str
        One line: what was proved, or why unknown.
    certificate : object or None
        A certificate record (with ``to_dict()``), for the recurrent question.
    window : int or None
        The certificate's window.
    seconds : float or None
        How long deciding it took (shown, never compared; not in :meth:`to_dict`).

    Examples
    --------
    >>> p = Proof("image", Family(2, 2, 1), ("[1]01",), 2, None, "proved", BlockSet.of([], []), None,
    ...           GraphSize(10, 20), "no closed walk reads the pattern")
    >>> p.summary()
    'proved for every K ≥ 1'
    >>> import json; json.loads(p.to_json())["occurs_for"]
    {'finite': [], 'progressions': []}
    """

    question: Question
    family: Family
    patterns: tuple[str, ...]
    steps: int | None
    density: str | None
    status: Status
    occurs_for: BlockSet
    witness: Witness | None
    graph: GraphSize
    reason: str
    certificate: Any = None
    window: int | None = None
    seconds: float | None = field(default=None, compare=False)

    def summary(self) -> str:
        """The one-line answer."""
        if self.status == "proved":
            return "proved for every K ≥ 1"
        if self.status == "occurs":
            return f"occurs for {self.occurs_for.describe()}"
        return f"unknown: {self.reason}"

    def to_dict(self) -> dict[str, Any]:
        """Every field, JSON-ready: the witness with its ``steps``, the set as :meth:`BlockSet.to_dict`."""
        witness = None if self.witness is None else {**self.witness.to_dict(), "steps": self.steps}
        cert = self.certificate
        return {"question": self.question, "family": self.family.to_dict(), "patterns": list(self.patterns),
                "steps": self.steps, "density": self.density, "status": self.status,
                "occurs_for": self.occurs_for.to_dict(), "witness": witness, "graph": self.graph.to_dict(),
                "reason": self.reason,
                "certificate": cert.to_dict() if hasattr(cert, "to_dict") else cert, "window": self.window}

    def to_json(self) -> str:
        """:meth:`to_dict` as indented JSON text."""
        return json.dumps(self.to_dict(), indent=2, ensure_ascii=False)
