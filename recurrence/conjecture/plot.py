"""The fundamental diagram of a conjecture: the exact points, the fitted pieces and the exceptions.

matplotlib is imported here only, when a figure is asked for.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

from recurrence.conjecture.record import Conjecture

__all__ = ["conjecture_figure"]


def conjecture_figure(c: Conjecture) -> Any:
    """One figure: every branch's points (ρ, ⟨V⟩), its pieces drawn over their intervals, its exceptions marked.

    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from recurrence.conjecture import conjecture
    >>> fig = conjecture_figure(conjecture(spacing=0, vmax=1, rule="fi", max_sites=6, held_out=False))
    >>> [t.get_text() for t in fig.axes[0].get_legend().get_texts()][:2]
    ['exact points', 'piece 1: 1']
    """
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for bi, b in enumerate(c.branches):
        label = "" if b.branch == "single" else f" ({b.branch})"
        xs = [float(Fraction(k, n)) for n, k, _ in b.points]
        ys = [float(v) for _, _, v in b.points]
        ax.scatter(xs, ys, s=12, color="0.3" if bi == 0 else "0.6", zorder=3, label=f"exact points{label}")
        for k, p in enumerate(b.pieces):
            colour = colours[(k + 3 * bi) % len(colours)]
            if p.lower == p.upper:
                v = p.function(p.lower)
                ax.plot([float(p.lower)], [float(v or 0)], "s", color=colour, label=f"piece {k + 1}{label}: "
                        f"{p.function.text()}")
                continue
            grid = [p.lower + (p.upper - p.lower) * i / 200 for i in range(201)]
            pts = [(float(x), float(y)) for x in grid if x > 0 and (y := p.function(x)) is not None]
            ax.plot([x for x, _ in pts], [y for _, y in pts], color=colour, lw=1.6,
                    label=f"piece {k + 1}{label}: {p.function.text()}")
        if b.exceptions:
            ax.scatter([float(e.density) for e in b.exceptions], [float(e.value) for e in b.exceptions],
                       marker="x", s=40, color="red", zorder=4, label=f"exceptions{label}")
    ax.set_xlabel("density ρ")
    ax.set_ylabel("⟨V⟩")
    ax.set_xlim(0, 1.02)
    ax.set_ylim(bottom=0)
    ax.set_title(c.family.describe(), fontsize=9)
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    return fig
