"""Figures: one case's time histories, a condition's error-versus-amplitude and pole map, and
the campaign's validity limits.

Every figure function takes plain results (a :class:`~linval.validation.validator.ValidationResult`, a
:class:`~linval.validation.sweep.SweepResult`, or the views below built from a results store), returns a
:class:`matplotlib.figure.Figure` and, given ``path``, also writes it as PNG. Figures are drawn
on the Agg canvas without pyplot and inside :func:`linval.report.style.style`, so nothing global
changes and the same results give the same pixels. Angles are shown in degrees, throttle in
percent; every axis has its unit.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.gridspec import GridSpecFromSubplotSpec

from linval.report.style import (
    A4_LANDSCAPE,
    A4_PORTRAIT,
    ANGLE_INPUTS,
    BAND,
    ERROR,
    FAIL,
    INPUT_WORDS,
    LINEAR,
    NEUTRAL,
    NONLINEAR,
    PASS,
    condition_text,
    display,
    fmt_amplitude,
    style,
)
from linval.response import CHANNEL_LABELS, CHANNEL_UNITS, Response
from linval.validation.sweep import fit_slope, limit_from_margins

#: Channels drawn in a case figure, in this order (w is left out: α = w/V0 shows it).
CASE_CHANNELS: tuple[str, ...] = (
    "u",
    "alpha",
    "q",
    "theta",
    "h",
    "gamma",
    "tau",
    "az",
    "beta",
    "p",
    "r",
    "phi",
    "psi",
    "ay",
)
#: Every input a case may drive, in the order panels show them.
_INPUTS = ("eta", "epsilon", "xi", "zeta")
#: A tolerance band wider than this many times the largest error is drawn off scale (noted in
#: the panel) so that the error trace itself stays readable.
BAND_OFF_SCALE = 4.0


# -- views: what a figure needs, from a live result or from a store ------------------------------
@dataclass(frozen=True, eq=False)
class ChannelView:
    """One channel of a case.

    Parameters
    ----------
    name, unit : str
        Channel name and internal unit (``"q"``, ``"rad/s"``).
    nonlinear, linear : ndarray, shape (n,)
        JSBSim and linear-model perturbations [unit].
    band : float or None
        Half-width of the tolerance band on the error [unit]; ``None`` when the tolerance is
        not an error bound (fit %, TIC) or the channel is not judged.
    tolerance : str
        The tolerance in words (``"±2 deg/s"``).
    passed : bool or None
        The verdict (``None``: not judged).
    margin : float or None
        Measured over allowed (≤ 1 passes) [-].
    """

    name: str
    unit: str
    nonlinear: np.ndarray
    linear: np.ndarray
    band: float | None
    tolerance: str
    passed: bool | None
    margin: float | None = None
    rule: str = ""
    reason: str = ""


@dataclass(frozen=True, eq=False)
class CaseView:
    """Everything a case figure draws (see :func:`case_view` and :func:`case_view_from_store`)."""

    title: str
    time: np.ndarray
    channels: tuple[ChannelView, ...]
    inputs: tuple[tuple[str, str, np.ndarray], ...]
    passed: bool | None
    note: str = ""


def case_facts(case: Mapping[str, Any]) -> dict[str, Any]:
    """Aircraft, condition, input, shape, amplitude and tolerance of a case dict.

    Accepts the campaign form (``condition`` and ``manoeuvre`` tables) and the flat form
    ``linval validate`` records.
    """
    case = dict(case or {})
    cond = dict(case.get("condition") or {}) or {
        k: case.get(k)
        for k in ("altitude_ft", "mach", "kcas", "ktas", "gamma_deg", "gear", "flaps")
        if k in case
    }
    man = dict(case.get("manoeuvre") or {}) or {
        k: case.get(k) for k in ("input", "shape", "amplitude", "start", "width") if k in case
    }
    tol = case.get("tolerance")
    return {
        "aircraft": case.get("aircraft"),
        "condition": cond,
        "input": man.get("input"),
        "shape": man.get("shape"),
        "amplitude": man.get("amplitude"),
        "tolerance": tol if isinstance(tol, str) or tol is None else "custom",
    }


def case_title(facts: Mapping[str, Any], label: str | None = None) -> str:
    """``"A4 — 15000 ft, M0.70 — elevator doublet 0.5° — part60"``."""
    inp = facts.get("input")
    man = " ".join(
        x
        for x in (
            INPUT_WORDS.get(inp, inp),
            facts.get("shape"),
            fmt_amplitude(facts.get("amplitude"), inp)
            if facts.get("amplitude") is not None
            else None,
        )
        if x
    )
    parts = [str(facts.get("aircraft") or "?"), label or condition_text(facts["condition"]), man]
    if facts.get("tolerance"):
        parts.append(f"tolerance {facts['tolerance']}")
    return " — ".join(p for p in parts if p)


def _band(tol, peak_reference: float) -> float | None:
    if tol is None:
        return None
    bounds = []
    if tol.peak is not None:
        bounds.append(tol.peak)
    if tol.relative is not None:
        bounds.append(tol.relative * abs(peak_reference))
    return min(bounds) if bounds else None


def case_view(result) -> CaseView:
    """The :class:`CaseView` of a :class:`~linval.validation.validator.ValidationResult`."""
    c = result.comparison
    facts = case_facts(result.case)
    op = result.condition_model.op
    if not facts["aircraft"]:
        facts["aircraft"] = op.condition.aircraft
    if not any(v is not None for v in facts["condition"].values()):
        facts["condition"] = op.condition.to_dict()
    if not facts.get("tolerance"):
        facts["tolerance"] = c.tolerance.name
    chans = []
    for r in c.channels:
        if r.name not in CASE_CHANNELS:
            continue
        m = r.metrics
        band = r.allowed if r.tolerance is not None and not r.tolerance.step else None
        chans.append(
            ChannelView(
                r.name,
                m.unit,
                result.nonlinear[r.name],
                result.linear[r.name],
                band,
                r.tolerance.describe(m.unit) if r.tolerance else "not judged",
                r.passed,
                r.margin,
                r.rule,
                r.reason,
            )
        )
    chans.sort(key=lambda v: CASE_CHANNELS.index(v.name))
    inputs = tuple(
        (n, result.nonlinear.unit(n), result.nonlinear[n]) for n in _INPUTS if n in result.nonlinear
    )
    note = ""
    if result.event:
        ev = result.event
        note = f"left the envelope: {ev.get('kind')} at t = {float(ev.get('time', 0)):.2f} s"
    modes = [m for m in c.modes if m.passed is False]
    if modes:
        note = "; ".join(
            [note] * bool(note) + [f"mode {m.name}: {'; '.join(m.reasons)}" for m in modes]
        )
    return CaseView(
        case_title(facts), result.nonlinear.time, tuple(chans), inputs, result.passed, note
    )


def case_view_from_store(
    histories: Response, row: Mapping[str, Any], case: Mapping[str, Any] | None = None
) -> CaseView:
    """The :class:`CaseView` of a stored case: its histories and its summary row.

    Parameters
    ----------
    histories : Response
        ``nonlinear.<ch>``, ``linear.<ch>``, ``input.<eta|epsilon>`` (as the store keeps them).
    row : mapping
        The case's summary row (``<ch>.pass``, ``<ch>.margin``, ``tolerance``, ...).
    case : mapping, optional
        The case content (from its record); default: rebuilt from the row's columns.
    """
    from linval.judge.metrics import channel_metrics
    from linval.judge.tolerance import get_tolerance

    row = dict(row)
    if case is None:
        case = {
            "aircraft": row.get("aircraft"),
            "condition": {
                k.split(".", 1)[1]: _clean(v) for k, v in row.items() if k.startswith("condition.")
            },
            "manoeuvre": {
                k.split(".", 1)[1]: _clean(v) for k, v in row.items() if k.startswith("manoeuvre.")
            },
            "tolerance": row.get("tolerance"),
        }
    facts = case_facts(case)
    tol_spec = case.get("tolerance")
    if isinstance(tol_spec, str) and tol_spec.startswith("{"):
        tol_spec = json.loads(tol_spec)
    try:
        tol = get_tolerance(tol_spec)
    except Exception:  # a tolerance file that moved: draw without bands
        tol = None
    if isinstance(tol_spec, Mapping):
        facts["tolerance"] = row.get("tolerance_name") or str(tol_spec.get("name", "custom"))
    chans = []
    for name in CASE_CHANNELS:
        nk, lk = f"nonlinear.{name}", f"linear.{name}"
        if nk not in histories or lk not in histories:
            continue
        y, yhat = histories[nk], histories[lk]
        unit = histories.unit(nk)
        ct = tol.channels.get(name) if tol is not None else None
        m = channel_metrics(name, unit, histories.time, y, yhat)
        passed = _clean(row.get(f"{name}.pass"))
        if passed is None:  # the run did not judge it (whatever the set says now): no band
            ct = None
        rule = _clean(row.get(f"{name}.rule")) or ""
        if rule:  # the verdict as the run recorded it: rule, allowed figure, reason
            band = _clean(row.get(f"{name}.allowed_value")) if passed is not None else None
        else:  # a store written before rules were recorded
            band = _band(ct, m.peak_reference)
        chans.append(
            ChannelView(
                name,
                unit,
                y,
                yhat,
                band,
                ct.describe(unit) if ct else "not judged",
                None if passed is None else bool(passed),
                _clean(row.get(f"{name}.margin")),
                rule,
                _clean(row.get(f"{name}.reason")) or "",
            )
        )
    inputs = tuple(
        (n, histories.unit(f"input.{n}"), histories[f"input.{n}"])
        for n in _INPUTS
        if f"input.{n}" in histories
    )
    status = row.get("status")
    passed = _clean(row.get("pass"))
    note = "" if status in (None, "ok") else f"{status}: {row.get('error') or ''}".strip()
    label = None
    if row.get("condition_name"):
        label = f"{row['condition_name']} ({condition_text(facts['condition'])})"
    return CaseView(
        case_title(facts, label),
        histories.time,
        tuple(chans),
        inputs,
        None if passed is None else bool(passed) and status == "ok",
        note,
    )


def _clean(v: Any) -> Any:
    """pandas/numpy scalars to Python; NaN to None."""
    if v is None:
        return None
    if hasattr(v, "item") and not isinstance(v, str | bytes):
        try:
            v = v.item()
        except (ValueError, AttributeError):
            pass
    if isinstance(v, float) and math.isnan(v):
        return None
    return v


# -- per-case figure --------------------------------------------------------------------------
def _verdict(passed: bool | None) -> tuple[str, str]:
    return {True: ("pass", PASS), False: ("FAIL", FAIL), None: ("not judged", NEUTRAL)}[passed]


def case_figure(result, path: str | Path | None = None) -> Figure:
    """Nonlinear and linear time histories of one case, the error and the tolerance band.

    For each channel of :data:`CASE_CHANNELS` the case has: JSBSim (blue) and the linear
    model (red dashed) overlaid, and under it the error ``linear − JSBSim`` with the tolerance
    band shaded; the inputs at the bottom. The title names aircraft, condition, input,
    amplitude and tolerance.

    Parameters
    ----------
    result : ValidationResult or CaseView
        A case from :meth:`linval.validation.validator.Validator.validate`, or a view of a stored case
        (:func:`case_view_from_store`).
    path : str or Path, optional
        Also write the figure here (PNG).

    Returns
    -------
    matplotlib.figure.Figure
    """
    view = result if isinstance(result, CaseView) else case_view(result)
    with style():
        # Fixed margins, not constrained layout: a case page draws 5x faster and the layout
        # cannot shift with the data.
        fig = Figure(figsize=A4_PORTRAIT)
        _draw_case(fig, view)
        if path is not None:
            fig.savefig(path)
    return fig


def decomposition_figure(
    result, path: str | Path | None = None, channels: Sequence[str] | None = None
) -> Figure:
    """The error of one decomposed case and its three parts against time, per channel.

    For each channel: the total error ``JSBSim − linear`` (black), its nonlinear part (blue:
    what small-perturbation theory neglects), the model part (grey dashed: the linear model's
    own error) and JSBSim's integration error (grey dotted); the title gives the diagnosis and
    the parts' peaks in % of the channel's linear peak.

    Parameters
    ----------
    result : ValidationResult
        From ``Validator.validate(..., decompose=True)``.
    channels : sequence of str, optional
        Which channels (default: those the tolerance judges, else all).
    """
    d = result.decomposition
    if d is None or not d.signals:
        raise ValueError("the case was not decomposed (validate with decompose=True)")
    judged = [r.name for r in result.comparison.channels if r.passed is not None]
    chans = [c for c in (channels or judged or list(d.signals)) if c in d.signals]
    t = d.time
    with style():
        fig = Figure(figsize=A4_LANDSCAPE)
        fig.suptitle(
            _wrap(
                f"{result.condition_model.op.label}: where the error comes from "
                f"— case diagnosis: {d.diagnosis}",
                150,
            ),
            fontsize=9.5,
            fontweight="bold",
            y=0.98,
        )
        panels = _channel_axes(
            fig,
            len(chans),
            3,
            {
                "left": 0.07,
                "right": 0.985,
                "top": 0.88,
                "bottom": 0.08,
                "wspace": 0.3,
                "hspace": 0.45,
            },
        )
        for i, (ch, ax) in enumerate(zip(chans, panels, strict=True)):
            cp = d.channel(ch)
            du, k = display(cp.unit)
            n = t.size
            total = (result.nonlinear[ch][:n] - result.linear[ch][:n]) * k
            ax.plot(t, total, color="black", lw=1.0, label="total error")
            for part, color, ls in (
                ("nonlinear", NONLINEAR, "-"),
                ("model", ERROR, "--"),
                ("integration", NEUTRAL, ":"),
            ):
                ax.plot(
                    t, d.signals[ch][part] * k, color=color, ls=ls, lw=0.9, label=f"{part} part"
                )
            ax.set_title(
                _wrap(
                    f"{_short(ch)}: {cp.diagnosis} — nonlinear "
                    f"{cp.percent('nonlinear'):.2g} %, model "
                    f"{cp.percent('model'):.2g} %, integration "
                    f"{cp.percent('integration'):.2g} % of peak",
                    52,
                ),
                loc="left",
                fontsize=8,
            )
            ax.set_xlabel("t [s]")
            ax.set_ylabel(f"error [{du}]")
            _plain_ticks(ax)
            if i == 0:
                ax.legend(loc="best", fontsize=6.5)
        if path is not None:
            fig.savefig(path)
    return fig


def _channel_axes(fig: Figure, n: int, max_cols: int, gridspec: dict) -> list:
    """One panel per channel, ``max_cols`` to a row, in reading order; the cells of the last
    row left over are blanked."""
    ncol = min(max_cols, max(1, n))
    nrow = max(1, math.ceil(n / ncol))
    axes = fig.subplots(nrow, ncol, squeeze=False, gridspec_kw=gridspec)
    for j in range(n, nrow * ncol):
        axes[j // ncol][j % ncol].set_axis_off()
    return [axes[i // ncol][i % ncol] for i in range(n)]


def _draw_case(fig: Figure, view: CaseView) -> None:
    chans = list(view.channels)
    ncol = 2
    nrow = max(1, math.ceil(len(chans) / ncol))
    outer = fig.add_gridspec(
        nrow + 1,
        ncol,
        height_ratios=[3.0] * nrow + [1.6],
        left=0.085,
        right=0.985,
        top=0.935,
        bottom=0.06,
        hspace=0.3,
        wspace=0.22,
    )
    t = view.time
    verdict, colour = _verdict(view.passed)
    fig.suptitle(_wrap(view.title, 110), fontsize=9.5, fontweight="bold", y=0.985)
    first_resp = None
    for i, ch in enumerate(chans):
        cell = GridSpecFromSubplotSpec(
            2, 1, outer[i // ncol, i % ncol], height_ratios=[2, 1], hspace=0.08
        )
        ax = fig.add_subplot(cell[0], sharex=first_resp)
        first_resp = first_resp or ax
        ae = fig.add_subplot(cell[1], sharex=ax)
        du, k = display(ch.unit)
        ax.plot(t, ch.nonlinear * k, color=NONLINEAR, label="JSBSim")
        ax.plot(t, ch.linear * k, color=LINEAR, ls="--", label="linear model")
        ax.set_ylabel(f"{_short(ch.name)} [{du}]")
        v, c = _verdict(ch.passed)
        margin = "" if ch.margin is None else f", margin {ch.margin:.2g}"
        ax.set_title(
            f"{CHANNEL_LABELS.get(ch.name, ch.name)}: {v}{margin}",
            color=c,
            loc="left",
            y=1.0,
            pad=3,
        )
        ax.tick_params(labelbottom=False)
        _plain_ticks(ax)
        err = (ch.linear - ch.nonlinear) * k
        emax = float(np.max(np.abs(err))) if err.size else 0.0
        ae.plot(t, err, color=ERROR, lw=0.9)
        ae.set_ylabel(f"error [{du}]")
        _plain_ticks(ae, 3)
        if ch.band is not None and ch.band > 0:
            b = ch.band * k
            if b <= BAND_OFF_SCALE * max(emax, 1e-300):
                ae.axhspan(-b, b, color=BAND, alpha=0.15, lw=0)
                ae.axhline(b, color=BAND, lw=0.8)
                ae.axhline(-b, color=BAND, lw=0.8)
                lim = 1.15 * max(b, emax)
                ae.set_ylim(-lim, lim)
                txt = ch.rule or f"tolerance {ch.tolerance}"
            else:
                txt = (ch.rule or f"tolerance {ch.tolerance}") + " (band off scale)"
        else:
            txt = ch.rule or f"tolerance: {ch.tolerance}"
        txt = _wrap(txt.replace("^2", "²"), 70)
        if emax == 0:
            ae.set_ylim(-1, 1)
        # Put the note in the corner the error trace leaves free at the right-hand end.
        lo, hi = ae.get_ylim()
        tail = err[int(0.6 * err.size) :]
        upper = tail.size > 0 and float(np.mean(tail)) < 0.5 * (lo + hi)
        ae.text(
            0.995,
            0.96 if upper else 0.04,
            txt,
            transform=ae.transAxes,
            ha="right",
            va="top" if upper else "bottom",
            fontsize=6.5,
            color=BAND if ch.band else NEUTRAL,
            bbox={"facecolor": "white", "alpha": 0.8, "lw": 0, "pad": 1},
        )
        if i // ncol < nrow - 1 and i + ncol < len(chans):
            ae.tick_params(labelbottom=False)
        else:
            ae.set_xlabel("time [s]")
        if i == 0:
            ax.legend(loc="best", ncols=2)
    if first_resp is not None:
        from matplotlib.ticker import MaxNLocator

        first_resp.xaxis.set_major_locator(MaxNLocator(nbins=6, steps=[1, 2, 2.5, 5, 10]))
    ax_in = fig.add_subplot(outer[nrow, :], sharex=first_resp)
    _draw_inputs(ax_in, t, view.inputs)
    ax_in.set_xlabel("time [s]")
    summary = f"verdict: {verdict}"
    if view.note:
        summary += f" — {view.note}"
    for ch in chans:  # the reasons in words: failures, and alternatives that were used
        if ch.reason:
            summary += f"\n{ch.name}: {ch.reason}"
    lines = summary.split("\n")
    if len(lines) > 4:  # the figure has room for three reasons; the text report has them all
        lines = [*lines[:4], f"(and {len(lines) - 4} more reasons: see the text report)"]
    ax_in.set_title(
        "\n".join(_wrap(ln, 150) for ln in lines),
        color=colour,
        loc="left",
        y=1.0,
        pad=3,
        fontsize=7.5 if len(lines) > 1 else None,
    )


def _draw_inputs(ax, t: np.ndarray, inputs: Sequence[tuple[str, str, np.ndarray]]) -> None:
    used = [(n, u, v) for n, u, v in inputs if np.any(v != 0)] or list(inputs[:1])
    if not used:
        ax.text(0.5, 0.5, "no input recorded", transform=ax.transAxes, ha="center")
        return
    axes = [ax] + [ax.twinx() for _ in used[1:]]
    for a, (n, u, v), colour in zip(axes, used, ("#333333", "#9467bd"), strict=False):
        du, k = display(u)
        label = CHANNEL_LABELS.get(n, n)
        a.plot(t, v * k, color=colour, drawstyle="steps-post", label=label)
        a.set_ylabel(f"{label} [{du}]", color=colour)
        if a is not ax:
            a.grid(False)


def _plain_ticks(ax, nbins: int = 4) -> None:
    """Few y ticks labelled as plain numbers (no offset text that could collide with a title).

    Ticks are most of matplotlib's drawing time; four per panel are plenty to read a value.
    """
    from matplotlib.ticker import FuncFormatter, MaxNLocator

    ax.yaxis.set_major_locator(MaxNLocator(nbins=nbins, steps=[1, 2, 2.5, 5, 10]))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:.3g}"))


def _log_ticks(axis) -> None:
    """Log axis ticks at 1, 2, 5 × 10^k labelled as plain numbers; no minor labels."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullLocator

    axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    axis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:.3g}"))
    axis.set_minor_locator(NullLocator())  # 1-2-5 majors carry the grid; minors cost time


