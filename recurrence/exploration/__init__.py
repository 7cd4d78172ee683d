"""Exploring a sector ``S(N, n)``: ``T`` on all of it, its attractors and basins, and its recurrent states.

The door is :func:`explore`: it checks the sector's memory once
(:mod:`~recurrence.exploration.budget`) and explores it on rotation classes
where the ring allows (:mod:`~recurrence.exploration.quotient`, built from
:mod:`~recurrence.exploration.classes`), else on the whole space
(:mod:`~recurrence.exploration.whole`); both engines step the states in chunks
(:mod:`~recurrence.exploration.steps`) and answer the same
:class:`Explored` protocol (:mod:`~recurrence.exploration.explored`), with the
same records (:mod:`~recurrence.exploration.summary`).  A :class:`Sector`
(:mod:`~recurrence.exploration.sector`) is the read-only view of a sector's
recurrent states that claims are written against.

>>> from recurrence.exploration import Sector, explore
>>> from recurrence.model import Ring
>>> sector = Sector.from_exploration(explore(Ring.uniform(12, 2, vmax=3, t_wait=2), 6))
>>> sector.size, sector.attractors()[0].period
(27, 3)
"""

from recurrence.exploration.budget import check_sectors, estimate_memory, largest_sector
from recurrence.exploration.engine import analyze_state_space, explore
from recurrence.exploration.explored import Explored, Representatives
from recurrence.exploration.quotient import QuotientExploration, explore_quotient
from recurrence.exploration.sector import SecondImages, Sector, StateSpaceNeeded
from recurrence.exploration.summary import Attractor, StateSpace
from recurrence.exploration.whole import Exploration, explore_whole, state_graph, successor_table

__all__ = [
    "Attractor",
    "Exploration",
    "Explored",
    "QuotientExploration",
    "Representatives",
    "SecondImages",
    "Sector",
    "StateSpace",
    "StateSpaceNeeded",
    "analyze_state_space",
    "check_sectors",
    "estimate_memory",
    "explore",
    "explore_quotient",
    "explore_whole",
    "largest_sector",
    "state_graph",
    "successor_table",
]
