"""A claim of your own, checked like the paper's: at rho <= 1/2 with t_wait = 0, no recurrent state
has two adjacent cars (the first half of Lemma 3, without its hypothesis V_max > 1).

Check it over the default grid of rings, with witnesses:

    recurrence verify --claims-from examples/no_adjacent_cars.py

or run this file (``python examples/no_adjacent_cars.py``) for its verdict from Python, on the rings with
t_wait = 0 and N <= 10.
"""

from fractions import Fraction

from recurrence import Claim, Grid, verify
from recurrence.verify.report import verdicts_table


def applies(ring, cars):
    """The claim's hypothesis: no waiting at the booths, at most half of the sites filled."""
    return ring.t_wait == 0 and Fraction(cars, ring.sites) <= Fraction(1, 2)


def check(sector):
    """A plain loop over the recurrent states; a witness for the first pair of adjacent cars."""
    n = sector.ring.sites
    for state in sector.states():
        for x in range(n):
            if state.occupied(x) and state.occupied(x + 1):
                return sector.witness(state, f"the cars at sites {x} and {(x + 1) % n} are adjacent")
    return None


no_adjacent_cars = Claim(
    "no_adjacent_cars",
    quote="at rho <= 1/2 and t_wait = 0 no recurrent state has two adjacent cars",
    precise="t_wait = 0, n/N <= 1/2: no recurrent state of S(N, n) has cars on two adjacent sites",
    applies=applies,
    check=check,
    hypothesis="t_wait = 0 and rho <= 1/2",
)

if __name__ == "__main__":
    verdicts = verify(Grid(max_sites=10, t_wait=(0,)), [no_adjacent_cars])
    print(verdicts_table(verdicts))
    raise SystemExit(verdicts.exit_code)
