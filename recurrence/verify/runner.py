"""The claim runner: a ring's claims run on its cases, a claim that raises told apart from one that fails.

:func:`check_ring` runs claims on every car count of one ring (a sector explored
once for every claim that applies to it); :func:`claim_applies` and
:func:`run_check` run one claim's ``applies`` and ``check`` on a case, recording
in ``broken`` (claim name to what went wrong) a claim whose code raised or
returned something other than a witness, so that the sweep stops on it with one
line and keeps the ring's other results (:class:`ClaimRunError`).  Both sweeps,
exhaustive and sampled, run their claims through these.

Examples
--------
>>> [(r.claim, [o.status for o in r.outcomes]) for r in check_ring(Ring.uniform(4, 2, 2, 0), ["lemma3"])]
[('lemma3', ['ok', 'ok', 'ok', 'ok'])]
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping

from recurrence.claims import Claim, resolve_claims
from recurrence.consistency import recurrent_witnesses, witness_problem
from recurrence.errors import ClaimError, ModelTypeError
from recurrence.exploration import Sector, explore
from recurrence.indexing import state_space_size
from recurrence.model import Ring
from recurrence.records import Outcome, RingResult, Witness
from recurrence.validate import show
from recurrence.verify.fingerprint import claim_fingerprint
from recurrence.verify.grid import MAX_STATES

__all__ = [
    "ClaimRunError",
    "case_words",
    "check_returned",
    "check_ring",
    "claim_applies",
    "claims_of_run",
    "exhaustive_cases",
    "raise_broken",
    "run_check",
    "run_claims",
]


class ClaimRunError(ClaimError):
    """A claim's code raised (or returned something other than a witness) on a ring; carries the
    results of the ring's other claims so that they can still be stored.

    >>> ClaimRunError("c", "claim c raised", []).claim
    'c'
    """

    def __init__(self, claim: str, message: str, results: list[RingResult]) -> None:
        super().__init__(message)
        self.claim, self.results = claim, results


def run_claims(claims: Iterable[Claim | str] | None) -> tuple[Claim, ...]:
    """Claim objects from claims or built-in names; ``None`` is every built-in claim.

    >>> [c.name for c in run_claims("lemma3")]
    ['lemma3']
    """
    if claims is None:
        return resolve_claims()
    if not isinstance(claims, str | Claim | Iterable):
        raise ModelTypeError(f"claims must be Claim objects or claim names, got {show(claims)}")
    claims = [claims] if isinstance(claims, (str, Claim)) else list(claims)
    wrong = [c for c in claims if not isinstance(c, (str, Claim))]
    if wrong:
        raise ModelTypeError(f"claims must be Claim objects or claim names, got {show(wrong[0])}")
    out = tuple(c if isinstance(c, Claim) else resolve_claims([c])[0] for c in claims)
    if not out:
        raise ClaimError("no claim to check (claims=None checks every built-in claim)")
    return out


def claims_of_run(claims: Iterable[Claim | str] | None) -> tuple[Claim, ...]:
    """The claims of a sweep (default: every built-in one), each name once.

    >>> claims_of_run(["prop1", "prop1"])
    Traceback (most recent call last):
    ...
    recurrence.errors.ClaimError: two claims of the run are named prop1 (from built-in)
    """
    chosen = run_claims(claims)
    names = [c.name for c in chosen]
    twice = next((n for n in names if names.count(n) > 1), None)
    if twice is not None:
        sources = " and ".join(sorted({c.source for c in chosen if c.name == twice}))
        raise ClaimError(f"two claims of the run are named {twice} (from {sources})")
    return chosen


def case_words(c: Claim, ring: Ring, cars: int | None) -> str:
    """The claim and the case, as an error line names them.

    >>> from recurrence.claims import claim
    >>> case_words(claim("prop1"), Ring.uniform(4, 2, 2, 0), 3)
    'claim prop1 (built-in) on N = 4, booths [0, 2], V_max = 2, t_wait = 0, n = 3'
    """
    case = f"N = {ring.sites}, booths {list(ring.booths)}, V_max = {ring.vmax}, t_wait = {ring.t_wait}"
    return f"claim {c.name} ({c.source}) on {case}" + ("" if cars is None else f", n = {cars}")


def claim_applies(c: Claim, ring: Ring, cars: int, broken: dict[str, str]) -> bool:
    """Whether ``c`` speaks of this case (``cars = 0``: of the ring); ``False`` for a claim already broken,
    and for one whose ``applies`` raises (recorded in ``broken``).

    >>> from recurrence.claims import claim
    >>> claim_applies(claim("lemma3"), Ring.uniform(4, 2, 2, 0), 2, {})
    True
    """
    if c.name in broken or ring.rule not in c.rules:
        return False
    try:
        return bool(c.applies(ring, cars))
    except (Exception, SystemExit) as exc:  # a user's predicate may raise anything, exit included
        broken[c.name] = f"{case_words(c, ring, cars)}: applies raised {type(exc).__name__}: {exc}"
        return False


def run_check(c: Claim, ring: Ring, cars: int | None, check: Callable[..., object],
              outcomes: dict[str, list[Outcome]], broken: dict[str, str]) -> None:
    """Run one check and append its outcome to ``outcomes[c.name]``, or record in ``broken`` what went wrong.

    >>> from recurrence.claims import claim
    >>> ring, out = Ring.uniform(4, 2, 2, 0), {"prop1": []}
    >>> run_check(claim("prop1"), ring, None, lambda: 5, out, broken := {})
    >>> broken["prop1"]
    'claim prop1 (built-in) on N = 4, booths [0, 2], V_max = 2, t_wait = 0: check returned int, not a Witness or None'
    """
    try:
        w = check()
    except (Exception, SystemExit) as exc:  # a user's check may raise anything, exit included
        broken[c.name] = f"{case_words(c, ring, cars)}: check raised {type(exc).__name__}: {exc}"
        return
    problem = check_returned(c, w, ring, cars)
    if problem is not None:
        broken[c.name] = f"{case_words(c, ring, cars)}: check returned {problem}"
        return
    outcomes[c.name].append(Outcome(cars, "ok") if w is None else Outcome(cars, "failed", w))  # type: ignore[arg-type]


def check_returned(c: Claim, w: object, ring: Ring, cars: int | None) -> str | None:
    """What is wrong with what a check returned for a case (words after "check returned"), or ``None``:
    a witness must be one the store would read back (:func:`recurrence.consistency.witness_problem`).

    >>> from recurrence.claims import claim
    >>> check_returned(claim("prop1"), "no", Ring.uniform(4, 2, 2, 0), 2)
    'str, not a Witness or None'
    """
    if w is None:
        return None
    if not isinstance(w, Witness):
        return f"{type(w).__name__}, not a Witness or None"
    problem = witness_problem(w, ring, cars, recurrent=bool(recurrent_witnesses([c])))
    return None if problem is None else f"a witness that {problem}"


def raise_broken(broken: Mapping[str, str], results: list[RingResult]) -> None:
    """Raise :class:`ClaimRunError` for the first broken claim, with the ring's other ``results``.

    >>> raise_broken({}, [])
    """
    if broken:
        name, message = next(iter(broken.items()))
        raise ClaimRunError(name, message, results)


def check_ring(
    ring: Ring,
    claims: Iterable[Claim | str] | None = None,
    *,
    max_states: int = MAX_STATES,
    max_memory: int | None = None,
    run: str = "",
    fingerprints: Mapping[str, str] | None = None,
    symmetry: bool = True,
) -> list[RingResult]:
    """Claims on every car count of ``ring``: one :class:`~recurrence.records.RingResult` per claim.

    A sector is explored once for all the claims that apply to it; one above
    ``max_states`` states is ``"skipped"``.  ``fingerprints`` (claim name to
    fingerprint) saves recomputing them ring after ring in a sweep.  With
    ``symmetry`` (the default) a ring mapped to itself by a rotation is explored
    on rotation classes (:mod:`recurrence.exploration.quotient`): the same outcomes and witnesses.

    Raises
    ------
    ClaimError
        If a claim's ``applies`` or ``check`` raised or returned something
        other than a witness or ``None``; the message names the claim, its
        source and the case.

    Examples
    --------
    >>> [o.status for o in check_ring(Ring.uniform(5, 1, 2, 1), ["lemma2"])[0].outcomes]
    ['ok', 'ok', 'failed', 'ok', 'ok']
    """
    todo = list(run_claims(claims))
    outcomes: dict[str, list[Outcome]] = {c.name: [] for c in todo}
    broken: dict[str, str] = {}  # claim name -> what went wrong; such a claim is dropped from the ring
    for c in todo:
        if c.level == "ring" and claim_applies(c, ring, 0, broken):
            run_check(c, ring, None, lambda c=c: c.check(ring), outcomes, broken)
    for cars in range(1, ring.sites + 1):
        here = [c for c in todo if c.level == "sector" and claim_applies(c, ring, cars, broken)]
        if not here:
            continue
        if state_space_size(ring, cars) > max_states:
            for c in here:
                outcomes[c.name].append(Outcome(cars, "skipped"))
            continue
        sector = Sector.from_exploration(explore(ring, cars, max_memory=max_memory, symmetry=symmetry))
        for c in here:
            run_check(c, ring, cars, lambda c=c, sector=sector: c.check(sector), outcomes, broken)
    keys = fingerprints or {c.name: claim_fingerprint(c) for c in todo}
    results = [RingResult(c.name, keys[c.name], ring, max_states, tuple(outcomes[c.name]), run)
               for c in todo if c.name not in broken]
    raise_broken(broken, results)
    return results


def exhaustive_cases(c: Claim, ring: Ring) -> tuple[int | None, ...]:
    """The car counts :func:`check_ring` gives ``c`` outcomes for on ``ring`` (``None``: the ring itself).

    >>> exhaustive_cases(resolve_claims(["lemma3"])[0], Ring.uniform(4, 2, 2, 0))
    (1, 2, 3, 4)
    """
    broken: dict[str, str] = {}
    if c.level == "ring":
        out: tuple[int | None, ...] = (None,) if claim_applies(c, ring, 0, broken) else ()
    else:
        out = tuple(n for n in range(1, ring.sites + 1) if claim_applies(c, ring, n, broken))
    if broken:
        raise ClaimError(next(iter(broken.values())))
    return out