def _short(name: str) -> str:
    return {"alpha": "α", "theta": "θ", "gamma": "γ", "tau": "τ", "az": "a_z"}.get(name, name)


def _wrap(text: str, width: int) -> str:
    import textwrap

    return "\n".join(textwrap.wrap(text, width)) or text


# -- per-condition figures ------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class AmplitudeSeries:
    """Peak error against input amplitude for one condition and one input shape.

    Parameters
    ----------
    title : str
        Aircraft, condition and input in words.
    input : str
        ``"eta"`` [rad] or ``"epsilon"`` [normalised].
    amplitudes : ndarray, shape (m,)
        Signed amplitudes flown [input unit].
    errors : mapping of str to ndarray, shape (m,)
        Peak error per channel [channel unit] (NaN where not available).
    units : mapping of str to str
        Channel units.
    bands : mapping of str to float or None
        Absolute tolerance per channel [channel unit] (``None``: relative or none).
    limits : mapping of str to (float or None, str)
        Validity limit per channel [input unit] and how it is bounded
        (``"within"``, ``"above"``: at least this, ``"below"``: less than this, ``"none"``).
    slopes : mapping of str to float
        Small-amplitude log-log slope of the peak error (NaN when not fitted).
    """

    title: str
    input: str
    amplitudes: np.ndarray
    errors: Mapping[str, np.ndarray]
    units: Mapping[str, str]
    bands: Mapping[str, float | None]
    limits: Mapping[str, tuple[float | None, str]]
    slopes: Mapping[str, float] = field(default_factory=dict)
    #: Per channel, the peak of each error part (``nonlinear``, ``model``, ``integration``)
    #: per amplitude [channel unit], when the sweep decomposed its error.
    parts: Mapping[str, Mapping[str, np.ndarray]] = field(default_factory=dict)
    #: Per channel, (model error at the smallest amplitude [% of the linear peak], flagged).
    model_error: Mapping[str, tuple[float, bool | None]] = field(default_factory=dict)

    @property
    def channels(self) -> tuple[str, ...]:
        return tuple(self.errors)


