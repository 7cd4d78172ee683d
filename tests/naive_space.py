"""Naive twins of the engines, for the equality tests: the functional graph of a successor list, and every
answer of an exploration of a sector, from the reference step on each state."""

from __future__ import annotations

from dataclasses import dataclass

from recurrence.graph import RECURRENT
from recurrence.indexing import StateIndex
from recurrence.model import Ring
from recurrence.rules import step


def naive_graph(succ: list[int]) -> dict[str, object]:
    """Everything :func:`recurrence.graph.analyze_functional_graph` reports about the map ``s -> succ[s]``,
    by the most direct method."""
    size = len(succ)
    images, current = [size], set(range(size))
    while True:
        nxt = {succ[s] for s in current}
        if len(nxt) == len(current):
            break
        images.append(len(nxt))
        current = nxt
    recurrent = current
    cycles = {}
    for s in recurrent:
        cyc, x = [s], succ[s]
        while x != s:
            cyc.append(x)
            x = succ[x]
        start = cyc.index(min(cyc))
        cycles[min(cyc)] = cyc[start:] + cyc[:start]
    order = sorted(cycles)
    depth, attractor = [], []
    for s in range(size):
        d, x = 0, s
        while x not in recurrent:
            x, d = succ[x], d + 1
        depth.append(d)
        attractor.append(order.index(min(cycles[min(k for k, c in cycles.items() if x in c)])))
    indeg = [0] * size
    for s in succ:
        indeg[s] += 1
    return {"images": tuple(images), "cycles": [cycles[k] for k in order], "depth": depth,
            "attractor": attractor, "indeg": indeg, "recurrent": recurrent}


@dataclass(frozen=True)
class NaiveSpace:
    """``T`` on every state of a sector, by :func:`recurrence.rules.step`, and what follows from it directly."""

    index: StateIndex
    successor: list[int]
    images: list[set[int]]  # T^0(S), T^1(S), ... until it stops shrinking
    cycles: list[list[int]]  # each from its smallest state in orbit order, by smallest state
    transient: list[int]
    attractor: list[int]

    def height(self, s: int) -> int:
        """The largest ``k`` with ``s`` in ``T^k(S)``, :data:`~recurrence.graph.RECURRENT` on cycles."""
        if s in self.images[-1]:
            return RECURRENT
        return max(k for k, image in enumerate(self.images) if s in image)

    def preimage_chain(self, s: int, h: int) -> int:
        """``h`` steps back from ``s``, each time to the smallest preimage one height below."""
        for _ in range(h):
            below = self.height(s) - 1
            s = min(p for p, t in enumerate(self.successor) if t == s and self.height(p) == below)
        return s


def naive_space(ring: Ring, cars: int) -> NaiveSpace:
    """Every state of ``S(N, n)`` stepped one by one."""
    index = StateIndex(ring, cars)
    succ = [index.rank(step(ring, index.unrank(i)).state) for i in range(index.size)]
    g = naive_graph(succ)
    images, current = [set(range(index.size))], set(range(index.size))
    while len(nxt := {succ[s] for s in current}) < len(current):
        images.append(nxt)
        current = nxt
    return NaiveSpace(index, succ, images, g["cycles"], g["depth"], g["attractor"])  # type: ignore[arg-type]
