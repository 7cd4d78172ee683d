"""The door to the engines: :func:`explore` checks a sector's memory once and explores it on rotation
classes where the ring allows, else on the whole space; :func:`analyze_state_space` is its summary.
"""

from __future__ import annotations

from recurrence._resources import check_jobs
from recurrence.exploration.budget import check_sectors
from recurrence.exploration.explored import Explored
from recurrence.exploration.quotient import explore_quotient
from recurrence.exploration.summary import StateSpace
from recurrence.exploration.whole import explore_whole
from recurrence.model import Ring
from recurrence.symmetry import Rotations
from recurrence.validate import check_bool

__all__ = ["analyze_state_space", "explore"]


def explore(
    ring: Ring, cars: int, *, max_memory: int | None = None, progress: bool | None = False, jobs: int = 1,
    symmetry: bool = True,
) -> Explored:
    """Enumerate ``S(N, n)``, apply ``T`` to all of it and analyse the functional graph.

    On a ring mapped to itself by a rotation the work is done on the rotation
    classes (:mod:`recurrence.exploration.quotient`), with the same answers;
    ``symmetry=False`` forces the whole space (:mod:`recurrence.exploration.whole`).

    Parameters
    ----------
    max_memory : int, optional
        Refuse (before allocating) when the estimate exceeds this many bytes;
        default 80% of the memory available now (:func:`~recurrence.exploration.budget.check_sectors`).
    progress : bool or None
        Draw progress bars; ``None`` draws them only on a terminal.
    jobs : int
        Processes that step the chunks (see :func:`~recurrence.exploration.whole.successor_table`).
    symmetry : bool
        Work on the rotation classes when the ring has a rotation symmetry (default).

    Raises
    ------
    MemoryLimitError
        If the run would not fit.

    Examples
    --------
    >>> e = explore(Ring.uniform(12, 2, vmax=3, t_wait=2), 6)
    >>> e.summary().size, e.summary().recurrent, type(e).__name__
    (3612, 27, 'QuotientExploration')
    >>> explore(Ring.uniform(12, 2, vmax=3, t_wait=2), 6, symmetry=False).attractors() == e.attractors()
    True
    """
    check_jobs(jobs)
    check_bool("symmetry", symmetry)
    check_sectors(ring, [cars], max_memory, symmetry=symmetry)
    if symmetry and Rotations.of(ring) is not None:
        return explore_quotient(ring, cars, progress=progress, jobs=jobs)
    return explore_whole(ring, cars, progress=progress, jobs=jobs)


def analyze_state_space(
    ring: Ring, cars: int, *, max_memory: int | None = None, progress: bool | None = False, jobs: int = 1,
    symmetry: bool = True,
) -> StateSpace:
    """The basin-field summary of ``T`` on ``S(N, n)``.

    Examples
    --------
    The second worked example's ring with its six cars:

    >>> ss = analyze_state_space(Ring.uniform(12, 2, vmax=3, t_wait=2), 6)
    >>> ss.size, ss.recurrent, len(ss.attractors), ss.ensemble_mean_speed
    (3612, 27, 9, Fraction(2, 3))
    """
    return explore(ring, cars, max_memory=max_memory, progress=progress, jobs=jobs, symmetry=symmetry).summary()
