"""The evidence behind one channel's diagnosis, drawn (:mod:`linval.validation.evidence`).

:func:`evidence_figure` shows what decided it: the model part per unit amplitude at each
amplitude flown (constant for a model error, falling for a kink, rising for higher-order
terms) with the threshold and the part extrapolated from the finer steps (where it moved, the
integration was not first order), the even part's growth against the slopes 1 (kink) and 2
(smooth), and the error's parts against time — or, for an unstable model, both responses up
to the departure, the window the comparison is made over shaded.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import FormatStrFormatter, NullFormatter

from linval.report.figures.common import plain_ticks, short_name, wrap
from linval.report.style import (
    A4_LANDSCAPE,
    BAND,
    ERROR,
    LINEAR,
    NEUTRAL,
    NONLINEAR,
    display,
    style,
)


def evidence_figure(result, channel: str | None = None, path: str | Path | None = None) -> Figure:
    """The evidence of ``channel``'s diagnosis in a decomposed case (default: the first judged
    channel with the case's diagnosis)."""
    d = result.decomposition
    if d is None:
        raise ValueError("the case was not decomposed (validate with decompose=True)")
    ch = channel or _channel_of(result)
    cp = d.channel(ch)
    with style():
        fig = Figure(figsize=A4_LANDSCAPE)
        fig.suptitle(
            wrap(f"{result.condition_model.op.label} — {short_name(ch)}: {cp.diagnosis}", 140),
            fontsize=10,
            fontweight="bold",
            y=0.985,
        )
        fig.text(0.06, 0.915, wrap(cp.evidence, 190), fontsize=7, va="top")
        gs = fig.add_gridspec(2, 2, left=0.07, right=0.98, top=0.8, bottom=0.08, hspace=0.45)
        ev = cp.measured
        if cp.diagnosis == "unstable" or ev is None:
            _departure_panel(fig.add_subplot(gs[:, :]), result, ch, cp)
        else:
            _per_unit_panel(fig.add_subplot(gs[0, 0]), ev, d.model_threshold)
            _even_panel(fig.add_subplot(gs[0, 1]), ev)
            _parts_panel(fig.add_subplot(gs[1, :]), result, ch, cp)
        if path is not None:
            fig.savefig(path)
    return fig


def _channel_of(result) -> str:
    d = result.decomposition
    judged = [r.name for r in result.comparison.channels if r.passed is not None]
    for c in d.channels:
        if c.diagnosis == d.diagnosis and (c.name in judged or not judged):
            return c.name
    return d.channels[0].name


def _per_unit_panel(ax, ev, threshold: float) -> None:
    mags = sorted(ev.per_unit)
    x = np.array(mags) / ev.reference
    y = np.array([100 * ev.per_unit[m] for m in mags])
    ax.plot(x, y, "o-", color=NONLINEAR, label="measured at each amplitude")
    ax.axhline(
        100 * threshold,
        color=NEUTRAL,
        ls="--",
        lw=0.8,
        label=f"threshold {100 * threshold:g} % (linval's)",
    )
    ax.plot([x[-1]], [100 * ev.model], "s", color=ERROR, label="fitted (cubic taken out)")
    if ev.model_fine is not None:
        ax.plot(
            [x[-1]], [100 * ev.model_fine], "^", color=LINEAR, label="integration from dt/2, dt/4"
        )
    ax.set_xscale("log", base=2)
    ax.set_xticks(x, [_frac(v) for v in x])
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("amplitude (the case's = a)")
    ax.set_ylabel("model part per unit amplitude [% of peak]")
    ax.set_ylim(bottom=0)
    verdict = {True: "linear in a", False: "not linear in a", None: "one amplitude"}
    ax.set_title(f"model part: {verdict[ev.linear_in_a]}", loc="left", fontsize=8.5)
    ax.legend(fontsize=6.5, loc="best")


def _even_panel(ax, ev) -> None:
    mags = sorted(ev.per_unit)[-2:]
    if ev.even_order is None or ev.even <= 0 or len(mags) < 2:
        ax.text(0.5, 0.5, "even part: too small to measure", ha="center", transform=ax.transAxes)
        ax.set_axis_off()
        return
    x = np.array(mags) / ev.reference
    top = 100 * ev.even
    y = top * (x / x[-1]) ** ev.even_order
    ax.loglog(x, y, "o-", color=NONLINEAR, label=f"even part (order {ev.even_order:.2g})")
    for order, ls in ((1, ":"), (2, "--")):
        ax.loglog(
            x,
            top * (x / x[-1]) ** order,
            ls=ls,
            color=NEUTRAL,
            lw=0.8,
            label="slope 1: a kink" if order == 1 else "slope 2: smooth",
        )
    ax.set_xticks(x, [_frac(v) for v in x])
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.yaxis.set_major_formatter(FormatStrFormatter("%.3g"))
    ax.yaxis.set_minor_formatter(FormatStrFormatter("%.2g"))
    ax.set_xlabel("amplitude")
    ax.set_ylabel("even part [% of peak]")
    ax.set_title("how the even part grows", loc="left", fontsize=8.5)
    ax.legend(fontsize=6.5, loc="best")


def _parts_panel(ax, result, ch: str, cp) -> None:
    d = result.decomposition
    t = d.time
    du, k = display(cp.unit)
    n = t.size
    ax.plot(t, (result.nonlinear[ch][:n] - result.linear[ch][:n]) * k, color="black", lw=1.0,
            label="total error")  # fmt: skip
    for part, color, ls in (("nonlinear", NONLINEAR, "-"), ("model", ERROR, "--"),
                            ("integration", NEUTRAL, ":")):  # fmt: skip
        if ch in d.signals:
            ax.plot(t, d.signals[ch][part] * k, color=color, ls=ls, lw=0.9, label=f"{part} part")
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"error [{du}]")
    ax.set_title("the error and its parts at +a", loc="left", fontsize=8.5)
    plain_ticks(ax)
    ax.legend(fontsize=6.5, loc="best")


def _departure_panel(ax, result, ch: str, cp) -> None:
    du, k = display(cp.unit)
    lin, nl = result.linear, result.nonlinear
    n = min(lin.n, nl.n)
    t = lin.time[:n]
    ax.plot(t, nl[ch][:n] * k, color=NONLINEAR, lw=1.1, label="JSBSim")
    ax.plot(t, lin[ch][:n] * k, color=LINEAR, lw=1.0, ls="--", label="linear model")
    dep = cp.departure
    if dep is not None and math.isfinite(dep.until):
        what = f"compared: up to {dep.until:.3g} s (3 doublings after the input)"
        ax.axvspan(0, min(dep.until, float(t[-1])), color=BAND, alpha=0.12, label=what)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"{short_name(ch)} [{du}]")
    ax.set_title("both responses: the departure", loc="left", fontsize=8.5)
    plain_ticks(ax)
    ax.legend(fontsize=7, loc="upper left")


def _frac(v: float) -> str:
    return "a" if abs(v - 1) < 1e-12 else f"a/{round(1 / v):d}" if v < 1 else f"{v:g}a"


__all__ = ["evidence_figure"]
