"""Nonlinear against linear: metrics per channel, tolerance sets, pass/fail with reasons.

`compare` sees two :class:`~linval.response.Response` objects and nothing else: the reference
(JSBSim, the "truth") and the prediction (the linear model). Both are perturbations from the
trim on the same time grid.

Metrics per channel (``y`` reference, ``ŷ`` prediction, ``e = ŷ − y``):

* ``peak_error``  max |e| [channel unit], and ``t_peak_error`` when it happens [s];
* ``rms_error``   sqrt(mean e²) [channel unit];
* ``nrmse``       ||e|| / ||y − mean(y)||; ``fit_percent`` = 100 (1 − nrmse) (MATLAB ``compare``);
* ``tic``         Theil's inequality coefficient rms(e) / (rms(y) + rms(ŷ)), 0 (perfect) … 1;
* ``peak_value_error`` and ``peak_time_error``: the signed extreme of ŷ minus that of y, and the
  difference of their times.

Relative metrics are undefined (NaN) for a channel the input hardly excites (its reference is
below :data:`QUIET_FLOOR`); such a channel is judged on its absolute error only.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from linval.errors import ConfigError, LinvalError, unknown
from linval.response import Response, within
from linval.units import DEG, G0, KT

#: Below these reference RMS levels [channel unit] a channel counts as not excited: relative
#: metrics are then dominated by round-off and drift and are reported as NaN.
QUIET_FLOOR: dict[str, float] = {
    "u": 1e-6,
    "w": 1e-6,
    "V": 1e-6,
    "alpha": 1e-9,
    "q": 1e-9,
    "theta": 1e-9,
    "gamma": 1e-9,
    "h": 1e-6,
    "tau": 1e-4,
    "az": 1e-6,
    "beta": 1e-9,
    "p": 1e-9,
    "r": 1e-9,
    "phi": 1e-9,
    "psi": 1e-9,
    "ay": 1e-6,
    "v": 1e-6,
}


#: Samples of the free response used to estimate modes (after decimation).
MODE_SAMPLES = 200


@dataclass(frozen=True)
class ChannelMetrics:
    """Error metrics of one channel (see the module docstring)."""

    name: str
    unit: str
    peak_error: float
    t_peak_error: float
    rms_error: float
    nrmse: float
    fit_percent: float
    tic: float
    peak_reference: float
    peak_prediction: float
    peak_value_error: float
    peak_time_error: float
    excited: bool

    def to_dict(self) -> dict[str, Any]:
        return {k: _jsonable(v) for k, v in self.__dict__.items()}


def channel_metrics(
    name: str, unit: str, time: np.ndarray, y: np.ndarray, yhat: np.ndarray
) -> ChannelMetrics:
    """Compute :class:`ChannelMetrics` for reference ``y`` and prediction ``yhat``."""
    return channels_metrics(
        [name], [unit], time, np.reshape(y, (1, -1)), np.reshape(yhat, (1, -1))
    )[0]


def channels_metrics(
    names: Sequence[str], units: Sequence[str], time: np.ndarray, Y: np.ndarray, Yhat: np.ndarray
) -> list[ChannelMetrics]:
    """:class:`ChannelMetrics` of every row of ``Y`` (references) against ``Yhat``, computed
    for all rows at once (each reduction runs along a row as it would along the channel's own
    array, and the norms are its dot products: a row's numbers do not depend on the others),
    at a quarter of the cost of one call per channel."""
    Y = np.ascontiguousarray(Y, dtype=float)
    Yhat = np.ascontiguousarray(Yhat, dtype=float)
    E = Yhat - Y
    k = np.argmax(np.abs(E), axis=1)
    rms_e, rms_y, rms_yhat = (np.sqrt(np.mean(v * v, axis=1)).tolist() for v in (E, Y, Yhat))
    D = Y - Y.mean(axis=1)[:, None]
    ky, kh = np.argmax(np.abs(Y), axis=1), np.argmax(np.abs(Yhat), axis=1)
    rows = np.arange(Y.shape[0])
    peak_e = np.abs(E[rows, k]).tolist()
    t_e, t_y, t_h = time[k].tolist(), time[ky].tolist(), time[kh].tolist()
    py, ph = Y[rows, ky].tolist(), Yhat[rows, kh].tolist()
    out = []
    for i, (name, unit) in enumerate(zip(names, units, strict=True)):
        excited = rms_y[i] > QUIET_FLOOR.get(name, 1e-9)
        spread = math.sqrt(float(D[i].dot(D[i])))
        if excited and spread > 0:
            nrmse = math.sqrt(float(E[i].dot(E[i]))) / spread
            fit = 100.0 * (1.0 - nrmse)
            tic = rms_e[i] / (rms_y[i] + rms_yhat[i])
        else:
            nrmse = fit = tic = math.nan
        out.append(
            ChannelMetrics(
                name=name,
                unit=unit,
                peak_error=peak_e[i],
                t_peak_error=t_e[i],
                rms_error=rms_e[i],
                nrmse=nrmse,
                fit_percent=fit,
                tic=tic,
                peak_reference=py[i],
                peak_prediction=ph[i],
                peak_value_error=ph[i] - py[i],
                peak_time_error=t_h[i] - t_y[i],
                excited=bool(excited),
            )
        )
    return out


# -- tolerances --------------------------------------------------------------------------------
#: What each channel measures, in the words a flight-test engineer uses. linval records the
#: body-axis u, not the airspeed V; for the small incidences of cruise ΔV = u cos αe + w sin αe
#: differs from u by a few per cent of w, so airspeed tolerances are applied to u and say so.
QUANTITY: dict[str, str] = {
    "u": "airspeed (body-axis u)",
    "w": "body-axis w",
    "V": "airspeed",
    "alpha": "angle of attack",
    "q": "pitch rate",
    "theta": "pitch angle",
    "h": "altitude",
    "gamma": "flight-path angle",
    "tau": "thrust",
    "az": "normal acceleration",
}
#: Thrust step rule: the steady value is the mean over this window after the power change is
#: complete [s]: late enough for a turbine's spool ramp (0.05 s for a 2 % step on the A4, about
#: 2 s for a full-travel step) and a piston's lag (0.4 s on the c172p), early enough that the
#: phugoid has hardly changed the speed the thrust also depends on.
STEADY_WINDOW: tuple[float, float] = (2.0, 3.0)
#: A 10-90 % rise shorter than this many record steps is not resolved by the recording: the
#: interpolated crossings then measure the sampling, not the response.
RISE_RESOLVED_STEPS = 2.0


@dataclass(frozen=True)
class ChannelTolerance:
    """Acceptance bounds for one channel, and where they come from.

    Parameters
    ----------
    peak : float, optional
        Largest allowed |ŷ − y| at any time in the record window [channel unit].
    relative : float, optional
        Largest allowed peak error as a fraction of the reference's largest |y| in the record
        window (the parameter's maximum value in the test) [-].
    fit_percent : float, optional
        Smallest allowed fit % (excited channels only).
    tic : float, optional
        Largest allowed Theil coefficient (excited channels only).
    either : bool
        ``peak`` and ``relative`` are alternatives and the less restrictive applies (Part 60's
        "±20 % or ±1.5°"); without it every bound given must hold.
    source : str
        Where the rule comes from (``"part60 2.c.10"``, ``"linval"``); empty: the set's name.
    quantity : str
        The channel in words (default :data:`QUANTITY`).
    reason : str
        One line: why the rule is what it is (linval's own rules).
    group : str
        Channels sharing a group are alternatives: the test passes when one of them does
        (Part 60's "±1.5° pitch angle or ±2°/s pitch rate").
    window_rel : (float, float), optional
        Record window stated by the regulation: from ``window_rel[0]`` s before the input starts
        to ``window_rel[1]`` s after it is complete [s]; resolved into ``window``.
    window : (float, float), optional
        The record window in the record's time [s] (``None``: the whole record).
    step : bool
        Judge a step response by its steady change and its 10-90 % rise time against the
        linear model's instead of the peak error (thrust on throttle steps).
    steady_rel : float, optional
        Largest allowed steady-change error as a fraction of the reference's change [-].
    rise_rel : float, optional
        Largest allowed rise-time error as a fraction of the reference's rise time, or one
        record step if larger [-].
    t_on, t_done : float, optional
        When the input starts and when it is complete [s] (resolved from the manoeuvre).
    """

    peak: float | None = None
    relative: float | None = None
    fit_percent: float | None = None
    tic: float | None = None
    either: bool = False
    source: str = ""
    quantity: str = ""
    reason: str = ""
    group: str = ""
    window_rel: tuple[float, float] | None = None
    window: tuple[float, float] | None = None
    step: bool = False
    steady_rel: float | None = None
    rise_rel: float | None = None
    t_on: float | None = None
    t_done: float | None = None

    def describe(self, unit: str) -> str:
        """The bounds in words (``"±1.5 deg or ±20 % of its largest change, the larger"``)."""
        if self.step:
            parts = []
            if self.steady_rel is not None:
                parts.append(f"steady change ±{100 * self.steady_rel:g} %")
            if self.rise_rel is not None:
                parts.append(f"10-90 % rise time ±{100 * self.rise_rel:g} % or ±1 sample")
            return ", ".join(parts) + " of JSBSim's" if parts else "none"
        parts = []
        if self.peak is not None:
            kt, g = self.peak / KT, self.peak / G0
            if unit == "ft/s" and kt > 0 and abs(kt - round(kt)) < 1e-9:
                parts.append(f"±{kt:g} kt ({_fmt_value(self.peak, unit)})")
            elif unit == "ft/s^2" and g > 0 and abs(100 * g - round(100 * g)) < 1e-9:
                parts.append(f"±{g:g} g ({_fmt_value(self.peak, unit)})")
            else:
                parts.append(f"±{_fmt_value(self.peak, unit)}")
        if self.relative is not None:
            parts.append(f"±{100 * self.relative:g} % of its largest change")
        bounds = (
            " or ".join(parts) + (", the larger" if len(parts) > 1 else "")
            if self.either
            else ", ".join(parts)
        )
        extra = []
        if self.fit_percent is not None:
            extra.append(f"fit ≥ {self.fit_percent:g} %")
        if self.tic is not None:
            extra.append(f"TIC ≤ {self.tic:g}")
        return ", ".join([p for p in (bounds,) if p] + extra) or "none"

    def rule_text(self, channel: str, unit: str, set_name: str = "") -> str:
        """``"part60 2.c.10: pitch rate ±2 deg/s"``: source, quantity, bounds, window."""
        src = self.source or set_name or "custom"
        text = f"{src}: {self.quantity or QUANTITY.get(channel, channel)} {self.describe(unit)}"
        if self.window_rel is not None:
            before, after = self.window_rel
            text += f" (record from {before:g} s before the input to {after:g} s after it)"
        return text

    def check(self, m: ChannelMetrics) -> tuple[bool, tuple[str, ...]]:
        """Whether ``m`` (whole-record metrics) meets the bounds, and why not."""
        why = []
        bound = self._allowed(abs(m.peak_reference), m.excited)
        if bound is not None and not m.peak_error <= bound[0]:
            why.append(_peak_reason(m.peak_error, m.t_peak_error, bound, m.unit))
        why += self._fit_reasons(m)
        return (not why), tuple(why)

    def _allowed(self, basis: float, excited: bool) -> tuple[float, str] | None:
        """The allowed peak error [unit] and which bound gave it, or None (no peak bound)."""
        cands = []
        if self.peak is not None:
            cands.append((self.peak, "abs"))
        if self.relative is not None and (excited or self.either):
            cands.append((self.relative * basis, "rel"))
        if not cands:
            return None
        return max(cands) if self.either else min(cands)

    def _fit_reasons(self, m: ChannelMetrics) -> list[str]:
        why = []
        if self.fit_percent is not None and m.excited and not m.fit_percent >= self.fit_percent:
            why.append(f"fit {m.fit_percent:.1f} % is below the {self.fit_percent:g} % required")
        if self.tic is not None and m.excited and not m.tic <= self.tic:
            why.append(f"TIC {m.tic:.3f} is above the {self.tic:g} allowed")
        return why

    def margin(self, m: ChannelMetrics) -> float:
        """Worst ratio of measured to allowed over the whole record (≤ 1 passes).

        The whole-record figure for peak and fit bounds; a rule with a record window or a step
        rule has its margin in :attr:`ChannelResult.margin`, which is what the verdict used.
        """
        ratios = []
        bound = self._allowed(abs(m.peak_reference), True)
        if bound is not None:
            ratios.append(
                m.peak_error / bound[0]
                if bound[0] > 0
                else (0.0 if m.peak_error == 0 else math.inf)
            )
        if self.fit_percent is not None and m.excited:
            ratios.append((100.0 - m.fit_percent) / max(100.0 - self.fit_percent, 1e-12))
        if self.tic is not None and m.excited:
            ratios.append(m.tic / self.tic)
        return max(ratios) if ratios else 0.0

    def judge(
        self, time: np.ndarray, y: np.ndarray, yhat: np.ndarray, m: ChannelMetrics
    ) -> Judgement:
        """Apply the rule to reference ``y`` and prediction ``yhat``: the verdict with reasons."""
        if self.step:
            return _judge_step(self, time, y, yhat, m)
        # the record window is the samples i0..i1-1 of the (increasing) record times; the
        # peak error is its first largest |ŷ − y|; an empty window reads sample 0, basis 0
        i0, i1 = _window_range(time, self.window)
        e = np.abs(yhat[i0:i1] - y[i0:i1])
        k = i0 + int(np.argmax(e)) if i1 > i0 else 0
        peak_e = float(e[k - i0]) if i1 > i0 else float(abs(yhat[0] - y[0]))
        t_e = float(time[k])
        basis = float(np.max(np.abs(y[i0:i1]))) if i1 > i0 else 0.0
        why: list[str] = []
        ratios: list[float] = []
        measured = allowed = None
        measured_text = allowed_text = ""
        bound = self._allowed(basis, m.excited)
        if bound is not None:
            measured, allowed = peak_e, bound[0]
            measured_text = f"peak error {_fmt_value(peak_e, m.unit)} at t = {t_e:.2f} s"
            allowed_text = _allowed_text(self, bound, basis, m.unit)
            ratios.append(peak_e / allowed if allowed > 0 else (0.0 if peak_e == 0 else math.inf))
            if not peak_e <= allowed:
                why.append(_peak_reason(peak_e, t_e, bound, m.unit, self, basis))
        if self.fit_percent is not None or self.tic is not None:
            fits = []
            if self.fit_percent is not None and m.excited:
                ratios.append((100.0 - m.fit_percent) / max(100.0 - self.fit_percent, 1e-12))
                fits.append(f"fit {m.fit_percent:.1f} %")
            if self.tic is not None and m.excited:
                ratios.append(m.tic / self.tic)
                fits.append(f"TIC {m.tic:.3f}")
            if fits:
                measured_text = ", ".join([measured_text] * bool(measured_text) + fits)
                allowed_text = self.describe(m.unit) if not allowed_text else allowed_text
            why += self._fit_reasons(m)
        if (
            self.window is not None
            and self.window_rel is not None
            and time.size
            and time[-1] < self.window[1] - 1e-9
        ):
            after = time[-1] - self.window[1] + self.window_rel[1]
            measured_text += (
                f"; the record ends {after:.3g} s after the input, short of the "
                f"{self.window_rel[1]:g} s the rule's window asks for: judged "
                "over what it has"
            )
        margin = max(ratios) if ratios else None
        return Judgement(
            not why, tuple(why), measured, allowed, measured_text, allowed_text, margin
        )


def _window_range(time: np.ndarray, window: tuple[float, float] | None) -> tuple[int, int]:
    """Samples ``i0 .. i1-1`` of the increasing ``time`` within ``window`` (1e-9 s slack at
    both ends): those of ``(time >= w0 - 1e-9) & (time <= w1 + 1e-9)``, by bisection."""
    if window is None:
        return 0, time.size
    i0 = int(np.searchsorted(time, window[0] - 1e-9, side="left"))
    i1 = int(np.searchsorted(time, window[1] + 1e-9, side="right"))
    return i0, max(i0, i1)


@dataclass(frozen=True)
class Judgement:
    """One rule applied to one channel: the verdict, the figures and the reasons in words."""

    passed: bool | None  # None: the rule does not apply to this flight (measured_text: why)
    reasons: tuple[str, ...]
    measured: float | None
    allowed: float | None
    measured_text: str
    allowed_text: str
    margin: float | None
    details: Mapping[str, Any] = field(default_factory=dict)


def _allowed_text(ct: ChannelTolerance, bound: tuple[float, str], basis: float, unit: str) -> str:
    val = f"±{_fmt_value(bound[0], unit)}"
    if ct.peak is not None and ct.relative is not None:
        other = (
            f"{100 * ct.relative:g} % of the largest change {_fmt_value(basis, unit)}"
            if bound[1] == "abs"
            else f"±{_fmt_value(ct.peak, unit)}"
        )
        word = "larger" if ct.either else "smaller"
        if bound[1] == "rel":
            val += (
                f" ({100 * ct.relative:g} % of the largest change "
                f"{_fmt_value(basis, unit)}, {word} than {other})"
            )
        else:
            val += f" ({word} than {other})"
    elif bound[1] == "rel":
        val += f" ({100 * ct.relative:g} % of the largest change {_fmt_value(basis, unit)})"
    return val


def _peak_reason(
    err: float,
    t: float,
    bound: tuple[float, str],
    unit: str,
    ct: ChannelTolerance | None = None,
    basis: float | None = None,
) -> str:
    if ct is not None and basis is not None:
        allowed = _allowed_text(ct, bound, basis, unit)
    else:
        allowed = f"±{_fmt_value(bound[0], unit)}"
    return f"peak error {_fmt_value(err, unit)} at t = {t:.2f} s exceeds the {allowed} allowed"


@dataclass(frozen=True)
class StepFacts:
    """A step response read off its samples.

    Parameters
    ----------
    steady : float
        Mean change over :data:`STEADY_WINDOW` after the input is complete [unit].
    rise : float
        10-90 % rise time of that change [s] (NaN when the response never crosses 90 %).
    resolved : bool
        Whether the rise spans at least :data:`RISE_RESOLVED_STEPS` record steps.
    rate : float
        Mean rate over the rise, 0.8 · steady / rise [unit/s] (a turbine's spool ramp rate).
    dt : float
        Record step [s].
    """

    steady: float
    rise: float
    resolved: bool
    rate: float
    dt: float
    t90: float = math.nan
    window: tuple[float, float] = (math.nan, math.nan)


def step_facts(
    time: np.ndarray, y: np.ndarray, t_on: float, t_done: float, settle: float = 0.0
) -> StepFacts:
    """Steady change and 10-90 % rise time of a step response ``y`` starting at ``t_on`` [s].

    The steady value is the mean over :data:`STEADY_WINDOW` after ``t_done``, moved later by
    ``settle`` [s] for a slow response (see :func:`_judge_step`).
    """
    dt = float(time[1] - time[0]) if time.size > 1 else math.nan
    a, b = t_done + STEADY_WINDOW[0] + settle, t_done + STEADY_WINDOW[1] + settle
    mask = (time >= a) & (time <= b)
    if not mask.any():  # a short record: its last fifth after the input
        after = time >= t_done
        n = max(1, int(after.sum()) // 5)
        mask = np.zeros(time.shape, bool)
        mask[np.flatnonzero(after)[-n:]] = True
    steady = float(np.mean(y[mask]))
    rise = math.nan
    if steady != 0:
        s = (y - 0.0) / steady
        after = np.flatnonzero(time >= t_on - 1e-9)

        def crossing(level: float) -> float:
            for i in after:
                if s[i] >= level:
                    if i == 0 or time[i] <= t_on:
                        return float(time[i])
                    f = (level - s[i - 1]) / (s[i] - s[i - 1])
                    return float(time[i - 1] + f * (time[i] - time[i - 1]))
            return math.nan

        t90 = crossing(0.9)
        rise = t90 - crossing(0.1)
    else:
        t90 = math.nan
    resolved = bool(math.isfinite(rise) and rise >= RISE_RESOLVED_STEPS * dt)
    rate = 0.8 * steady / rise if math.isfinite(rise) and rise > 0 else math.inf
    used = time[mask]
    return StepFacts(steady, rise, resolved, rate, dt, t90, (float(used[0]), float(used[-1])))


def _judge_step(
    ct: ChannelTolerance, time: np.ndarray, y: np.ndarray, yhat: np.ndarray, m: ChannelMetrics
) -> Judgement:
    u = m.unit
    t_on = ct.t_on if ct.t_on is not None else float(time[0])
    t_done = ct.t_done if ct.t_done is not None else t_on
    ref, lin = step_facts(time, y, t_on, t_done), step_facts(time, yhat, t_on, t_done)
    peak = float(np.max(np.abs(yhat))) if yhat.size else 0.0
    if not abs(lin.steady) >= 0.5 * peak or peak == 0:
        # no settled change to judge (a pulse or doublet returns to trim): the step rule is
        # about a lag's gain and rise, which such an input's edges do not show apart
        src = ct.source or "this rule"
        return Judgement(
            None,
            (),
            None,
            None,
            f"{src} judges {QUANTITY.get(m.name, m.name)} "
            "on throttle steps and ramps (a settled change); this input returns "
            "towards trim",
            "",
            None,
        )
    # A slow response (a piston's lag, a large turbine step) is not settled 2 s after the input:
    # start the window at three times the slower 90 % time (a first-order lag is then within
    # 0.1 % of its final value).
    t90 = max((f.t90 for f in (ref, lin) if math.isfinite(f.t90)), default=t_on)
    settle = max(0.0, 3.0 * (t90 - t_on) - STEADY_WINDOW[0])
    if settle > 0:
        ref = step_facts(time, y, t_on, t_done, settle)
        lin = step_facts(time, yhat, t_on, t_done, settle)
    why: list[str] = []
    ratios: list[float] = []
    err = abs(lin.steady - ref.steady)
    allowed = (ct.steady_rel or 0.0) * abs(ref.steady)
    ratios.append(err / allowed if allowed > 0 else (0.0 if err == 0 else math.inf))
    if not err <= allowed:
        why.append(
            f"steady thrust change: linear {_fmt_value(lin.steady, u)} against JSBSim's "
            f"{_fmt_value(ref.steady, u)}, an error of {_fmt_value(err, u)} beyond the "
            f"±{_fmt_value(allowed, u)} ({100 * (ct.steady_rel or 0):g} %) allowed"
        )

    def rise_words(f: StepFacts, who: str) -> str:
        if not math.isfinite(f.rise):
            return f"{who} does not reach 90 % of its steady change"
        if not f.resolved:
            n = max(1, math.ceil(f.rise / f.dt - 1e-9))
            steps = f"{n} record step{'s' if n > 1 else ''}"
            if who == "JSBSim":  # data, not a model: say what the samples show
                return (
                    f"JSBSim's 10-90 % rise falls within {steps} of dt = {f.dt:.4g} s, "
                    f"not resolved (mean rate about {_fmt_rate(abs(f.rate), u)})"
                )
            return (
                f"{who}: static gain — lag not resolved at dt = {f.dt:.4g} s "
                f"(its 10-90 % rise falls within {steps})"
            )
        return f"{who} rises in {f.rise:.3g} s (10-90 %, mean rate {_fmt_rate(f.rate, u)})"

    rise_text = f"{rise_words(ref, 'JSBSim')}; {rise_words(lin, 'linear model')}"
    rise_judged = ct.rise_rel is not None and lin.resolved and math.isfinite(ref.rise)
    rise_allowed = None
    if rise_judged:
        rise_allowed = max(ct.rise_rel * ref.rise, ref.dt)
        rerr = abs(lin.rise - ref.rise)
        ratios.append(rerr / rise_allowed)
        if not rerr <= rise_allowed:
            why.append(
                f"10-90 % rise time: linear {lin.rise:.3g} s against JSBSim's "
                f"{ref.rise:.3g} s, beyond the ±{rise_allowed:.3g} s allowed"
            )
    elif ct.rise_rel is not None:
        rise_text += "; only the steady change is judged"
    measured_text = (
        f"steady change (mean over t = {ref.window[0]:.3g}-{ref.window[1]:.3g} s) "
        f"{_fmt_value(ref.steady, u)} (JSBSim) against {_fmt_value(lin.steady, u)} "
        f"(linear), error {_fmt_value(err, u)}; " + rise_text
    )
    allowed_text = f"steady change ±{_fmt_value(allowed, u)} ({100 * (ct.steady_rel or 0):g} %)"
    if rise_allowed is not None:
        allowed_text += f", rise time ±{rise_allowed:.3g} s"
    details = {
        "steady_reference": ref.steady,
        "steady_linear": lin.steady,
        "rise_reference": ref.rise,
        "rise_linear": lin.rise,
        "rise_resolved_reference": ref.resolved,
        "rise_resolved_linear": lin.resolved,
        "rate_reference": ref.rate,
        "rise_judged": rise_judged,
        "record_dt": ref.dt,
        "steady_window": list(ref.window),
    }
    return Judgement(
        not why,
        tuple(why),
        err,
        allowed,
        measured_text,
        allowed_text,
        max(ratios),
        {k: _jsonable(v) for k, v in details.items()},
    )


def _fmt_rate(rate: float, unit: str) -> str:
    if not math.isfinite(rate):
        return "∞"
    if unit == "lbf" and abs(rate) >= 1000:
        return f"{rate / 1000:.3g} klbf/s"
    return f"{_fmt_value(rate, unit)}/s"


@dataclass(frozen=True)
class ManoeuvreTest:
    """One named test of a tolerance set: what it judges for one kind of manoeuvre.

    Parameters
    ----------
    code : str
        The test's name in its source (``"2.c.10"``).
    title : str
        In words (``"short period dynamics"``).
    channels : mapping of str to ChannelTolerance
        The channels it judges; the others are "not judged" by it.
    modes : frozenset of str
        The estimated modes it judges (where the flight shows them).
    note : str
        How linval applies it (one line).
    """

    code: str
    title: str
    channels: Mapping[str, ChannelTolerance]
    modes: frozenset[str] = frozenset()
    note: str = ""


@dataclass(frozen=True)
class ToleranceSet:
    """Named per-channel tolerances, plus tolerances on modes estimated from the responses.

    Parameters
    ----------
    name : str
        The set's name (``part60``, ...).
    channels : mapping of str to ChannelTolerance
        Per-channel bounds; channels not listed are reported but not judged. For a set with
        ``tests`` these are the bounds of the elevator test, used when the manoeuvre is unknown;
        :func:`resolve_tolerance` replaces them by the test that applies.
    description : str
        Where the numbers come from.
    mode_period_rel, mode_t_half_rel, mode_zeta_abs : float, optional
        Tolerances on oscillatory modes estimated from the nonlinear response against the
        linear eigenvalues (period and time to half amplitude relative, damping ratio absolute);
        a mode passes if its period holds and either its time to half amplitude or its damping
        ratio does (as Part 60 allows).
    mode_period_abs : mapping of str to float, optional
        An absolute alternative on the period [s] by mode name (Part 60's Dutch roll: "±0.5 s
        or ±10 % of period"); the period holds within the larger of it and
        ``mode_period_rel`` of the linear period, the less restrictive of the two.
    tests : mapping of str to ManoeuvreTest
        The set's named tests by driven input (``"eta"``, ``"epsilon"``); empty: ``channels``
        apply to every manoeuvre (thrust for throttle inputs only).
    test : str
        After :func:`resolve_tolerance`: the test that applied, in words.
    judged_modes : frozenset of str, optional
        After resolution: the modes the test judges (``None``: every mode the input excites).
    resolved : bool
        Whether :func:`resolve_tolerance` has chosen the test.
    """

    name: str
    channels: Mapping[str, ChannelTolerance]
    description: str = ""
    mode_period_rel: float | None = None
    mode_t_half_rel: float | None = None
    mode_zeta_abs: float | None = None
    tests: Mapping[str, ManoeuvreTest] = field(default_factory=dict)
    mode_period_abs: Mapping[str, float] = field(default_factory=dict)
    test: str = ""
    judged_modes: frozenset[str] | None = None
    resolved: bool = False


def resolve_tolerance(
    tol: ToleranceSet, driven: Iterable[str], t_on: float | None = None, t_done: float | None = None
) -> ToleranceSet:
    """The set as it applies to a manoeuvre driving ``driven`` from ``t_on`` to ``t_done`` [s].

    A set with named tests picks the test of the manoeuvre's kind (a throttle input is a power
    change, 2.c.1; an elevator input the short period, 2.c.10) and fixes its record windows
    and step times; a set without tests judges thrust for throttle inputs only (under an
    elevator input thrust moves by a fraction of a pound through speed and height).
    Resolving a resolved set returns it unchanged.
    """
    if tol.resolved:
        return tol
    driven = set(driven)
    if not tol.tests:
        chans = dict(tol.channels)
        if "epsilon" not in driven:
            chans.pop("tau", None)
        else:
            chans = {k: _timed(v, t_on, t_done) for k, v in chans.items()}
        return replace(tol, channels=chans, resolved=True)
    key = "epsilon" if "epsilon" in driven else "eta" if "eta" in driven else None
    # the lateral axis: an aileron input is a roll test, a rudder input a Dutch-roll test;
    # a manoeuvre driving both axes is judged by both axes' tests
    lat = "xi" if "xi" in driven else "zeta" if "zeta" in driven else None
    found = [
        t
        for t in (tol.tests.get(key) if key else None, tol.tests.get(lat) if lat else None)
        if t is not None
    ]
    if not found:
        what = {
            "eta": "elevator",
            "epsilon": "throttle",
            "xi": "aileron",
            "zeta": "rudder",
            None: "unforced",
        }[key or lat]
        return replace(
            tol,
            channels={},
            tests={},
            resolved=True,
            judged_modes=frozenset(),
            test=f"{tol.name} has no test for {what} flights",
        )
    chans = {k: _timed(v, t_on, t_done) for test in found for k, v in test.channels.items()}
    return replace(
        tol,
        channels=chans,
        tests={},
        resolved=True,
        judged_modes=frozenset().union(*(t.modes for t in found)),
        test=" and ".join(
            f"{tol.name}{' ' if t.code[:1].isdigit() else ': '}{t.code} {t.title}" for t in found
        ),
    )


def _timed(ct: ChannelTolerance, t_on: float | None, t_done: float | None) -> ChannelTolerance:
    if t_on is None:
        return ct
    t_done = t_on if t_done is None else t_done
    window = ct.window
    if ct.window_rel is not None:
        window = (t_on - ct.window_rel[0], t_done + ct.window_rel[1])
    return replace(ct, window=window, t_on=t_on, t_done=t_done)


def input_timing(r: Response) -> tuple[set[str], float | None, float | None]:
    """Which inputs a response records as moving, when the first starts and the last settles."""
    driven, starts, dones = set(), [], []
    for inp in ("eta", "epsilon", "xi", "zeta"):
        if inp not in r:
            continue
        v = r[inp]
        moving = np.flatnonzero(np.abs(v) > 0)
        if moving.size == 0:
            continue
        driven.add(inp)
        starts.append(float(r.time[moving[0]]))
        changes = np.flatnonzero(np.diff(v) != 0)
        dones.append(float(r.time[changes[-1] + 1]) if changes.size else starts[-1])
    if not driven:
        return driven, None, None
    return driven, min(starts), max(dones)


# -- the shipped sets --------------------------------------------------------------------------
P60 = "part60"
#: Part 60 row 2.c.10, short period dynamics: "±1.5° pitch angle or ±2°/s pitch rate, ±0.10 g
#: acceleration" (14 CFR Part 60 App. A Table A2A); no record window is stated.
SHORT_PERIOD = ManoeuvreTest(
    "2.c.10",
    "short period dynamics",
    {
        "theta": ChannelTolerance(peak=1.5 * DEG, source=f"{P60} 2.c.10", group="pitch"),
        "q": ChannelTolerance(peak=2.0 * DEG, source=f"{P60} 2.c.10", group="pitch"),
        "az": ChannelTolerance(peak=0.10 * G0, source=f"{P60} 2.c.10"),
    },
    frozenset({"phugoid"}),
    "every elevator input; pitch angle or pitch rate, and normal "
    "acceleration; the phugoid by 2.c.9 where the free response holds a period",
)
#: Part 60 row 2.c.1, power change dynamics: "±3 kt airspeed, ±100 ft altitude, ±20 % or ±1.5°
#: pitch angle", recorded "from at least 5 seconds before the power change is initiated to 15
#: seconds after the power change is completed".
POWER_CHANGE = ManoeuvreTest(
    "2.c.1",
    "power change dynamics",
    {
        "u": ChannelTolerance(peak=3.0 * KT, source=f"{P60} 2.c.1", window_rel=(5.0, 15.0)),
        "h": ChannelTolerance(peak=100.0, source=f"{P60} 2.c.1", window_rel=(5.0, 15.0)),
        "theta": ChannelTolerance(
            peak=1.5 * DEG,
            relative=0.20,
            either=True,
            source=f"{P60} 2.c.1",
            window_rel=(5.0, 15.0),
        ),
    },
    frozenset({"phugoid"}),
    "every throttle input; the record window from 5 s before the "
    "power change to 15 s after the throttle input is complete",
)

#: Part 60's lateral-directional rows (Table A2A; the row numbers are not checked against the
#: current text here, so the tests are named by the table): roll response "±10 % or ±2°/s
#: roll rate" and spiral stability "±2° or ±10 % bank" for aileron inputs; Dutch roll
#: "±0.5 s or ±10 % of period, ±10 % of time to ½ amplitude or ±0.02 damping ratio" (the
#: mode tolerances, :data:`DUTCH_ROLL_PERIOD_S`) and small yaw inputs "±0.15°/s or ±20 % of
#: peak rate" for rudder inputs. Each "or" is the less restrictive (``either``; the period:
#: the larger of 0.5 s and 10 %). Numbers as issue 16 states them; not checked against the
#: regulation's current text.
ROLL_RESPONSE = ManoeuvreTest(
    "A2A",
    "roll response and spiral stability",
    {
        "p": ChannelTolerance(
            peak=2.0 * DEG, relative=0.10, either=True, source=f"{P60} A2A roll response"
        ),
        "phi": ChannelTolerance(
            peak=2.0 * DEG, relative=0.10, either=True, source=f"{P60} A2A spiral stability"
        ),
    },
    frozenset({"dutch roll"}),
    "every aileron input; roll rate and bank angle, each the "
    "less restrictive of its two bounds; the Dutch roll where the free response holds a period",
)
DUTCH_ROLL = ManoeuvreTest(
    "A2A",
    "Dutch roll and small yaw inputs",
    {
        "r": ChannelTolerance(
            peak=0.15 * DEG, relative=0.20, either=True, source=f"{P60} A2A small yaw inputs"
        ),
    },
    frozenset({"dutch roll"}),
    "every rudder input; the Dutch roll's period and damping, and yaw rate by the small-input row",
)

#: The Dutch roll's absolute period alternative [s]: "±0.5 s or ±10 % of period".
DUTCH_ROLL_PERIOD_S = {"dutch roll": 0.5}

OWN = "linval (own)"
#: linval's own rules for what Part 60's tests leave unjudged, each with its reason.
LINVAL_OWN: dict[str, dict[str, ChannelTolerance]] = {
    "eta": {
        "alpha": ChannelTolerance(
            peak=1.5 * DEG,
            source=OWN,
            reason=("the short period's heave shows in α = w/V0; 2.c.10's pitch-angle bound"),
        ),
        "gamma": ChannelTolerance(
            peak=1.5 * DEG,
            source=OWN,
            reason=("γ = θ − α: the flight-path change the pitch bound of 2.c.10 implies"),
        ),
        "u": ChannelTolerance(
            peak=3.0 * KT,
            source=OWN,
            reason=("the slow speed change after an elevator input; 2.c.1's airspeed bound"),
        ),
        "h": ChannelTolerance(
            peak=100.0,
            source=OWN,
            reason=("the slow height change after an elevator input; 2.c.1's altitude bound"),
        ),
    },
    "epsilon": {
        "tau": ChannelTolerance(
            step=True,
            steady_rel=0.05,
            rise_rel=0.20,
            source=OWN,
            reason=(
                "the engine model judged on what a lag predicts: its steady gain, and its rise "
                "where the recording resolves one; Part 60 has no thrust row for 2.c.1"
            ),
        ),
        "alpha": ChannelTolerance(
            peak=1.5 * DEG, source=OWN, reason=("α after a power change; 2.c.1's pitch-angle bound")
        ),
        "gamma": ChannelTolerance(
            peak=1.5 * DEG, source=OWN, reason=("γ after a power change; 2.c.1's pitch-angle bound")
        ),
        "q": ChannelTolerance(
            peak=2.0 * DEG,
            source=OWN,
            reason=("pitch rate after a power change; 2.c.10's pitch-rate bound"),
        ),
        "az": ChannelTolerance(
            peak=0.10 * G0,
            source=OWN,
            reason=("normal acceleration after a power change; 2.c.10's bound"),
        ),
    },
}


def _part60() -> ToleranceSet:
    return ToleranceSet(
        name=P60,
        description="14 CFR Part 60 App. A Table A2A as written: 2.c.10 short period for "
        "elevator inputs, 2.c.1 power change dynamics for throttle inputs, 2.c.9 "
        "phugoid where the flight shows it",
        channels=dict(SHORT_PERIOD.channels),
        mode_period_rel=0.10,
        mode_t_half_rel=0.10,
        mode_zeta_abs=0.02,
        mode_period_abs=DUTCH_ROLL_PERIOD_S,
        tests={
            "eta": SHORT_PERIOD,
            "epsilon": POWER_CHANGE,
            "xi": ROLL_RESPONSE,
            "zeta": DUTCH_ROLL,
        },
    )


def _linval() -> ToleranceSet:
    tests = {}
    for inp, base in (("eta", SHORT_PERIOD), ("epsilon", POWER_CHANGE)):
        chans = {**LINVAL_OWN[inp], **base.channels}
        tests[inp] = replace(
            base,
            channels=chans,
            modes=frozenset({"phugoid", "short period"}),
            code=f"{P60} {base.code}",
            title=f"{base.title} plus linval's own rules",
            note=base.note + "; plus linval's own rules for the other "
            "channels, and the short period mode by 2.c.9's bounds",
        )
    tests["xi"], tests["zeta"] = ROLL_RESPONSE, DUTCH_ROLL  # no own lateral rules yet
    return ToleranceSet(
        name="linval",
        description="Part 60's tests plus linval's own rules for the channels they leave "
        "unjudged (thrust, α, γ, ...), each labelled 'linval (own)' with its reason",
        channels=dict(tests["eta"].channels),
        mode_period_rel=0.10,
        mode_t_half_rel=0.10,
        mode_zeta_abs=0.02,
        tests=tests,
        mode_period_abs=DUTCH_ROLL_PERIOD_S,
    )


def _fit(name: str, fit: float, tic: float) -> ToleranceSet:
    chans = (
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
    return ToleranceSet(
        name=name,
        description=f"relative: fit ≥ {fit:g} % and Theil coefficient ≤ {tic:g}",
        channels={c: ChannelTolerance(fit_percent=fit, tic=tic) for c in chans},
    )


#: The tolerance sets shipped with linval, by name. ``part60`` is the default.
TOLERANCE_SETS: dict[str, ToleranceSet] = {
    "part60": _part60(),
    "linval": _linval(),
    "fit90": _fit("fit90", 90.0, 0.05),
    "fit95": _fit("fit95", 95.0, 0.025),
    "fit99": _fit("fit99", 99.0, 0.005),
}
DEFAULT_TOLERANCE = "part60"

_TOL_KEYS = {"peak", "peak_deg", "relative", "fit_percent", "tic", "either"}


def get_tolerance(
    spec: str | ToleranceSet | Mapping[str, Any] | None, *, file: str | None = None
) -> ToleranceSet:
    """Resolve a tolerance set: a shipped name, a ``.toml`` file path, a mapping or a set.

    A TOML file (or mapping) looks like::

        name = "mine"                   # optional
        based_on = "part60"             # optional: start from a shipped set
        [channels.q]
        peak_deg = 1.0                  # or peak = 0.01745 (channel unit), relative = 0.05
        [channels.u]
        fit_percent = 95
        [modes]
        period_rel = 0.10

    Raises
    ------
    ConfigError
        Unknown name (with the closest names), unknown key, non-numeric value.
    """
    if spec is None:
        return TOLERANCE_SETS[DEFAULT_TOLERANCE]
    if isinstance(spec, ToleranceSet):
        return spec
    if isinstance(spec, str):
        if spec in TOLERANCE_SETS:
            return TOLERANCE_SETS[spec]
        path = Path(spec)
        if path.suffix == ".toml":
            if not path.is_file():
                raise ConfigError(spec, None, "tolerance file not found")
            try:
                data = tomllib.loads(path.read_text())
            except tomllib.TOMLDecodeError as exc:
                raise ConfigError(spec, None, f"not valid TOML: {exc}") from None
            return tolerance_from_mapping(data, file=spec, default_name=path.stem)
        raise ConfigError(
            file,
            "tolerance",
            unknown("tolerance set", spec, TOLERANCE_SETS) + "; or give a .toml file",
        )
    return tolerance_from_mapping(spec, file=file)


def tolerance_from_mapping(
    data: Mapping[str, Any], *, file: str | None = None, default_name: str = "custom"
) -> ToleranceSet:
    """Build a :class:`ToleranceSet` from its mapping form (see :func:`get_tolerance`)."""
    allowed = {"name", "based_on", "description", "channels", "modes"}
    for key in data:
        if key not in allowed:
            raise ConfigError(file, key, unknown("tolerance key", key, allowed))
    base = get_tolerance(str(data["based_on"]), file=file) if "based_on" in data else None
    channels = dict(base.channels) if base else {}
    overrides: dict[str, ChannelTolerance] = {}
    for ch, bounds in dict(data.get("channels", {})).items():
        if ch not in QUIET_FLOOR:
            raise ConfigError(file, f"channels.{ch}", unknown("channel", ch, QUIET_FLOOR))
        if not isinstance(bounds, Mapping):
            raise ConfigError(file, f"channels.{ch}", "must be a table of bounds")
        kw: dict[str, Any] = {}
        for key, value in bounds.items():
            if key not in _TOL_KEYS:
                raise ConfigError(file, f"channels.{ch}.{key}", unknown("bound", key, _TOL_KEYS))
            if key == "either":
                if not isinstance(value, bool):
                    raise ConfigError(
                        file, f"channels.{ch}.either", f"must be true or false, got {value!r}"
                    )
                kw["either"] = value
                continue
            if isinstance(value, bool) or not isinstance(value, int | float) or value < 0:
                raise ConfigError(
                    file, f"channels.{ch}.{key}", f"must be a non-negative number, got {value!r}"
                )
            if key == "peak_deg":
                kw["peak"] = float(value) * DEG
            else:
                kw[key] = float(value)
        channels[ch] = ChannelTolerance(**kw)
        overrides[ch] = channels[ch]
    # A channel given in the file is judged by that bound in every test of the base set; where
    # the test judged it already, its record window and "or" pairing stay.
    tests = {
        k: replace(
            t,
            channels={
                **t.channels,
                **{
                    ch: replace(
                        ct, group=t.channels[ch].group, window_rel=t.channels[ch].window_rel
                    )
                    if ch in t.channels
                    else ct
                    for ch, ct in overrides.items()
                },
            },
        )
        for k, t in (base.tests.items() if base else ())
    }
    modes = dict(data.get("modes", {}))
    mode_keys = {"period_rel", "t_half_rel", "zeta_abs"}
    for key in modes:
        if key not in mode_keys:
            raise ConfigError(file, f"modes.{key}", unknown("mode bound", key, mode_keys))

    def pick(k, attr):
        return float(modes[k]) if k in modes else (getattr(base, attr) if base else None)

    return ToleranceSet(
        name=str(data.get("name", default_name)),
        channels=channels,
        description=str(data.get("description", "")),
        mode_period_rel=pick("period_rel", "mode_period_rel"),
        mode_t_half_rel=pick("t_half_rel", "mode_t_half_rel"),
        mode_zeta_abs=pick("zeta_abs", "mode_zeta_abs"),
        tests=tests,
        mode_period_abs=dict(base.mode_period_abs) if base else {},
    )


# -- modes from a response -------------------------------------------------------------------
@dataclass(frozen=True)
class ModeEstimate:
    """An oscillatory mode: the linear eigenvalue next to the one estimated from JSBSim."""

    name: str
    wn_linear: float
    zeta_linear: float
    wn_nonlinear: float
    zeta_nonlinear: float
    period_linear: float
    period_nonlinear: float
    passed: bool | None
    reasons: tuple[str, ...] = ()
    rule: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {k: _jsonable(v) for k, v in self.__dict__.items()}


def estimate_poles(y: np.ndarray, dt: float, order: int) -> np.ndarray:
    """Continuous-time poles of a free response by the matrix-pencil method [1/s].

    ``y`` has shape (nsig, n): several channels of the same free response share its poles,
    which makes the estimate robust. ``order`` is the number of poles sought.
    """
    y = np.atleast_2d(y)
    n = y.shape[1]
    # Pencil parameter: n/3 is the textbook choice, capped because only 2·order + margin
    # columns carry information and the SVD cost grows with the cube of the width.
    L = min(n // 3, max(4 * order, 24))
    if n < 2 * order + 2:
        return np.array([], dtype=complex)
    # Stack the Hankel matrices of every channel (scaled to unit RMS) side by side.
    blocks = []
    for row in y:
        s = np.sqrt(np.mean(row * row))
        if s == 0:
            continue
        r = row / s
        blocks.append(np.lib.stride_tricks.sliding_window_view(r, L + 1))
    if not blocks:
        return np.array([], dtype=complex)
    H = np.vstack(blocks)
    Y0, Y1 = H[:, :-1], H[:, 1:]
    from linval._blas import single_thread

    with single_thread():  # a tall, thin SVD: threads only spin on it (linval._blas)
        U, sv, Vt = np.linalg.svd(Y0, full_matrices=False)
    order = min(order, int(np.sum(sv > sv[0] * 1e-10)))
    if order == 0:
        return np.array([], dtype=complex)
    Ur, Sr, Vr = U[:, :order], sv[:order], Vt[:order].T
    Z = np.diag(1 / Sr) @ Ur.T @ Y1 @ Vr
    z = np.linalg.eigvals(Z)
    z = z[np.abs(z) > 0]
    return np.log(z.astype(complex)) / dt


def estimate_modes(
    reference: Response,
    linear_poles: Sequence[tuple[str, complex]],
    t_start: float,
    tolerance: ToleranceSet,
    channels: Iterable[str] = ("u", "alpha", "q", "theta"),
    judge: Iterable[str] | None = None,
    judged_only: bool = False,
) -> list[ModeEstimate]:
    """Estimate the modes of the free response after ``t_start`` and match them.

    Oscillatory linear poles are judged against the tolerance; real ones (given by a lateral
    case: roll, spiral) are matched to the nearest real estimate and reported only.

    Parameters
    ----------
    reference : Response
        The nonlinear response (perturbations).
    linear_poles : sequence of (name, pole)
        Named oscillatory linear poles (upper half-plane) to look for [1/s].
    t_start : float
        When the input has ended and the response is free [s].

    A mode is only estimated when the free window holds at least one of its periods. With
    ``judged_only``, the modes outside ``judge`` are left out (and nothing is estimated when
    no judged mode remains); those estimated are the same as without.
    """
    mask = reference.time >= t_start
    window = reference.time[mask]
    chans = [c for c in channels if c in reference]
    if window.size < 20 or not chans:
        return []
    span = float(window[-1] - window[0])
    # the pencil's order follows every mode asked for (so that an estimate does not depend on
    # which of them the window can show) ...
    order = min(2 * len(linear_poles) + 4, 12)
    # ... but only the modes the window can show (one period, or one time constant) are
    # matched below, and without any the estimate is not made at all
    linear_poles = [(n, p) for n, p in linear_poles if p.real != 0 or p.imag != 0]
    linear_poles = [
        (n, p)
        for n, p in linear_poles
        if (2 * math.pi / abs(p.imag) if p.imag else 1.0 / abs(p.real)) <= span
    ]
    if judged_only and judge is not None:
        linear_poles = [(n, p) for n, p in linear_poles if n in judge]
    if not linear_poles:
        return []
    # Decimate so the window holds about MODE_SAMPLES samples: the pencil's cost grows fast
    # with n, and 200 samples still resolve a short period over a 20 s window.
    step = max(1, window.size // MODE_SAMPLES)
    y = np.array([reference[c][mask][::step] for c in chans])
    dt = reference.dt * step
    poles = estimate_poles(y, dt, order=order)
    out = []
    for name, p in linear_poles:
        if p.imag == 0:  # a real mode (roll subsidence, spiral): reported, not judged
            est = _real_mode(name, complex(p), poles, span)
            if est is not None:
                out.append(est)
            continue
        wn_l = abs(p)
        zeta_l = -p.real / wn_l if wn_l else math.nan
        period_l = 2 * math.pi / abs(p.imag) if p.imag else math.inf
        if period_l > span or poles.size == 0:
            continue
        cand = poles[poles.imag > 0]
        if cand.size == 0:
            continue
        q = cand[np.argmin(np.abs(cand - p))]
        wn_n = float(abs(q))
        zeta_n = float(-q.real / wn_n)
        period_n = float(2 * math.pi / abs(q.imag))
        passed, why, used = _judge_mode(tolerance, p, q, name)
        rule = _mode_rule(tolerance, name, used)
        if judge is not None and name not in judge:
            by = tolerance.test or tolerance.name
            passed, why, rule = None, (), f"reported, not judged by {by}"
        out.append(
            ModeEstimate(name, wn_l, zeta_l, wn_n, zeta_n, period_l, period_n, passed, why, rule)
        )
    return out


#: A real estimated pole further than this fraction of |λ| from the linear root is not taken
#: as its estimate (the mode was not excited enough to be resolved).
REAL_MODE_MATCH_REL = 0.5


def _real_mode(name: str, p: complex, poles: np.ndarray, span: float) -> ModeEstimate | None:
    """The estimated real pole nearest the linear real pole ``p``, if the window holds one of
    its time constants. ``wn`` is |λ| and ``zeta`` is +1 for a decaying root, −1 for a
    diverging one (so that :func:`linval.report.figures.pole` gives the root back)."""
    if p.real == 0 or 1.0 / abs(p.real) > span or poles.size == 0:
        return None
    real = poles[np.abs(poles.imag) <= 1e-6 * np.abs(poles) + 1e-12].real
    if real.size == 0:
        return None
    q = float(real[np.argmin(np.abs(real - p.real))])
    if abs(q - p.real) > REAL_MODE_MATCH_REL * abs(p.real):
        return None  # nothing near it: a weakly excited mode, not a measurement
    sign = lambda x: 1.0 if x < 0 else -1.0  # noqa: E731
    return ModeEstimate(
        name,
        abs(p.real),
        sign(p.real),
        abs(q),
        sign(q),
        math.inf,
        math.inf,
        None,
        (),
        "reported, not judged (a real mode: Part 60 judges roll and spiral through p and φ)",
    )


def _mode_rule(tol: ToleranceSet, name: str, used: str) -> str:
    """``"part60 2.c.9: period ±10 %, and time to ½ amplitude ±10 % or ζ ±0.02 (ζ used)"``."""
    if tol.mode_period_rel is None:
        return f"not judged: {tol.name} has no mode bounds"
    if tol.name in (P60, "linval") and name == "phugoid":
        src = f"{P60} 2.c.9"
    elif tol.name == "linval":
        src = f"{OWN}, 2.c.9's bounds"
    else:
        src = tol.name
    parts = [f"period ±{100 * tol.mode_period_rel:g} %"]
    if name in tol.mode_period_abs:
        parts = [
            f"period ±{tol.mode_period_abs[name]:g} s or ±{100 * tol.mode_period_rel:g} "
            "%, the larger"
        ]
    alts = []
    if tol.mode_t_half_rel is not None:
        alts.append(f"time to half amplitude ±{100 * tol.mode_t_half_rel:g} %")
    if tol.mode_zeta_abs is not None:
        alts.append(f"damping ratio ±{tol.mode_zeta_abs:g}")
    if alts:
        parts.append(" or ".join(alts))
    return f"{src}: " + ", and ".join(parts) + (f" ({used})" if used else "")


def _judge_mode(
    tol: ToleranceSet, p: complex, q: complex, name: str = ""
) -> tuple[bool | None, tuple[str, ...], str]:
    """The verdict on one estimated mode, why not, and which damping alternative held."""
    if tol.mode_period_rel is None:
        return None, (), ""
    why = []
    per_l, per_n = 2 * math.pi / abs(p.imag), 2 * math.pi / abs(q.imag)
    allowed = tol.mode_period_rel * per_l
    bound = f"±{100 * tol.mode_period_rel:g} %"
    if name in tol.mode_period_abs and tol.mode_period_abs[name] > allowed:
        allowed = tol.mode_period_abs[name]  # the less restrictive alternative
        bound = f"±{allowed:g} s, the larger of ±{allowed:g} s and {bound}"
    if abs(per_n - per_l) > allowed:
        why.append(f"period {per_n:.2f} s vs linear {per_l:.2f} s ({bound})")
    ok_half = ok_zeta = False
    if tol.mode_t_half_rel is not None and p.real != 0 and q.real != 0:
        th_l, th_n = math.log(2) / abs(p.real), math.log(2) / abs(q.real)
        ok_half = abs(th_n - th_l) <= tol.mode_t_half_rel * th_l and (p.real < 0) == (q.real < 0)
    if tol.mode_zeta_abs is not None:
        ok_zeta = abs(-q.real / abs(q) + p.real / abs(p)) <= tol.mode_zeta_abs
    if not (ok_half or ok_zeta):
        why.append(
            f"damping ζ {-q.real / abs(q):.3f} vs linear {-p.real / abs(p):.3f}: "
            "neither its time to half amplitude nor its damping ratio holds"
        )
    used = (
        "time to half amplitude holds"
        if ok_half
        else "the damping-ratio alternative was used"
        if ok_zeta
        else ""
    )
    return (not why), tuple(why), used


# -- the comparison ----------------------------------------------------------------------------
@dataclass(frozen=True)
class ChannelResult:
    """One channel's verdict with its reasons: the rule applied, measured, allowed, why.

    Parameters
    ----------
    metrics : ChannelMetrics
        Whole-record metrics.
    tolerance : ChannelTolerance or None
        The bound applied (``None``: not judged).
    passed : bool or None
        ``None``: not judged.
    reasons : tuple of str
        Why it failed, or for an alternative, why it passes although its own bound does not
        hold (in words).
    rule : str
        The rule applied in words (``"part60 2.c.10: pitch rate ±2 deg/s"``), or why the
        channel is not judged.
    measured, allowed : float or None
        The measured figure and the allowed one [channel unit] (peak error, steady change).
    measured_text, allowed_text : str
        The same in words.
    margin : float or None
        Measured over allowed as the verdict used it (≤ 1 passes); for alternatives the best
        of the group.
    details : mapping
        Rule-specific figures (thrust steps: steady changes, rise times, rates).
    """

    metrics: ChannelMetrics
    tolerance: ChannelTolerance | None
    passed: bool | None  # None: not judged (no tolerance for this channel)
    reasons: tuple[str, ...] = ()
    rule: str = ""
    measured: float | None = None
    allowed: float | None = None
    measured_text: str = ""
    allowed_text: str = ""
    margin: float | None = None
    details: Mapping[str, Any] = field(default_factory=dict)

    @property
    def name(self) -> str:
        return self.metrics.name

    @property
    def reason(self) -> str:
        """The reasons in one line ('' when it passes on its own bound)."""
        return "; ".join(self.reasons)

    def to_dict(self) -> dict[str, Any]:
        d = self.metrics.to_dict()
        d["tolerance"] = self.tolerance.describe(self.metrics.unit) if self.tolerance else None
        d["pass"] = self.passed
        d["reasons"] = list(self.reasons)
        d.update(
            rule=self.rule,
            measured=_jsonable(self.measured),
            allowed=_jsonable(self.allowed),
            measured_text=self.measured_text,
            allowed_text=self.allowed_text,
            margin=_jsonable(self.margin),
            reason=self.reason or None,
        )
        if self.details:
            d["step"] = dict(self.details)
        return d

    def summary_fields(self) -> dict[str, Any]:
        """The verdict's scalars and words for a campaign store row (``<ch>.rule``, ...)."""
        n = self.name
        return {
            f"{n}.pass": self.passed,
            f"{n}.margin": _jsonable(self.margin),
            f"{n}.rule": self.rule,
            f"{n}.measured": self.measured_text or None,
            f"{n}.allowed": self.allowed_text or None,
            f"{n}.reason": self.reason or None,
            f"{n}.allowed_value": _jsonable(self.allowed)
            if self.tolerance is not None and not self.tolerance.step
            else None,
        }


@dataclass(frozen=True, eq=False)
class Comparison:
    """The verdict of one nonlinear-versus-linear comparison."""

    reference: Response
    prediction: Response
    channels: tuple[ChannelResult, ...]
    tolerance: ToleranceSet
    modes: tuple[ModeEstimate, ...] = ()
    meta: Mapping[str, Any] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        """True when every judged channel and every judged mode passes."""
        return all(c.passed is not False for c in self.channels) and all(
            m.passed is not False for m in self.modes
        )

    @property
    def verdict(self) -> str:
        """``"pass"``, ``"fail"`` or ``"not judged"`` (no channel and no mode judged)."""
        judged = [c.passed for c in self.channels if c.passed is not None] + [
            m.passed for m in self.modes if m.passed is not None
        ]
        if not judged:
            return "not judged"
        return "pass" if all(judged) else "fail"

    @property
    def test(self) -> str:
        """The test that applied, in words (``"part60 2.c.1 power change dynamics"``)."""
        return self.tolerance.test or self.tolerance.name

    def channel(self, name: str) -> ChannelResult:
        for c in self.channels:
            if c.name == name:
                return c
        raise KeyError(unknown("channel", name, [c.name for c in self.channels]))

    def failures(self) -> list[ChannelResult]:
        return [c for c in self.channels if c.passed is False]

    def table(self) -> str:
        """A per-channel table readable without a plot."""
        return format_table(self)


def compare(
    reference: Response,
    prediction: Response,
    *,
    channels: Iterable[str] | None = None,
    tolerance: str | ToleranceSet | Mapping[str, Any] | None = None,
    linear_poles: Sequence[tuple[str, complex]] = (),
    free_from: float | None = None,
    judge_modes: Iterable[str] | None = None,
    meta: Mapping[str, Any] | None = None,
    mode_channels: Iterable[str] | None = None,
    report_modes: bool = True,
) -> Comparison:
    """Compare a reference (nonlinear) response with a prediction (linear) channel by channel.

    Parameters
    ----------
    reference, prediction : Response
        Perturbations from the trim on the same time grid.
    channels : iterable of str, optional
        Channels to compare (default: every channel both have, inputs excluded).
    tolerance : str, ToleranceSet or mapping, optional
        Tolerance set (default ``part60``). A set not yet resolved for the manoeuvre
        (:func:`resolve_tolerance`) is resolved from the inputs the reference records
        (``eta``, ``epsilon``); without any, its ``channels`` apply as they are.
    linear_poles : sequence of (name, complex)
        Oscillatory linear poles to look for in the reference's free response.
    free_from : float, optional
        Time after which the input has ended [s]; enables mode estimation.
    judge_modes : iterable of str, optional
        Names of the modes whose estimates are judged (default all); the others are reported
        only — a mode the input hardly excites gives an estimate not worth a verdict. A set's
        test narrows them further to the modes it judges.
    mode_channels : iterable of str, optional
        Channels whose free response the mode estimate reads (default the longitudinal
        ``u, alpha, q, theta``; the lateral axis passes ``beta, p, r, phi``).
    report_modes : bool
        Also estimate the modes that are reported but not judged (default). Without, only
        the judged modes are estimated, and nothing when none is (a campaign case: its
        record keeps the verdict, and the report estimates every mode from the stored
        histories; the estimate is 4 % of an A4 case).
    """
    if reference.n != prediction.n or not within(reference.time, prediction.time, 1e-9):
        raise LinvalError(
            "the two responses are not on the same time grid "
            f"({reference.n} and {prediction.n} samples)"
        )
    tol = get_tolerance(tolerance)
    if not tol.resolved:
        driven, t_on, t_done = input_timing(reference)
        if driven:
            tol = resolve_tolerance(tol, driven, t_on, t_done)
    if channels is None:
        channels = [
            n
            for n in reference.names
            if n in prediction.names and n not in ("eta", "epsilon", "xi", "zeta")
        ]
    results = []
    channels = list(channels)
    units = [reference.unit(name) for name in channels]
    metrics = channels_metrics(
        channels,
        units,
        reference.time,
        np.array([reference[n] for n in channels]).reshape(len(channels), reference.n),
        np.array([prediction[n] for n in channels]).reshape(len(channels), reference.n),
    )
    for name, unit, m in zip(channels, units, metrics, strict=True):
        y, yhat = reference[name], prediction[name]
        ct = tol.channels.get(name)
        if ct is None:
            results.append(ChannelResult(m, None, None, rule=_not_judged(tol, name)))
            continue
        j = ct.judge(reference.time, y, yhat, m)
        if j.passed is None:  # the rule does not apply to this flight; its reason says why
            results.append(ChannelResult(m, None, None, rule=f"not judged: {j.measured_text}"))
            continue
        results.append(
            ChannelResult(
                m,
                ct,
                j.passed,
                j.reasons,
                ct.rule_text(name, unit, tol.name),
                j.measured,
                j.allowed,
                j.measured_text,
                j.allowed_text,
                j.margin,
                j.details,
            )
        )
    results = _alternatives(results, tol)
    modes: list[ModeEstimate] = []
    if free_from is not None and linear_poles:
        judge = None if judge_modes is None else set(judge_modes)
        if tol.judged_modes is not None:
            judge = set(tol.judged_modes) if judge is None else judge & set(tol.judged_modes)
        modes = estimate_modes(
            reference,
            linear_poles,
            free_from,
            tol,
            judge=judge,
            judged_only=not report_modes,
            **({"channels": mode_channels} if mode_channels else {}),
        )
    return Comparison(reference, prediction, tuple(results), tol, tuple(modes), dict(meta or {}))


def _not_judged(tol: ToleranceSet, name: str) -> str:
    what = QUANTITY.get(name, name)
    if tol.test:
        return f"not judged: {tol.test} does not judge {what}"
    return f"not judged: {tol.name} has no bound on {what}"


def _alternatives(results: list[ChannelResult], tol: ToleranceSet) -> list[ChannelResult]:
    """Apply "A or B" rules: a group passes when one member does, and says which was used."""
    groups: dict[str, list[int]] = {}
    for i, r in enumerate(results):
        if r.tolerance is not None and r.tolerance.group:
            groups.setdefault(r.tolerance.group, []).append(i)
    out = list(results)
    for idx in groups.values():
        if len(idx) < 2:
            continue
        members = [results[i] for i in idx]
        names = " or ".join(QUANTITY.get(r.name, r.name) for r in members)
        margins = [r.margin for r in members if r.margin is not None]
        best = min(margins) if margins else None
        winners = [r for r in members if r.passed]
        if len(winners) == len(members):  # each holds on its own: no alternative needed
            for i, r in zip(idx, members, strict=True):
                out[i] = replace(r, margin=best)
            continue
        for i, r in zip(idx, members, strict=True):
            others = [w for w in members if w is not r]
            if winners:
                used = winners[0] if r not in winners else r
                if r.passed:
                    rule = r.rule + (" — the alternative used" if r is used else "")
                    out[i] = replace(r, rule=rule, margin=best)
                else:
                    word = QUANTITY.get(used.name, used.name)
                    why = (
                        f"{r.reason}; but {r.tolerance.source or tol.name} accepts {names}: "
                        f"{used.rule.split(': ', 1)[-1].replace(' — the alternative used', '')}"
                        f" holds, so the {word} alternative was used"
                    )
                    out[i] = replace(
                        r, passed=True, reasons=(why,), margin=best, rule=r.rule + f" (or {word})"
                    )
            else:
                why = r.reasons + tuple(
                    f"nor does the alternative, {QUANTITY.get(o.name, o.name)}" for o in others[:1]
                )
                out[i] = replace(r, reasons=why, margin=best)
    return out


# -- presentation ------------------------------------------------------------------------------
#: Display units: internal unit -> (display unit, factor).
DISPLAY = {"rad": ("deg", 1 / DEG), "rad/s": ("deg/s", 1 / DEG)}


def _fmt_value(v: float, unit: str) -> str:
    du, k = DISPLAY.get(unit, (unit, 1.0))
    return f"{v * k:.4g} {du}"


def format_table(c: Comparison) -> str:
    """The test applied; channel | verdict | measured | allowed (as the rule judged them) | peak
    error | at t | rms | fit % | TIC (whole record); then every rule and reason in words."""
    rows = [
        (
            "channel",
            "verdict",
            "measured",
            "allowed",
            "peak error",
            "at t [s]",
            "rms error",
            "fit %",
            "TIC",
        )
    ]
    for r in c.channels:
        m = r.metrics
        rows.append(
            (
                m.name,
                (
                    "pass (alternative)"
                    if r.passed and r.reasons
                    else {True: "pass", False: "FAIL", None: "not judged"}[r.passed]
                ),
                (_fmt_value(r.measured, m.unit) if r.measured is not None else "-"),
                (f"±{_fmt_value(r.allowed, m.unit)}" if r.allowed is not None else "-"),
                _fmt_value(m.peak_error, m.unit),
                f"{m.t_peak_error:.2f}",
                _fmt_value(m.rms_error, m.unit),
                "-" if math.isnan(m.fit_percent) else f"{m.fit_percent:.1f}",
                "-" if math.isnan(m.tic) else f"{m.tic:.3f}",
            )
        )
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    lines = [f"test: {c.test} — verdict: {c.verdict}"]
    lines += [
        "  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)).rstrip()
        for row in rows
    ]
    lines.insert(2, "  ".join("-" * w for w in widths))
    lines.append("rules and reasons:")
    unjudged = [r.name for r in c.channels if r.tolerance is None]
    for r in c.channels:
        if r.tolerance is None:
            continue
        lines.append(f"  {r.name}: {r.rule}")
        if r.tolerance is not None and r.tolerance.reason:
            lines.append(f"      why this rule: {r.tolerance.reason}")
        if r.measured_text:
            lines.append(f"      measured: {r.measured_text}")
        for why in r.reasons:
            lines.append(f"      {'FAIL' if r.passed is False else 'note'}: {why}")
    if unjudged:
        by = c.tolerance.test or c.tolerance.name
        lines.append(f"  not judged by {by}: {', '.join(unjudged)}")
    for mo in c.modes:
        lines.append(
            f"mode {mo.name}: linear ωn {mo.wn_linear:.4f} rad/s ζ {mo.zeta_linear:.4f}"
            f" | JSBSim ωn {mo.wn_nonlinear:.4f} rad/s ζ {mo.zeta_nonlinear:.4f}"
            + (
                " (reported, not judged)"
                if mo.passed is None
                else (" pass" if mo.passed else " FAIL: " + "; ".join(mo.reasons))
            )
        )
        if mo.passed is not None and mo.rule:
            lines.append(f"  rule: {mo.rule}")
    return "\n".join(lines)


def describe_engine(
    k_tau: float,
    T_tau: float,
    dt: float | None,
    fit_percent: float | None,
    step: float | None = None,
    max_rate: float | None = None,
) -> str:
    """The engine model in words; a lag faster than one frame is called a static gain.

    Parameters
    ----------
    k_tau : float
        Steady thrust per unit throttle [lbf].
    T_tau : float
        Fitted first-order time constant [s].
    dt : float or None
        The step the fit was made at [s] (``None``: unknown, printed as fitted).
    fit_percent : float or None
        First-order fit [%], only meaningful when the lag is resolved.
    step : float, optional
        Throttle step of the fit [normalised].
    max_rate : float, optional
        Largest thrust rate seen in the fit [lbf/s].
    """
    at = f" at a {step:g} throttle step" if step else ""
    if dt and T_tau < dt:
        text = (
            f"k_tau {k_tau:.5g} lbf per unit throttle, static gain — lag not resolved at "
            f"dt = {dt:.4g} s (the fit{at} completes within one frame)"
        )
    else:
        fit = f", first-order fit {fit_percent:.1f} %" if fit_percent is not None else ""
        text = f"k_tau {k_tau:.5g} lbf, T_tau {T_tau:.4g} s ({fit.lstrip(', ')}{at})".replace(
            "( ", "("
        ).replace("()", "")
    if max_rate:
        text += f"; largest thrust rate seen {_fmt_rate(max_rate, 'lbf')}"
    return text


def manoeuvre_timing(manoeuvre) -> tuple[float | None, float | None]:
    """When a manoeuvre's first input leaves zero and when its last is complete [s].

    ``(None, None)`` for no manoeuvre or no input. The start is the signals' ``start`` where
    they have one, else found on a 1 ms grid; the end is the latest signal ``end``.
    """
    if manoeuvre is None or not manoeuvre.inputs:
        return None, None
    sigs = list(manoeuvre.inputs.values())
    starts = [getattr(s, "start", None) for s in sigs]
    if all(isinstance(t, int | float) for t in starts):
        t_on = float(min(starts))
    else:
        t = np.arange(0.0, manoeuvre.duration, 1e-3)
        moving = [t[np.flatnonzero(v != 0)[0]] for v in manoeuvre.sample(t).values() if np.any(v)]
        t_on = float(min(moving)) if moving else None
    return t_on, float(max(s.end for s in sigs))


def engine_facts(engine, comparison: Comparison | None = None) -> dict[str, Any]:
    """The ``engine`` object of ``validate --json``: the model, whether its lag is resolved,
    and, after a throttle step, JSBSim's thrust ramp in that flight.

    ``engine`` has ``k_tau`` [lbf], ``T_tau`` [s] and optionally ``dt`` [s], ``fit_percent``,
    ``step`` (:class:`linval.nonlinear.engine.EngineFit`). ``flight_ramp`` is read off the
    thrust response, not identified: the mean 10-90 % rate [lbf/s], its direction, and the
    throttle step whose thrust change that rate covers within one frame ``dt``
    (rate · dt / k_tau) — steps below it look like a static gain. ``None`` when the flight
    has no resolved thrust rise.
    """
    dt = float(getattr(engine, "dt", 0.0) or 0.0) or None
    fit, step = getattr(engine, "fit_percent", None), getattr(engine, "step", None)
    d = {
        "k_tau": engine.k_tau,
        "T_tau": engine.T_tau,
        "dt": dt,
        "lag_resolved": bool(dt is None or engine.T_tau >= dt),
        "fit_percent": fit,
        "step": step,
        "description": describe_engine(engine.k_tau, engine.T_tau, dt, fit, step),
        "flight_ramp": None,
    }
    if hasattr(engine, "describe") and hasattr(engine, "to_dict"):
        # an EngineModel (linval.nonlinear.engine): its model, states, spool rate limits,
        # T_tau(a), propeller-speed matrices, rise time; the keys above keep their meaning
        d = {**engine.to_dict(), **d}
        if getattr(engine, "propeller", None) is not None:  # not a lag: say what it is
            d["description"] = engine.describe()
    tau = None
    if comparison is not None and any(c.name == "tau" for c in comparison.channels):
        tau = comparison.channel("tau")
    det = dict(tau.details) if tau is not None else {}
    rate = det.get("rate_reference")
    if det.get("rise_resolved_reference") and rate and math.isfinite(rate) and engine.k_tau:
        one = abs(rate) * dt / abs(engine.k_tau) if dt else None
        way = "up" if rate > 0 else "down"
        d["flight_ramp"] = {"rate_lbf_s": abs(rate), "direction": way, "one_frame_step": one}
        d["description"] += (
            f"; in this flight JSBSim's thrust ramps {way} at "
            f"{abs(rate) / 1000:.3g} klbf/s (10-90 % mean)"
            + (f": a throttle step below {one:.2g} completes within one frame" if one else "")
        )
    return d


def _jsonable(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, np.floating | np.integer):
        return _jsonable(v.item())
    return v