def series_from_sweep(res, title: str = "") -> AmplitudeSeries:
    """An :class:`AmplitudeSeries` of a :class:`~linval.validation.sweep.SweepResult`."""
    from linval.judge.tolerance import get_tolerance, resolve_tolerance

    try:  # the set's test for this input (its bounds, without the record times)
        tol = resolve_tolerance(get_tolerance(res.tolerance), {res.input})
    except Exception:
        tol = None
    chans = [c for c in res.channels if c in CASE_CHANNELS] or list(res.channels)
    limits = {}
    for c in chans:
        lim = res.limits[c]
        bounds = {lim.bound_positive, lim.bound_negative}
        bound = (
            "below"
            if "below" in bounds and lim.limit is None
            else ("above" if bounds == {"above"} else ("none" if lim.limit is None else "within"))
        )
        limits[c] = (lim.limit, bound)
    bands = {}
    for c in chans:
        ct = tol.channels.get(c) if tol is not None else None
        bands[c] = ct.peak if ct is not None else None
    t = title or f"{INPUT_WORDS.get(res.input, res.input)} sweep"
    parts = {
        c: {
            part: np.array(
                [p.parts.get(c, {}).get(part, math.nan) for p in res.points], dtype=float
            )
            for part in ("nonlinear", "model", "integration")
        }
        for c in chans
        if any(c in p.parts for p in res.points)
    }
    model_error = {
        c: (float(res.model_error_percent[c]), res.model_error.get(c))
        for c in chans
        if c in res.model_error_percent
    }
    return AmplitudeSeries(
        t,
        res.input,
        np.array(res.amplitudes, dtype=float),
        {c: np.array(res.errors(c), dtype=float) for c in chans},
        {c: CHANNEL_UNITS.get(c, "") for c in chans},
        bands,
        limits,
        {c: float(res.slope.get(c, math.nan)) for c in chans},
        parts,
        model_error,
    )


