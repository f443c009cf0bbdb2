"""Amplitude sweeps: how the error grows with the input, and how far the theory holds.

For an input shape, the amplitude is swept over a geometric grid (both signs). For every
channel the *validity limit* is the largest amplitude at which the channel still meets its
tolerance, found by bisection between the last passing and the first failing grid point (not
only read off the grid). The log-log slope of the peak error against amplitude at small
amplitude tests the linearisation itself: about 2 for the absolute error (1 for the relative
error) means the linear model is the tangent of the nonlinear one; a slope near 1 (relative
near 0) means they disagree even in the limit — a wrong derivative, trim or unit.

JSBSim's own integration error is linear in the amplitude (≈ 1-2 % of the response at
dt = 1/240 s, first order in dt), so below some amplitude it, not nonlinearity, dominates the
total error and the total slope tends to 1. Flying ``+a`` and ``−a`` separates the two exactly:
the *even* part ``(y(+a) + y(−a))/2`` holds only the even-order nonlinear terms (slope 2, free
of integration error, which is odd), and the *odd mismatch* ``max|(y(+a) − y(−a))/2 − ŷ(a)|``
over ``max|ŷ(a)|`` is the linear model's disagreement with JSBSim's linear part — small, and
shrinking with dt, when the linearisation is right.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from linval.errors import EnvelopeError, LinvalError
from linval.judge.compare import Comparison
from linval.judge.limits import grid_bracket, side_limit
from linval.judge.sets import get_tolerance
from linval.judge.tolerance import ToleranceSet
from linval.manoeuvres import canonical_input

#: Bisection stops when the bracket is this tight, relative to the amplitude [-].
LIMIT_RTOL = 0.02
#: Amplitudes used for the small-amplitude slope: the smallest few of each sign.
SLOPE_POINTS = 3


@dataclass(frozen=True)
class SweepPoint:
    """One flight of the sweep.

    ``peak_error`` and ``relative_error`` are the total error's; with a decomposition,
    ``margin`` and ``passed`` judge the *nonlinear part* (the total less the model and
    integration errors, which are linear in the amplitude) and ``parts`` holds the peak of
    each part [channel unit].
    """

    amplitude: float
    peak_error: dict[str, float]
    relative_error: dict[str, float]
    margin: dict[str, float]
    passed: dict[str, bool | None]
    event: dict[str, Any] | None = None
    parts: dict[str, dict[str, float]] = field(default_factory=dict)


@dataclass(frozen=True)
class ValidityLimit:
    """The largest amplitude a channel meets its tolerance at, per sign.

    ``positive``/``negative`` are magnitudes [input unit]; ``bound`` says whether the true limit
    lies ``"within"`` the swept range, ``"above"`` it (every amplitude passed: the limit is at
    least the largest one swept) or ``"below"`` it (even the smallest failed).
    """

    channel: str
    positive: float | None
    negative: float | None
    bound_positive: str
    bound_negative: str

    @property
    def limit(self) -> float | None:
        vals = [v for v in (self.positive, self.negative) if v is not None]
        return min(vals) if vals else None

    def to_dict(self) -> dict[str, Any]:
        return {
            "channel": self.channel,
            "limit": self.limit,
            "positive": self.positive,
            "negative": self.negative,
            "bound_positive": self.bound_positive,
            "bound_negative": self.bound_negative,
        }


@dataclass(frozen=True)
class SweepResult:
    """The outcome of an amplitude sweep."""

    input: str
    unit: str
    channels: tuple[str, ...]
    points: tuple[SweepPoint, ...]
    limits: dict[str, ValidityLimit]
    slope: dict[str, float]
    slope_relative: dict[str, float]
    tolerance: str
    slope_even: dict[str, float] = field(default_factory=dict)
    odd_mismatch: dict[str, float] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)
    #: Model part at the smallest amplitude, % of the channel's linear peak (integration
    #: removed), and whether it exceeds the threshold: the linear model itself is off.
    model_error_percent: dict[str, float] = field(default_factory=dict)
    model_error: dict[str, bool | None] = field(default_factory=dict)
    model_threshold: float | None = None
    #: Each channel's diagnosis of that model part (:mod:`linval.validation.evidence`) and
    #: its evidence in words: ``model_error`` is true only where it is "model".
    diagnosis: dict[str, str] = field(default_factory=dict)
    evidence: dict[str, str] = field(default_factory=dict)

    @property
    def amplitudes(self) -> list[float]:
        return [p.amplitude for p in self.points]

    def errors(self, channel: str) -> list[float]:
        return [p.peak_error.get(channel, math.nan) for p in self.points]

    def to_dict(self) -> dict[str, Any]:
        """The ``sweep --json`` form."""
        return {
            "input": self.input,
            "unit": self.unit,
            "tolerance": self.tolerance,
            "amplitudes": self.amplitudes,
            "errors": {c: _nan_none(self.errors(c)) for c in self.channels},
            "relative_errors": {
                c: _nan_none([p.relative_error.get(c, math.nan) for p in self.points])
                for c in self.channels
            },
            "validity_limit": {c: self.limits[c].limit for c in self.channels},
            "validity_limits": {c: self.limits[c].to_dict() for c in self.channels},
            "slope": {c: _nan_none(self.slope[c]) for c in self.channels},
            "slope_relative": {c: _nan_none(self.slope_relative[c]) for c in self.channels},
            "slope_even": {c: _nan_none(self.slope_even.get(c, math.nan)) for c in self.channels},
            "odd_mismatch": {
                c: _nan_none(self.odd_mismatch.get(c, math.nan)) for c in self.channels
            },
            "model_error_percent": {
                c: _nan_none(self.model_error_percent.get(c, math.nan)) for c in self.channels
            },
            "model_error": {c: self.model_error.get(c) for c in self.channels},
            "model_threshold": self.model_threshold,
            "diagnosis": {c: self.diagnosis.get(c) for c in self.channels},
            "evidence": {c: self.evidence.get(c) for c in self.channels},
            "error_parts": {
                c: {
                    part: _nan_none([p.parts.get(c, {}).get(part, math.nan) for p in self.points])
                    for part in ("nonlinear", "model", "integration")
                }
                for c in self.channels
            },
            "limit_basis": "total error" if self.model_threshold is None else "nonlinear part",
            "flights": self.meta.get("flights"),
            "mode": self.meta.get("mode"),
            "slope_range": self.meta.get("slope_range"),
            "events": [{"amplitude": p.amplitude, **p.event} for p in self.points if p.event],
        }


def geometric_grid(a_min: float, a_max: float, n: int, both_signs: bool = True) -> list[float]:
    """``n`` magnitudes spaced geometrically from ``a_min`` to ``a_max``, positive first."""
    if not (0 < a_min < a_max) or n < 2:
        raise LinvalError(
            f"an amplitude grid needs 0 < min < max and n >= 2, got {a_min}, {a_max}, {n}"
        )
    mags = np.geomspace(a_min, a_max, n).tolist()
    return mags + ([-m for m in mags] if both_signs else [])


def _point(
    evaluate: Callable[[float], Comparison],
    a: float,
    channels: Sequence[str],
    tol: ToleranceSet,
    keep: dict | None = None,
    em=None,
) -> SweepPoint:
    try:
        c = evaluate(a)
    except EnvelopeError as exc:
        inf = {ch: math.inf for ch in channels}
        return SweepPoint(
            a,
            inf,
            inf,
            inf,
            dict.fromkeys(channels, False),
            {"kind": exc.kind, "time": exc.time, "message": str(exc)},
        )
    if keep is not None:  # time histories for the even/odd split of the grid points
        keep[a] = {ch: (c.reference[ch], c.prediction[ch]) for ch in channels}
    return _judge(c, a, channels, tol, em)


def _judge(
    c: Comparison, a: float, channels: Sequence[str], tol: ToleranceSet, em=None
) -> SweepPoint:
    """A sweep point from a comparison; with an error model, judged on the nonlinear part."""
    from linval.judge.metrics import channel_metrics

    peak, rel, margin, passed, parts = {}, {}, {}, {}, {}
    for ch in channels:
        r = c.channel(ch)
        m = r.metrics
        peak[ch] = m.peak_error
        ref = abs(m.peak_reference)
        rel[ch] = m.peak_error / ref if ref > 0 and m.excited else math.nan
        ct = tol.channels.get(ch)
        if em is not None and ch in em.k_model:
            n = min(c.reference.n, em.k_model[ch].size)
            y, pred = c.reference[ch][:n], c.prediction[ch][:n]
            model, integ = a * em.k_model[ch][:n], a * em.k_integration[ch][:n]
            # the nonlinear part alone: the prediction plus the parts linear in a
            m = channel_metrics(ch, m.unit, c.reference.time[:n], y, pred + model + integ)
            parts[ch] = {
                "nonlinear": m.peak_error,
                "model": float(np.max(np.abs(model))),
                "integration": float(np.max(np.abs(integ))),
            }
            # judged by the rule the comparison applied (its record window and step times)
            rule = c.tolerance.channels.get(ch, ct) if ct is not None else None
            if rule is None:
                passed[ch], margin[ch] = None, math.nan
            else:
                j = rule.judge(c.reference.time[:n], y, pred + model + integ, m)
                passed[ch] = j.passed
                margin[ch] = (
                    math.nan
                    if j.passed is None
                    else j.margin
                    if j.margin is not None
                    else rule.margin(m)
                )
        else:
            passed[ch] = r.passed
            # the margin the verdict used (record windows, alternatives, step rules)
            margin[ch] = (
                r.margin
                if r.tolerance is not None and r.margin is not None
                else ct.margin(m)
                if ct
                else math.nan
            )
    # "A or B" rules (Part 60's pitch angle or pitch rate): one holding suffices, and the pair's
    # margin is the better one (idempotent where the comparison applied it already)
    groups: dict[str, list[str]] = {}
    for ch in channels:
        ct = tol.channels.get(ch)
        if ct is not None and ct.group and passed.get(ch) is not None:
            groups.setdefault(ct.group, []).append(ch)
    for members in groups.values():
        if len(members) > 1:
            best, ok = min(margin[x] for x in members), any(passed[x] for x in members)
            for x in members:
                margin[x], passed[x] = best, ok
    event = c.meta.get("event")
    return SweepPoint(a, peak, rel, margin, passed, event, parts)


def sweep(
    evaluate: Callable[[float], Comparison],
    amplitudes: Iterable[float],
    *,
    channels: Sequence[str],
    tolerance: str | ToleranceSet | None = None,
    input: str = "",
    unit: str = "",
    refine: bool = True,
    refined: Callable[[float], Comparison] | None = None,
    model_threshold: float | None = None,
    dense: bool = False,
    finer: Callable[[float], Comparison] | None = None,
) -> SweepResult:
    """Find each channel's validity limit (to :data:`LIMIT_RTOL`) over the amplitude range.

    Two ways, which give the same limits (``benchmarks/sweep.py``):

    * ``dense``: fly every amplitude of the grid, then bisect between the last passing and the
      first failing one (what a full error-against-amplitude figure needs);
    * adaptive (default): fly the smallest magnitude at both signs and the largest; then,
      per sign, predict each open limit from the error's growth (log-log interpolation of the
      margin between the nearest passing and failing flights — the a² law where the aircraft
      is smooth), and confirm it by flying just inside it and just outside, 2 % apart. One
      flight judges every channel, so a limit shared by several channels (Part 60's "pitch
      angle or pitch rate") costs one bracket. The A4's elevator doublet sweep takes 15 flights
      instead of 36.

    With ``refined`` (``refined(a)``: the flight at ``a`` with half the time step, recorded
    on the same grid), the error is decomposed (:mod:`linval.validation.decompose`) from the
    smallest magnitude flown at both signs and ``+a`` at dt/2: each channel's model error
    at the smallest amplitude is flagged above ``model_threshold`` of its linear peak, and the
    validity limits judge the nonlinear part alone — the limit of small-perturbation theory,
    whatever the model or the integrator add.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(amplitude) -> Comparison``; may raise :class:`EnvelopeError`, which counts
        as a failure at that amplitude.
    amplitudes : iterable of float
        Signed amplitudes [input unit] (see :func:`geometric_grid`).
    channels : sequence of str
        Channels to judge.
    refine : bool
        Dense mode: bisect between grid points for the limit (default); off reads it off the
        grid.
    dense : bool
        Fly the whole grid (see above).
    """
    from linval.validation.decompose import check_threshold

    tol = get_tolerance(tolerance)
    threshold = check_threshold(model_threshold)
    amplitudes = list(amplitudes)
    histories: dict[float, dict] = {}
    comparisons: dict[float, Comparison] = {}

    def fly(a: float) -> Comparison:
        c = evaluate(a)
        comparisons[a] = c
        return c

    em, flagged, percent, diagnosis, words = None, {}, {}, {}, {}
    if refined is not None:
        fine_flown: dict[float, Comparison] = {}
        dt2 = refined

        def refined(a: float) -> Comparison:  # +a at dt/2 flown once: both checks read it
            if a not in fine_flown:
                fine_flown[a] = dt2(a)
            return fine_flown[a]

        em, percent, flagged = _model_check(fly, refined, amplitudes, channels, threshold)
        if em is not None:
            diagnosis, words = _model_evidence(
                fly, refined, finer, amplitudes, channels, threshold, flagged, comparisons
            )
            flagged = {
                ch: (None if f is None else diagnosis.get(ch, "model") == "model")
                for ch, f in flagged.items()
            }
    adaptive = not dense and em is not None
    if adaptive:  # the grid's ends: the smallest (flown already) and the largest of each sign
        grid_flown = set(comparisons) | {
            max((a for a in amplitudes if a * sign > 0), key=abs, default=None)
            for sign in (1.0, -1.0)
        }
        amplitudes = [a for a in amplitudes if a in grid_flown]
    points = {}
    for a in amplitudes:
        if a in comparisons:
            points[a] = _judge(comparisons[a], a, channels, tol, em)
            histories[a] = {
                ch: (comparisons[a].reference[ch], comparisons[a].prediction[ch]) for ch in channels
            }
        else:
            points[a] = _point(evaluate, a, channels, tol, histories, em)
    comparisons.clear()
    limits = {}
    if adaptive:
        side = {
            sign: _adaptive_limits(evaluate, sign, points, channels, tol, em)
            for sign in (1.0, -1.0)
        }
        for ch in channels:
            limits[ch] = ValidityLimit(
                ch, side[1.0][ch][0], side[-1.0][ch][0], side[1.0][ch][1], side[-1.0][ch][1]
            )
    for ch in channels if not adaptive else ():
        side = {}
        for sign in (1.0, -1.0):
            mags = sorted(abs(a) for a in points if a * sign > 0)
            side[sign] = _limit(evaluate, ch, sign, mags, points, tol, refine, channels, em)
        limits[ch] = ValidityLimit(ch, side[1.0][0], side[-1.0][0], side[1.0][1], side[-1.0][1])
    ordered = tuple(points[a] for a in sorted(points, key=lambda a: (a < 0, abs(a))))
    grid = [p for p in ordered if p.amplitude in set(amplitudes)]
    slope = {ch: small_amplitude_slope(grid, ch, relative=False) for ch in channels}
    slope_rel = {ch: small_amplitude_slope(grid, ch, relative=True) for ch in channels}
    slope_even, odd = even_odd(histories, channels)
    mags = sorted({abs(p.amplitude) for p in grid})
    meta = {
        "mode": "adaptive" if adaptive else "dense",
        "slope_range": (mags[0], mags[min(SLOPE_POINTS, len(mags)) - 1]) if mags else None,
    }
    return SweepResult(
        input,
        unit,
        tuple(channels),
        ordered,
        limits,
        slope,
        slope_rel,
        tol.name,
        slope_even,
        odd,
        meta,
        model_error_percent=percent,
        model_error=flagged,
        model_threshold=threshold if em is not None else None,
        diagnosis=diagnosis,
        evidence=words,
    )


def _model_evidence(
    fly, refined, finer, amplitudes, channels, threshold, flagged, comparisons
) -> tuple[dict[str, str], dict[str, str]]:
    """What the model parts above the threshold are (:func:`linval.validation.evidence.
    diagnose`): the next magnitude of the grid at both signs says whether they are linear in
    the amplitude, ``+a`` at dt/4 (with ``finer``) whether JSBSim's integration error is first
    order at dt. Channels below the threshold are "holds" here (the sweep judges the rest);
    three more flights, only where a channel is a candidate."""
    from linval.validation.decompose import NONLINEAR_FRACTION
    from linval.validation.evidence import diagnose, measure

    mags = sorted({abs(a) for a in amplitudes if a > 0 and -a in amplitudes})
    m0 = mags[0]
    out, words = {}, {}
    candidates = [ch for ch, f in flagged.items() if f]
    for ch, f in flagged.items():
        if f is None:
            out[ch], words[ch] = "not excited", "the input hardly moves it"
        elif not f:
            out[ch], words[ch] = "holds", "model part below the threshold"
    if not candidates:
        return out, words
    try:
        want = (m0, -m0, mags[1], -mags[1]) if len(mags) > 1 else (m0, -m0)
        flown = {a: comparisons[a] if a in comparisons else fly(a) for a in want}
        fine = [refined(m0)] + ([finer(m0)] if finer is not None else [])
    except EnvelopeError:
        for ch in candidates:
            out[ch], words[ch] = "model", "a flight that would check it left the envelope"
        return out, words
    n = min(c.reference.n for c in (*flown.values(), *fine))
    e = lambda c, ch: c.reference[ch][:n] - c.prediction[ch][:n]  # noqa: E731
    for ch in candidates:
        odd = {m: (e(flown[m], ch), e(flown[-m], ch)) for m in mags[:2]}
        refs = [e(flown[m0], ch), *(e(c, ch) for c in fine)]
        pred = flown[m0].prediction[ch][:n]
        ev, _ = measure(odd, refs, m0, pred, lambda v: float(np.max(np.abs(v))))
        out[ch], words[ch] = diagnose(
            ev,
            excited=True,
            failed=False,
            threshold=threshold,
            nonlinear_fraction=NONLINEAR_FRACTION,
        )
    return out, words


def _model_check(
    fly, refined, amplitudes: Sequence[float], channels: Sequence[str], threshold: float
):
    """Decompose the error at the smallest magnitude flown at both signs.

    Three flights: ``±a`` and ``+a`` at dt/2 (with its baseline). At a sweep's smallest
    amplitude the cubic term is negligible (0.02° of elevator: 1e-5 of the model part it could
    be mistaken for), so no second amplitude is flown to separate it.

    Returns the :class:`~linval.validation.decompose.ErrorModel`, the model part at the smallest
    amplitude in % of the linear peak, and whether it exceeds ``threshold`` — or
    ``(None, {}, {})`` when no magnitude is flown at both signs or one of the flights leaves
    the envelope (a decomposition needs the linear regime).
    """
    from linval.validation.decompose import error_model

    mags = sorted({abs(a) for a in amplitudes if a > 0 and -a in amplitudes})
    if not mags:
        return None, {}, {}
    m0 = mags[0]
    try:
        pairs = {a: fly(a) for a in (m0, -m0)}
        fine = refined(m0)
    except EnvelopeError:
        return None, {}, {}
    if any(c.meta.get("event") for c in (*pairs.values(), fine)):
        return None, {}, {}
    n = min(c.reference.n for c in (*pairs.values(), fine))
    sig = lambda c: {ch: c.reference[ch][:n] for ch in channels}  # noqa: E731
    pred = lambda c: {ch: c.prediction[ch][:n] for ch in channels}  # noqa: E731
    pair = lambda a: (sig(pairs[a]), pred(pairs[a]))  # noqa: E731
    em = error_model((m0, pair(m0), pair(-m0)), None, (m0, sig(fine), pred(fine)), channels)
    percent, flagged = {}, {}
    for ch in channels:
        r = pairs[m0].channel(ch)
        peak = float(np.max(np.abs(pairs[m0].prediction[ch][:n])))
        if not r.metrics.excited or not peak > 0:
            percent[ch], flagged[ch] = math.nan, None
            continue
        part = float(np.max(np.abs(m0 * em.k_model[ch])))
        percent[ch] = 100.0 * part / peak
        flagged[ch] = bool(part > threshold * peak)
    return em, percent, flagged


def even_odd(
    histories: dict[float, dict], channels: Sequence[str], *, n: int = SLOPE_POINTS
) -> tuple[dict[str, float], dict[str, float]]:
    """Slope of the even part and the odd mismatch at the smallest amplitude, per channel.

    ``histories[a][channel] = (reference, prediction)`` for the amplitudes flown at both signs.
    """
    mags = sorted({abs(a) for a in histories if a > 0 and -a in histories})
    slope, odd = {}, {}
    for ch in channels:
        xs, ys = [], []
        for k, m in enumerate(mags):
            (yp, pred), (ym, _) = histories[m][ch], histories[-m][ch]
            even = float(np.max(np.abs(yp + ym))) / 2
            if k == 0:
                scale = float(np.max(np.abs(pred)))
                mismatch = float(np.max(np.abs((yp - ym) / 2 - pred)))
                odd[ch] = mismatch / scale if scale > 0 else math.nan
            if k < n and even > 0:
                xs.append(math.log(m))
                ys.append(math.log(even))
        slope[ch] = float(np.polyfit(xs, ys, 1)[0]) if len(xs) >= 2 else math.nan
        odd.setdefault(ch, math.nan)
    return slope, odd


#: Flights an adaptive sweep may add per sign before it settles for the brackets it has.
ADAPTIVE_MAX_FLIGHTS = 24


def _adaptive_limits(
    evaluate, sign: float, points: dict, channels: Sequence[str], tol: ToleranceSet, em
) -> dict[str, tuple[float | None, str]]:
    """Every channel's limit on one side, by predicted and confirmed brackets.

    A channel's limit is bracketed by the largest passing amplitude below its smallest failing
    one; it is settled when the two are :data:`LIMIT_RTOL` apart (then the passing one is the
    limit, as bisection gives it). An open bracket is narrowed by flying the predicted
    crossing (log-log interpolation of the margin), placed just inside it; then just outside
    it. Every flight updates every channel.
    """

    def side_points():
        return sorted(((abs(a), p) for a, p in points.items() if a * sign > 0), key=lambda x: x[0])

    def bracket(ch):
        pts = side_points()
        bound, fail = grid_bracket([p.margin[ch] for _, p in pts])  # the one definition
        if bound == "none":
            return None
        if bound == "above":
            return ("above", pts[-1][0], None)
        if bound == "below":
            return ("below", None, pts[0][0])
        return ("within", pts[fail - 1], pts[fail])

    for _ in range(ADAPTIVE_MAX_FLIGHTS):
        target = None
        for ch in channels:
            b = bracket(ch)
            if b is None or b[0] != "within":
                continue
            lo, hi = b[1][0], b[2][0]
            if hi - lo <= LIMIT_RTOL * lo:
                continue
            guess = _predict_crossing([(m, p.margin[ch]) for m, p in side_points()], lo, hi)
            inside = lo * (1 + LIMIT_RTOL) * 0.9999  # closes the bracket from below
            if guess <= inside:
                a = min(inside, hi / (1 + 1e-6))
            elif guess >= hi / (1 + LIMIT_RTOL):  # close it from above
                a = max(hi / (1 + LIMIT_RTOL) * 1.0001, lo * (1 + 1e-6))
            else:  # just inside the predicted crossing; its twin 2 % above comes next
                a = guess / (1 + 0.45 * LIMIT_RTOL)
            a = min(max(a, lo * (1 + 1e-6)), hi / (1 + 1e-6))
            if target is None or a < target:
                target = a
        if target is None:
            break
        points[sign * target] = _point(evaluate, sign * target, channels, tol, em=em)
    out = {}
    for ch in channels:
        b = bracket(ch)
        if b is None:
            out[ch] = (None, "none")
        elif b[0] == "above":
            out[ch] = (b[1], "above")
        elif b[0] == "below":
            out[ch] = (None, "below")
        else:
            out[ch] = (b[1][0], "within")
    return out


def _predict_crossing(samples: Sequence[tuple[float, float]], lo: float, hi: float) -> float:
    """Where the margin crosses 1 between ``lo`` and ``hi`` [input unit], predicted.

    ``samples`` are (amplitude, margin) of the flights of one sign. The error's growth is
    smooth in log-log (slope 2 for a quadratic nonlinearity, steepening as higher orders
    come in), so the prediction is a parabola in (log a, log margin) through the bracket's
    ends and the flight nearest to them beyond, solved for margin 1; the straight line between
    the ends where that fails.
    """
    pts = sorted((a, m) for a, m in samples if a > 0 and m > 0 and math.isfinite(m))
    ends = [x for x in pts if x[0] in (lo, hi)]
    if len(ends) < 2:
        return math.sqrt(lo * hi)
    others = sorted(
        (x for x in pts if x[0] not in (lo, hi)),
        key=lambda x: min(abs(math.log(x[0] / lo)), abs(math.log(x[0] / hi))),
    )
    xl, xh = math.log(lo), math.log(hi)
    yl, yh = math.log(ends[0][1]), math.log(ends[1][1])
    line = xl + (0.0 - yl) * (xh - xl) / (yh - yl) if yh != yl else 0.5 * (xl + xh)
    if others:
        xs = np.log([lo, hi, others[0][0]])
        ys = np.log([ends[0][1], ends[1][1], others[0][1]])
        c2, c1, c0 = np.polyfit(xs, ys, 2)
        roots = np.roots([c2, c1, c0])
        inside = [float(r.real) for r in roots if abs(r.imag) < 1e-12 and xl < r.real < xh]
        if inside:  # the root nearest the straight-line guess
            return math.exp(min(inside, key=lambda r: abs(r - line)))
    return math.exp(line)


def _limit(
    evaluate, ch, sign, mags, points, tol, refine, channels, em=None
) -> tuple[float | None, str]:
    # read off the grid (linval.judge.limits, the report's too); NaN at the smallest: the
    # channel is not judged by this tolerance set
    bound, first_fail = grid_bracket([points[sign * m].margin[ch] for m in mags])
    if bound != "within":
        return side_limit(mags, [points[sign * m].margin[ch] for m in mags])
    lo, hi = mags[first_fail - 1], mags[first_fail]
    while refine and hi - lo > LIMIT_RTOL * lo:
        mid = math.sqrt(lo * hi)
        # one flight gives every channel: keep them all, later channels may reuse the point
        p = _point(evaluate, sign * mid, channels, tol, em=em)
        points[sign * mid] = p
        if p.margin[ch] <= 1.0:
            lo = mid
        else:
            hi = mid
    return lo, "within"


def small_amplitude_slope(
    points: Sequence[SweepPoint], channel: str, *, relative: bool = False, n: int = SLOPE_POINTS
) -> float:
    """Least-squares slope of log(error) against log|amplitude| over the smallest amplitudes.

    Uses the ``n`` smallest magnitudes of each sign together (so a quadratic term that only
    shows with one sign still counts). NaN where the channel has no finite positive error.
    """
    xs, ys = [], []
    for sign in (1, -1):
        side = sorted(
            (p for p in points if p.amplitude * sign > 0), key=lambda p: abs(p.amplitude)
        )[:n]
        for p in side:
            e = (p.relative_error if relative else p.peak_error).get(channel, math.nan)
            if e > 0 and math.isfinite(e):
                xs.append(math.log(abs(p.amplitude)))
                ys.append(math.log(e))
    if len(xs) < 2 or np.ptp(xs) == 0:
        return math.nan
    return float(np.polyfit(xs, ys, 1)[0])


def _nan_none(v):
    if isinstance(v, list):
        return [_nan_none(x) for x in v]
    return None if (isinstance(v, float) and not math.isfinite(v)) else v


def default_amplitudes(input: str, both_signs: bool = True) -> list[float]:
    """The default sweep grid: elevator, aileron and rudder 0.02°…5°, throttle 0.002…0.3
    (8 points each sign)."""
    inp = canonical_input(input)
    angle = (math.radians(0.02), math.radians(5.0))
    lo, hi = {"eta": angle, "xi": angle, "zeta": angle, "epsilon": (0.002, 0.3)}[inp]

    return geometric_grid(lo, hi, 8, both_signs)
