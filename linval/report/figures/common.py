"""What the figure families share: panel grids, ticks, verdict colours, names that fit.

* :func:`channel_axes` — one panel per channel, a given number to a row, in reading order;
* :func:`plain_ticks` and :func:`log_ticks` — ticks as plain numbers (no offset text, no minor
  labels);
* :func:`verdict_style` — a verdict's word and colour; :func:`short_name`, :func:`wrap`;
* :data:`CASE_CHANNELS` and :data:`INPUTS_DRAWN` — the channels and inputs drawn, from
  :mod:`linval.channels`.
"""

from __future__ import annotations

import math

from matplotlib.figure import Figure

from linval.channels import DRAWN, INPUT_CHANNELS
from linval.report.style import (
    FAIL,
    NEUTRAL,
    PASS,
)


# -- per-case figure --------------------------------------------------------------------------
def verdict_style(passed: bool | None) -> tuple[str, str]:
    return {True: ("pass", PASS), False: ("FAIL", FAIL), None: ("not judged", NEUTRAL)}[passed]


def channel_axes(fig: Figure, n: int, max_cols: int, gridspec: dict) -> list:
    """One panel per channel, ``max_cols`` to a row, in reading order; the cells of the last
    row left over are blanked."""
    ncol = min(max_cols, max(1, n))
    nrow = max(1, math.ceil(n / ncol))
    axes = fig.subplots(nrow, ncol, squeeze=False, gridspec_kw=gridspec)
    for j in range(n, nrow * ncol):
        axes[j // ncol][j % ncol].set_axis_off()
    return [axes[i // ncol][i % ncol] for i in range(n)]


def plain_ticks(ax, nbins: int = 4) -> None:
    """Few y ticks labelled as plain numbers (no offset text that could collide with a title).

    Ticks are most of matplotlib's drawing time; four per panel are plenty to read a value.
    """
    from matplotlib.ticker import FuncFormatter, MaxNLocator

    ax.yaxis.set_major_locator(MaxNLocator(nbins=nbins, steps=[1, 2, 2.5, 5, 10]))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:.3g}"))


def log_ticks(axis) -> None:
    """Log axis ticks at 1, 2, 5 × 10^k labelled as plain numbers; no minor labels."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullLocator

    axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    axis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:.3g}"))
    axis.set_minor_locator(NullLocator())  # 1-2-5 majors carry the grid; minors cost time


def short_name(name: str) -> str:
    return {"alpha": "α", "theta": "θ", "gamma": "γ", "tau": "τ", "az": "a_z"}.get(name, name)


def wrap(text: str, width: int) -> str:
    import textwrap

    return "\n".join(textwrap.wrap(text, width)) or text


#: Channels drawn in a case figure, in this order (w is left out: α = w/V0 shows it).
CASE_CHANNELS: tuple[str, ...] = DRAWN
#: Every input a case may drive, in the order panels show them.
INPUTS_DRAWN = INPUT_CHANNELS