def amplitude_figure(
    series: AmplitudeSeries | Any, path: str | Path | None = None, title: str = ""
) -> Figure:
    """Peak error against amplitude (log-log) per channel, with the validity limit and the
    small-amplitude slope.

    Positive amplitudes are filled circles, negative open squares; the dashed green line is the
    channel's absolute tolerance, the vertical line the validity limit, the thin black line
    the fitted small-amplitude slope (about 2 when the linearisation is consistent).

    Parameters
    ----------
    series : AmplitudeSeries or SweepResult
    path : str or Path, optional
        Also write the figure here (PNG).
    title : str
        Title for a :class:`~linval.validation.sweep.SweepResult` (aircraft and condition).
    """
    if not isinstance(series, AmplitudeSeries):
        series = series_from_sweep(series, title)
    chans = list(series.channels)
    with style():
        fig = Figure(figsize=A4_LANDSCAPE)
        fig.suptitle(
            _wrap(f"{series.title}: peak error against amplitude", 150),
            fontsize=9.5,
            fontweight="bold",
            y=0.98,
        )
        panels = _channel_axes(
            fig,
            len(chans),
            4,
            {
                "left": 0.06,
                "right": 0.985,
                "top": 0.9,
                "bottom": 0.09,
                "wspace": 0.34,
                "hspace": 0.4,
            },
        )
        amp_unit, amp_k = (
            ("deg", 1 / math.radians(1)) if series.input in ANGLE_INPUTS else ("%", 100.0)
        )
        a = series.amplitudes
        for i, (ch, ax) in enumerate(zip(chans, panels, strict=True)):
            _draw_amplitude(ax, series, ch, a, amp_k)
            ax.set_xlabel(f"|{INPUT_WORDS.get(series.input, series.input)} amplitude| [{amp_unit}]")
            ax.set_ylabel(f"peak error [{display(series.units.get(ch, ''))[0]}]")
            if i == 0:
                ax.legend(loc="upper left", fontsize=6.5)
        if path is not None:
            fig.savefig(path)
    return fig


