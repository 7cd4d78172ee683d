"""The all-sizes table: each claim stated as patterns, per family, proved / fails / unknown."""

from __future__ import annotations

from recurrence.allsizes.table import all_sizes_table, families
from recurrence.claims import CLAIMS, Claim, PatternForm
from recurrence.exploration import Sector
from recurrence.model import format_state
from recurrence.patterns import check_pattern
from recurrence.records import Witness


def _never_recurrent(sector: Sector) -> Witness | None:
    r = check_pattern(sector.explored, "[1]10")
    return None if r.absent_from is not None else sector.witness(r.witness, "[1]10 in a recurrent state")


MINE = Claim("booth_pair", "a ready booth car never has a car ahead and an empty site after it",
             "pattern [1]10 in no recurrent state", applies=lambda ring, cars: ring.spacing == 2 and ring.t_wait == 1,
             check=_never_recurrent, patterns=(PatternForm(("[1]10",)),))


def test_lemma3() -> None:
    cells = all_sizes_table([CLAIMS["lemma3"]], families([1, 2], [2], [0, 1]), max_window=2, max_sites=6)
    assert [(c.family.spacing, c.answer) for c in cells] == [(1, "fails"), (2, "unknown")]
    w = cells[0].witness
    assert w is not None and w.state is not None and format_state(w.ring, w.state) == "[0][0][1][1]"
    assert "11 never in a recurrent state with rho <=1/2" in cells[1].note


def test_a_user_claim_is_proved() -> None:
    (cell,) = all_sizes_table([MINE], families([2], [2], [1]), max_sites=6)
    assert cell.answer == "proved" and cell.describe() == "proved for every K"
    assert cell.proofs[0].certificate is not None
