"""Frequency-domain figures: Bode overlays of JSBSim against the linear model, and their drift.

* :func:`bode_figure` — one frequency case, one column per output: gain, phase (the validity
  band shaded) and coherence, the cost J in each column's title;
* :func:`amplitude_bode_figure` — the same at several amplitudes over the linear model;
* :func:`amplitude_cost_figure` — cost J and validity band against amplitude.

Each draws a :class:`~linval.validation.frequency.FrequencyResult` (or an amplitude study of
them), live or rebuilt from a store.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from linval.report.figures.common import (
    log_ticks,
    verdict_style,
    wrap,
)
from linval.report.style import (
    A4_LANDSCAPE,
    BAND,
    FAIL,
    INPUT_WORDS,
    LINEAR,
    NEUTRAL,
    NONLINEAR,
    condition_text,
    fmt_amplitude,
    style,
)
from linval.response import CHANNEL_LABELS


# -- frequency-domain validation -----------------------------------------------------------------
def _bode_unit(r) -> str:
    from linval.response import CHANNEL_UNITS as U

    return f"{U.get(r.output, '')}/{U.get(r.input, '') or '1'}"


def _freq_title(result) -> str:
    c = dict(result.case)
    inp = str(c.get("input", "eta"))
    word = INPUT_WORDS.get(inp, inp)
    label = " ".join(str(x) for x in (c.get("aircraft", ""), condition_text(c)) if x)
    return (
        f"{label}: {word} {c.get('shape', 'chirp')} "
        f"{fmt_amplitude(result.amplitude, inp)} — JSBSim (H1 estimate) against the "
        f"linear model"
    )


def bode_figure(result, path: str | Path | None = None) -> Figure:
    """Bode overlay of one frequency-domain case, one column per output.

    Rows: gain [dB], phase [deg] (JSBSim blue, linear model red dashed, the validity band
    shaded), coherence γ² with its threshold. Each column's title gives the cost J.

    Parameters
    ----------
    result : FrequencyResult
        From :func:`linval.validation.frequency.run_frequency`.
    path : str or Path, optional
        Also write the figure here (PNG).
    """
    resp = list(result.responses)
    with style():
        fig = Figure(figsize=A4_LANDSCAPE)
        ncol = max(1, len(resp))
        gs = fig.add_gridspec(
            3,
            ncol,
            height_ratios=[3, 3, 1.4],
            left=0.06,
            right=0.99,
            top=0.88,
            bottom=0.08,
            hspace=0.12,
            wspace=0.28,
        )
        fig.suptitle(wrap(_freq_title(result), 140), fontsize=9.5, fontweight="bold")
        if result.event:
            fig.text(
                0.5,
                0.5,
                f"left the envelope: {result.event['kind']} — no estimate",
                ha="center",
                color=FAIL,
            )
        crit = result.criteria
        for i, r in enumerate(resp):
            ag = fig.add_subplot(gs[0, i])
            ap = fig.add_subplot(gs[1, i], sharex=ag)
            ac = fig.add_subplot(gs[2, i], sharex=ag)
            verdict, colour = verdict_style(r.passed)
            ag.set_title(
                f"{CHANNEL_LABELS.get(r.output, r.output)} / "
                f"{CHANNEL_LABELS.get(r.input, r.input)}\nJ = {r.cost:.2f} ({verdict})",
                color=colour,
            )
            for ax in (ag, ap, ac):
                if r.band:
                    ax.axvspan(*r.band, color=BAND, alpha=0.12, lw=0)
                ax.set_xscale("log")
            ag.plot(r.omega, r.gain_db, "o-", ms=2.5, color=NONLINEAR, label="JSBSim")
            ag.plot(r.omega, r.linear_gain_db, "--", color=LINEAR, label="linear model")
            ap.plot(r.omega, r.phase_deg, "o-", ms=2.5, color=NONLINEAR)
            ap.plot(r.omega, r.linear_phase_deg, "--", color=LINEAR)
            ac.plot(r.omega, r.coherence, "o-", ms=2.5, color=NONLINEAR)
            ac.axhline(crit.coherence, color=NEUTRAL, lw=0.8, ls=":")
            ac.set_ylim(0, 1.05)
            ag.set_ylabel(f"gain [dB {_bode_unit(r)}]")
            ap.set_ylabel("phase [deg]")
            ac.set_ylabel("coherence γ²")
            ac.set_xlabel("ω [rad/s]")
            for ax in (ag, ap):
                ax.tick_params(labelbottom=False)
            if i == 0:
                ag.legend(loc="best")
        fig.text(
            0.01,
            0.015,
            f"shaded: validity band (|ΔG| ≤ {crit.gain_db:g} dB, "
            f"|Δφ| ≤ {crit.phase_deg:g}°, γ² ≥ {crit.coherence:g}); "
            f"J: Tischler & Remple's coherence-weighted cost, pass J ≤ {crit.max_cost:g}",
            fontsize=7,
        )
        if path is not None:
            fig.savefig(path)
    return fig


def amplitude_bode_figure(
    results: Sequence, path: str | Path | None = None, outputs: Sequence[str] | None = None
) -> Figure:
    """Bode overlay at several amplitudes (one colour each) over the linear model (black).

    Parameters
    ----------
    results : sequence of FrequencyResult
        The same case at several amplitudes (:func:`linval.validation.frequency.amplitude_study`).
    path : str or Path, optional
        Also write the figure here (PNG).
    outputs : sequence of str, optional
        Outputs to draw (default: those of the first result with responses).
    """
    flown = [r for r in results if r.responses]
    outs = list(outputs or ([x.output for x in flown[0].responses] if flown else []))
    with style():
        fig = Figure(figsize=A4_LANDSCAPE)
        ncol = max(1, len(outs))
        gs = fig.add_gridspec(
            3,
            ncol,
            height_ratios=[3, 3, 1.4],
            left=0.06,
            right=0.99,
            top=0.9,
            bottom=0.08,
            hspace=0.12,
            wspace=0.28,
        )
        if flown:
            fig.suptitle(
                wrap(
                    _freq_title(flown[0]).split(":")[0]
                    + ": Bode plots of JSBSim at several amplitudes against the "
                    "linear model",
                    140,
                ),
                fontsize=9.5,
                fontweight="bold",
            )
        for i, o in enumerate(outs):
            ag = fig.add_subplot(gs[0, i])
            ap = fig.add_subplot(gs[1, i], sharex=ag)
            ac = fig.add_subplot(gs[2, i], sharex=ag)
            for ax in (ag, ap, ac):
                ax.set_xscale("log")
            for k, res in enumerate(flown):
                r = res.response(o)
                inp = r.input
                lab = f"{fmt_amplitude(res.amplitude, inp)}: J = {r.cost:.1f}"
                col = f"C{k % 8}"
                ag.plot(r.omega, r.gain_db, "o-", ms=2, color=col, lw=0.9, label=lab)
                ap.plot(r.omega, r.phase_deg, "o-", ms=2, color=col, lw=0.9)
                ac.plot(r.omega, r.coherence, "o-", ms=2, color=col, lw=0.9)
                if k == 0:
                    ag.plot(r.omega, r.linear_gain_db, "k--", lw=1.2, label="linear model")
                    ap.plot(r.omega, r.linear_phase_deg, "k--", lw=1.2)
                    ag.set_title(f"{CHANNEL_LABELS.get(o, o)} / {CHANNEL_LABELS.get(inp, inp)}")
                    ag.set_ylabel(f"gain [dB {_bode_unit(r)}]")
            ac.set_ylim(0, 1.05)
            ap.set_ylabel("phase [deg]")
            ac.set_ylabel("coherence γ²")
            ac.set_xlabel("ω [rad/s]")
            for ax in (ag, ap):
                ax.tick_params(labelbottom=False)
            ag.legend(loc="best", fontsize=6)
        if path is not None:
            fig.savefig(path)
    return fig


def amplitude_cost_figure(
    results: Sequence, path: str | Path | None = None, outputs: Sequence[str] | None = None
) -> Figure:
    """Cost J (left) and validity band (right) against amplitude, one line per output.

    The band is drawn as its lower and upper edge [rad/s] per amplitude (a vertical bar);
    amplitudes with no band are marked at the bottom.
    """
    flown = [r for r in results if r.responses]
    outs = list(outputs or ([x.output for x in flown[0].responses] if flown else []))
    with style():
        fig = Figure(figsize=(8.3, 3.6))
        gs = fig.add_gridspec(1, 2, left=0.08, right=0.99, top=0.86, bottom=0.15, wspace=0.25)
        aj, ab = fig.add_subplot(gs[0]), fig.add_subplot(gs[1])
        if flown:
            inp = flown[0].responses[0].input
            unit = "deg" if inp == "eta" else "%"
            amps = np.array([r.amplitude for r in flown]) * (
                math.degrees(1) if inp == "eta" else 100.0
            )
            fig.suptitle(
                wrap(
                    _freq_title(flown[0]).split(":")[0]
                    + ": frequency-domain mismatch against amplitude",
                    120,
                ),
                fontsize=9.5,
                fontweight="bold",
            )
            n = len(outs)
            for j, o in enumerate(outs):
                col = f"C{j % 8}"
                J = [r.response(o).cost for r in flown]
                aj.plot(amps, J, "o-", color=col, label=o)
                # side by side per amplitude: a small multiplicative offset per output
                off = amps * (1.0 + 0.04 * (j - (n - 1) / 2))
                for a, r in zip(off, flown, strict=True):
                    b = r.response(o).band
                    if b is None:
                        ab.plot([a], [flown[0].responses[0].omega[0]], "x", color=col)
                    else:
                        ab.plot([a, a], b, "-", color=col, lw=3, solid_capstyle="butt")
                ab.plot([], [], "-", color=col, lw=3, label=o)
            aj.set_xscale("log")
            aj.set_yscale("log")
            log_ticks(aj.xaxis)
            log_ticks(aj.yaxis)
            aj.set_xlabel(f"amplitude [{unit}]")
            aj.set_ylabel("cost J")
            aj.axhline(flown[0].criteria.max_cost, color=NEUTRAL, ls=":", lw=0.8)
            aj.legend(loc="best")
            ab.set_xscale("log")
            ab.set_yscale("log")
            log_ticks(ab.xaxis)
            log_ticks(ab.yaxis)
            ab.set_xlabel(f"amplitude [{unit}]")
            ab.set_ylabel("validity band [rad/s]")
            ab.legend(loc="lower left", fontsize=6)
            c = flown[0].criteria
            ab.set_title(
                f"|ΔG| ≤ {c.gain_db:g} dB, |Δφ| ≤ {c.phase_deg:g}°, "
                f"γ² ≥ {c.coherence:g} (x: no band)",
                fontsize=7.5,
            )
            aj.set_title("Tischler & Remple cost (dotted: pass limit)", fontsize=7.5)
        if path is not None:
            fig.savefig(path)
    return fig