def _draw_amplitude(ax, series: AmplitudeSeries, ch: str, a: np.ndarray, amp_k: float) -> None:
    k = display(series.units.get(ch, ""))[1]
    e = np.asarray(series.errors[ch], dtype=float) * k
    ok = np.isfinite(e) & (e > 0) & (a != 0)
    pos, neg = ok & (a > 0), ok & (a < 0)
    ax.set_xscale("log")
    ax.set_yscale("log")
    if pos.any():
        ax.plot(a[pos] * amp_k, e[pos], "o", color=NONLINEAR, ms=4, label="+ amplitude")
    if neg.any():
        ax.plot(-a[neg] * amp_k, e[neg], "s", mfc="none", color=LINEAR, ms=4, label="− amplitude")
    band = series.bands.get(ch)
    if band:
        ax.axhline(band * k, color=BAND, ls="--", lw=0.9, label="tolerance")
    limit, bound = series.limits.get(ch, (None, "none"))
    words = {"within": "", "above": "≥ ", "below": "< "}
    amp_unit = "°" if series.input in ANGLE_INPUTS else " %"
    if limit is not None and bound != "none":
        ax.axvline(limit * amp_k, color="black", lw=1.0)
        lim_txt = f"limit {words.get(bound, '')}{limit * amp_k:.3g}{amp_unit}"
    else:
        lim_txt = "limit: not judged"
    slope = series.slopes.get(ch, math.nan)
    if ok.sum() >= 2 and math.isfinite(slope):
        # Anchor the fitted line at the geometric mean of the points it was fitted to.
        mags, errs = np.abs(a[ok]) * amp_k, e[ok]
        small = mags <= np.unique(mags)[:3].max()
        am, em = np.exp(np.mean(np.log(mags[small]))), np.exp(np.mean(np.log(errs[small])))
        xs = np.array([mags.min(), mags.max()])
        ax.plot(xs, em * (xs / am) ** slope, color="black", lw=0.7, alpha=0.7, label="fitted slope")
    slope_txt = "" if not math.isfinite(slope) else f", slope {slope:.2f}"
    # the parts of the error (positive amplitudes): what the limit is judged on (nonlinear)
    # and what is linear in the amplitude (the model's own error, JSBSim's integration)
    for part, color, ls in (
        ("nonlinear", NONLINEAR, "-"),
        ("model", ERROR, "--"),
        ("integration", NEUTRAL, ":"),
    ):
        v = np.asarray(series.parts.get(ch, {}).get(part, []), dtype=float) * k
        if v.size == a.size:
            sel = (a > 0) & np.isfinite(v) & (v > 0)
            order = np.argsort(a[sel])
            if sel.sum() >= 2:
                ax.plot(
                    a[sel][order] * amp_k,
                    v[sel][order],
                    color=color,
                    ls=ls,
                    lw=0.9,
                    alpha=0.85,
                    label=f"{part} part",
                )
    pct, flagged = series.model_error.get(ch, (math.nan, None))
    if flagged:
        ax.text(
            0.98,
            0.04,
            f"MODEL ERROR {pct:.2g} %",
            transform=ax.transAxes,
            ha="right",
            va="bottom",
            color=FAIL,
            fontsize=7,
            fontweight="bold",
        )
    ax.set_title(f"{_short(ch)}: {lim_txt}{slope_txt}", loc="left", y=1.0, pad=3)
    if ok.any():  # room either side, so a limit at the largest amplitude is not on the frame
        mags = np.abs(a[ok]) * amp_k
        ax.set_xlim(mags.min() / 1.4, mags.max() * 1.4)
        # At least a factor 5 in y, so that 1-2-5 ticks exist and stay apart.
        ys = [*e[ok], *([band * k] if band else [])]
        lo, hi = min(ys) / 1.3, max(ys) * 1.3
        if hi / lo < 5.0:
            mid = math.sqrt(hi * lo)
            lo, hi = mid / math.sqrt(5.0), mid * math.sqrt(5.0)
        ax.set_ylim(lo, hi)
    _log_ticks(ax.xaxis)
    _log_ticks(ax.yaxis)
    if not ok.any():
        ax.text(0.5, 0.5, "no error above zero", transform=ax.transAxes, ha="center", color=NEUTRAL)


@dataclass(frozen=True, eq=False)
class PoleSet:
    """Poles of one condition: the linear model's modes and modes estimated from JSBSim.

    Parameters
    ----------
    title : str
    linear : sequence of (name, complex)
        Every eigenvalue of the augmented model, named by mode [1/s].
    estimated : sequence of (label, complex)
        Upper-half-plane poles estimated from JSBSim's free responses [1/s].
    """

    title: str
    linear: tuple[tuple[str, complex], ...]
    estimated: tuple[tuple[str, complex], ...] = ()


def pole(wn: float, zeta: float | None) -> complex:
    """Upper-half-plane pole of natural frequency ``wn`` [rad/s] and damping ``zeta``; a real
    root ``−wn`` when ``zeta`` is ``None``."""
    if zeta is None:
        return complex(-wn, 0.0)
    if zeta >= 1:
        return complex(-wn * (zeta - math.sqrt(zeta * zeta - 1)), 0.0)
    return complex(-zeta * wn, wn * math.sqrt(1 - zeta * zeta))


def pole_set(condition_model, estimated: Iterable = (), title: str = "") -> PoleSet:
    """A :class:`PoleSet` from a :class:`~linval.validation.validator.ConditionModel` and
    :class:`~linval.compare.ModeEstimate` objects (or ``(label, pole)`` pairs)."""
    lin = tuple((m.name, complex(p)) for m in condition_model.modes for p in m.eigenvalues)
    est = []
    for e in estimated:
        if isinstance(e, tuple):
            est.append((str(e[0]), complex(e[1])))
        else:
            est.append((e.name, pole(e.wn_nonlinear, e.zeta_nonlinear)))
    return PoleSet(title or condition_model.op.label, lin, tuple(est))


_MODE_COLOURS = {
    "short period": "#d62728",
    "phugoid": "#1f77b4",
    "engine": "#ff7f0e",
    "height": "#2ca02c",
    "dutch roll": "#9467bd",
    "roll": "#8c564b",
    "spiral": "#e377c2",
    "heading": "#7f7f7f",
}


def pole_map_figure(poles: PoleSet, path: str | Path | None = None) -> Figure:
    """The s-plane: linear poles (×, by mode) and JSBSim's estimated modes (○), and a mode table.

    Two panels: the oscillatory modes (real roots far to the left, such as a fast engine lag,
    are marked at the edge with their value), and a zoom on the slowest oscillatory mode (the
    phugoid sits close to the origin). Below them, the table of the linear modes next to the
    modes estimated from JSBSim.
    """
    with style():
        fig = Figure(figsize=A4_LANDSCAPE)
        fig.suptitle(
            _wrap(f"{poles.title}: poles and modes", 150), fontsize=9.5, fontweight="bold", y=0.975
        )
        gs = fig.add_gridspec(
            2,
            2,
            height_ratios=[1.6, 1.0],
            left=0.07,
            right=0.985,
            top=0.91,
            bottom=0.04,
            wspace=0.2,
            hspace=0.25,
        )
        ax_all, ax_zoom = fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[0, 1])
        osc = [p for _, p in poles.linear if p.imag > 0]
        slow = min(osc, key=abs) if osc else None
        view = _main_view(poles)
        for ax, zoom in ((ax_all, False), (ax_zoom, True)):
            _draw_poles(ax, poles, None if zoom else view)
            if zoom and slow is not None:
                r = 2.0 * abs(slow)
                ax.set_xlim(slow.real - r, max(r * 0.5, slow.real + r))
                ax.set_ylim(-1.3 * abs(slow.imag) - r * 0.2, 1.3 * abs(slow.imag) + r * 0.2)
                ax.set_title(
                    f"zoom on the {_name_of(poles, slow)} (|s| ≈ {abs(slow):.3g} rad/s)", loc="left"
                )
            elif zoom:
                ax.set_title("no oscillatory mode to zoom on", loc="left")
            else:
                ax.set_title("s-plane", loc="left")
                handles, labels = ax.get_legend_handles_labels()
                # In the table's free corner: on the axes it would hide upper-left poles.
                fig.legend(
                    handles,
                    labels,
                    loc="lower right",
                    bbox_to_anchor=(0.985, 0.06),
                    fontsize=7,
                    title="markers",
                )
        ax_t = fig.add_subplot(gs[1, :])
        ax_t.set_axis_off()
        ax_t.text(
            0.0,
            1.0,
            "\n".join(mode_table(poles)),
            family="DejaVu Sans Mono",
            fontsize=7,
            va="top",
            transform=ax_t.transAxes,
        )
        if path is not None:
            fig.savefig(path)
    return fig


def mode_table(poles: PoleSet) -> list[str]:
    """Text rows: each linear mode (ωn, ζ, period) and each mode estimated from JSBSim."""
    rows = [
        f"{'source':<40}{'mode':<16}{'pole [1/s]':>24}{'ωn [rad/s]':>12}{'ζ':>8}{'period [s]':>12}"
    ]
    seen = set()
    for name, p in poles.linear:
        if p.imag < 0 or (name, p) in seen:
            continue
        seen.add((name, p))
        rows.append(_mode_row("linear model", name, p))
    est_names = {}
    for label, p in poles.estimated:
        lin = min(
            (q for _, q in poles.linear if q.imag > 0), key=lambda q: abs(q - p), default=None
        )
        est_names[label] = _name_of(poles, lin) if lin is not None else "?"
        rows.append(_mode_row(f"JSBSim: {label}", est_names[label], p))
    if not poles.estimated:
        rows.append("JSBSim: no mode estimated (no free response holding a full period)")
    return rows


def _mode_row(source: str, name: str, p: complex) -> str:
    wn = abs(p)
    pole_txt = f"{p.real:.4g} ± {abs(p.imag):.4g}j" if p.imag else f"{p.real:.4g}"
    zeta = f"{-p.real / wn:>8.3f}" if p.imag and wn else f"{'-':>8}"
    period = f"{2 * math.pi / abs(p.imag):>12.3g}" if p.imag else f"{'-':>12}"
    src = source if len(source) < 40 else source[:38] + "…"
    return f"{src:<40}{name:<16}{pole_txt:>24}{wn:>12.4g}{zeta}{period}"


def _main_view(poles: PoleSet) -> tuple[float, float, float]:
    """x-min, x-max, y-max of the main panel: the oscillatory modes and nearby real roots."""
    pts = [p for _, p in poles.linear if p.imag != 0] + [p for _, p in poles.estimated]
    if not pts:
        pts = [p for _, p in poles.linear] or [complex(-1, 0)]
    R = max(abs(p) for p in pts)
    xmin = min(min(p.real for p in pts) * 1.4, -0.2 * R)
    for _, p in poles.linear:  # real roots not far beyond the view: take them in
        if p.imag == 0 and xmin * 3 < p.real < xmin:
            xmin = 1.15 * p.real
    ymax = 1.25 * max(max(abs(p.imag) for p in pts), 0.1 * R)
    return xmin, 0.2 * R, ymax


def _draw_poles(ax, poles: PoleSet, view: tuple[float, float, float] | None) -> None:
    seen = set()
    off = []
    for name, p in poles.linear:
        colour = _MODE_COLOURS.get(name, "#7f7f7f")
        label = None if name in seen else f"{name} (linear)"
        seen.add(name)
        x = p.real
        if view is not None and x < view[0]:
            off.append((name, p, colour))
            x = view[0] + 0.03 * (view[1] - view[0])
            label = None if label is None else label + " (off scale)"
            ax.plot(x, p.imag, "<", color=colour, ms=7, label=label)
            continue
        ax.plot(x, p.imag, "x", color=colour, ms=8, mew=1.6, label=label)
    est_seen = False
    for _, p in poles.estimated:
        for q in (p, p.conjugate()):
            ax.plot(
                q.real,
                q.imag,
                "o",
                mfc="none",
                color="black",
                ms=7,
                mew=0.9,
                label=None if est_seen else "estimated from JSBSim",
            )
            est_seen = True
    ax.axhline(0, color="black", lw=0.6)
    ax.axvline(0, color="black", lw=0.6)
    ax.set_xlabel("real part σ [1/s]")
    ax.set_ylabel("imaginary part ω [rad/s]")
    if view is not None:
        ax.set_xlim(view[0], view[1])
        ax.set_ylim(-view[2], view[2])
        for i, (name, p, colour) in enumerate(off):
            ax.annotate(
                f"{name} {p.real:.4g}",
                (view[0] + 0.03 * (view[1] - view[0]), p.imag),
                xytext=(8, 8 + 10 * i),
                textcoords="offset points",
                fontsize=6.5,
                color=colour,
            )


def _name_of(poles: PoleSet, p: complex) -> str:
    for name, q in poles.linear:
        if q == p:
            return name
    return "slowest mode"


# -- campaign figures -----------------------------------------------------------------------
@dataclass(frozen=True)
class LimitEntry:
    """A validity limit of one aircraft, condition and input shape (campaign figure).

    Parameters
    ----------
    aircraft, condition, manoeuvre : str
        Labels.
    input : str
        ``"eta"`` or ``"epsilon"``.
    limit : float or None
        Amplitude [input unit].
    bound : str
        ``"within"``, ``"above"``, ``"below"`` or ``"none"`` (see :func:`limit_from_margins`).
    channel : str or None
        The channel that sets it.
    altitude_ft, mach : float or None
        For the envelope map.
    """

    aircraft: str
    condition: str
    manoeuvre: str
    input: str
    limit: float | None
    bound: str
    channel: str | None = None
    altitude_ft: float | None = None
    mach: float | None = None
    note: str = ""


def campaign_figure(
    entries: Sequence[LimitEntry], path: str | Path | None = None, title: str = ""
) -> Figure:
    """Validity limit per aircraft and condition: bars per input (elevator in degrees, throttle
    in percent), or a map over altitude × Mach where the campaign sweeps both for an aircraft.

    A hatched bar is a bound, not a measurement: ``≥`` every amplitude flown passed, ``<`` even
    the smallest failed.
    """
    inputs = [i for i in _INPUTS if any(e.input == i for e in entries)]
    envelope = _envelope_aircraft(entries)
    with style():
        n = max(1, len(inputs)) + len(envelope)
        fig = Figure(figsize=A4_LANDSCAPE)
        fig.suptitle(
            f"{title or 'campaign'}: validity limit (largest amplitude within tolerance)",
            fontsize=9.5,
            fontweight="bold",
            y=0.975,
        )
        if not entries:
            ax = fig.subplots()
            ax.set_axis_off()
            ax.text(
                0.5,
                0.5,
                "no validity limits: no case has a judged result",
                ha="center",
                transform=ax.transAxes,
            )
        else:
            longest = max(len(_bar_label(e)[0]) for e in entries)
            axes = fig.subplots(
                1,
                n,
                squeeze=False,
                gridspec_kw={
                    "left": min(0.3, 0.03 + 0.0075 * longest),
                    "right": 0.97,
                    "top": 0.88,
                    "bottom": 0.14,
                    "wspace": min(0.8, 0.08 + 0.02 * longest),
                },
            )[0]
            for ax, inp in zip(axes, inputs, strict=False):
                _draw_bars(ax, [e for e in entries if e.input == inp], inp)
            _bar_legend(fig)
            for ax, (ac, inp) in zip(axes[len(inputs) :], envelope, strict=True):
                _draw_envelope(
                    ax, [e for e in entries if e.aircraft == ac and e.input == inp], ac, inp
                )
        if path is not None:
            fig.savefig(path)
    return fig


def _envelope_aircraft(entries: Sequence[LimitEntry]) -> list[tuple[str, str]]:
    out = []
    for ac in sorted({e.aircraft for e in entries}):
        for inp in _INPUTS:
            es = [e for e in entries if e.aircraft == ac and e.input == inp]
            alts = {e.altitude_ft for e in es if e.altitude_ft is not None}
            machs = {e.mach for e in es if e.mach is not None}
            if len(alts) >= 2 and len(machs) >= 2 and len(es) >= 3:
                out.append((ac, inp))
    return out


def _bar_label(e: LimitEntry) -> tuple[str, str]:
    first = f"{e.aircraft} {e.condition}"
    return (max(first, e.manoeuvre, key=len), f"{first}\n{e.manoeuvre}")


_BOUND_STYLE = {
    "within": (NONLINEAR, None, "limit within the amplitudes flown"),
    "above": (PASS, None, "≥: every amplitude flown passed"),
    "below": (FAIL, None, "<: even the smallest amplitude failed"),
    "none": (NEUTRAL, None, "not judged"),
}


def _bar_legend(fig: Figure) -> None:
    from matplotlib.patches import Patch

    handles = [
        Patch(facecolor=c, edgecolor=c, alpha=0.6, hatch=h, label=t)
        for c, h, t in _BOUND_STYLE.values()
    ]
    fig.legend(
        handles=handles,
        loc="lower center",
        ncols=4,
        fontsize=7,
        frameon=False,
        bbox_to_anchor=(0.5, 0.025),
    )


def _draw_bars(ax, entries: Sequence[LimitEntry], inp: str) -> None:
    unit, k = ("deg", 1 / math.radians(1)) if inp in ANGLE_INPUTS else ("%", 100.0)
    entries = sorted(entries, key=lambda e: (e.aircraft, e.condition, e.manoeuvre))
    labels = [_bar_label(e)[1] for e in entries]
    ys = np.arange(len(entries))[::-1]
    vals = [e.limit * k if e.limit is not None else 0.0 for e in entries]
    top = max([*vals, 1e-12])
    for y, e, v in zip(ys, entries, vals, strict=True):
        colour, hatch, _ = _BOUND_STYLE.get(e.bound, _BOUND_STYLE["none"])
        ax.barh(
            y,
            v,
            color=colour,
            alpha=0.6,
            hatch=hatch,
            edgecolor=colour,
            height=min(0.7, 0.35 + 0.05 * len(entries)),
        )
        words = {"within": "", "above": "≥ ", "below": "< ", "none": ""}[e.bound]
        txt = (e.note or "not judged") if e.limit is None else f"{words}{v:.3g} {unit}"
        if e.channel:
            txt += f" ({_short(e.channel)})"
        elif e.bound == "above":
            txt += " (all channels pass)"
        ax.text(v + 0.01 * top, y, txt, va="center", fontsize=7)
    ax.set_yticks(ys, labels, fontsize=7)
    ax.set_ylim(-0.8, len(entries) - 0.2)
    ax.set_xlim(0, top * 1.4)
    ax.set_xlabel(f"{INPUT_WORDS.get(inp, inp)} amplitude [{unit}]")
    ax.set_title(f"{INPUT_WORDS.get(inp, inp)} inputs (limiting channel in brackets)", loc="left")
    ax.grid(axis="y", visible=False)


def _draw_envelope(ax, entries: Sequence[LimitEntry], aircraft: str, inp: str) -> None:
    from matplotlib.colors import Normalize
    from matplotlib.ticker import FuncFormatter

    unit, k = ("deg", 1 / math.radians(1)) if inp in ANGLE_INPUTS else ("%", 100.0)
    pts = [e for e in entries if e.mach is not None and e.altitude_ft is not None]
    have = [e for e in pts if e.limit is not None]
    none = [e for e in pts if e.limit is None]
    vals = np.array([e.limit * k for e in have])
    if have:
        lo, hi = float(vals.min()), float(vals.max())
        if hi < 1.1 * lo:  # (nearly) one value: a readable colour scale around it
            lo, hi = 0.9 * lo, 1.1 * hi + 1e-12
        norm = Normalize(lo, hi)
        sc = ax.scatter(
            [e.mach for e in have],
            [e.altitude_ft for e in have],
            c=vals,
            s=130,
            cmap="viridis",
            norm=norm,
            edgecolors="black",
            zorder=3,
        )
        ax.figure.colorbar(
            sc,
            ax=ax,
            label=f"validity limit [{unit}]",
            format=FuncFormatter(lambda v, _pos: f"{v:.3g}"),
        )
    for e in have:
        words = {"within": "", "above": "≥", "below": "<", "none": ""}[e.bound]
        ax.annotate(
            f"{words}{e.limit * k:.3g}",
            (e.mach, e.altitude_ft),
            textcoords="offset points",
            xytext=(8, 5),
            fontsize=7,
        )
    if none:
        ax.scatter(
            [e.mach for e in none],
            [e.altitude_ft for e in none],
            marker="x",
            s=60,
            color=FAIL,
            zorder=3,
            label="no limit (failed or not judged)",
        )
        ax.legend(loc="lower right", fontsize=7)
    ax.margins(0.12)
    ax.set_xlabel("Mach number [-]")
    ax.set_ylabel("altitude [ft]")
    ax.set_title(f"{aircraft}, {INPUT_WORDS.get(inp, inp)}: limit over the envelope", loc="left")


__all__ = [
    "CASE_CHANNELS",
    "AmplitudeSeries",
    "CaseView",
    "ChannelView",
    "LimitEntry",
    "PoleSet",
    "amplitude_figure",
    "campaign_figure",
    "case_facts",
    "case_figure",
    "case_view",
    "case_view_from_store",
    "fit_slope",
    "limit_from_margins",
    "mode_table",
    "pole",
    "pole_map_figure",
    "pole_set",
    "series_from_sweep",
]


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
        fig.suptitle(_wrap(_freq_title(result), 140), fontsize=9.5, fontweight="bold")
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
            verdict, colour = _verdict(r.passed)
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
                _wrap(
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
                _wrap(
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
            _log_ticks(aj.xaxis)
            _log_ticks(aj.yaxis)
            aj.set_xlabel(f"amplitude [{unit}]")
            aj.set_ylabel("cost J")
            aj.axhline(flown[0].criteria.max_cost, color=NEUTRAL, ls=":", lw=0.8)
            aj.legend(loc="best")
            ab.set_xscale("log")
            ab.set_yscale("log")
            _log_ticks(ab.xaxis)
            _log_ticks(ab.yaxis)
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
