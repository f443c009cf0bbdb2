"""Where the nonlinear-minus-linear error comes from: nonlinearity, model error, integration.

Write JSBSim's response to an input of amplitude ``a``, flown at time step ``dt``, as

    y(a, dt) = a y₁ + a² y₂ + a³ y₃ + … + a c₁ dt + …

and the linear prediction as ``a ŷ₁``. The error ``e = y − a ŷ₁`` then has three parts, each
measurable from a handful of flights:

* **integration** ``a c₁ dt``: JSBSim's own discretisation error, first order in dt (the odd
  mismatch halves when dt halves: A4 q 1.17 / 0.58 / 0.29 % at 1/240, 1/480, 1/960 s). One
  flight at ``dt/2`` gives it by Richardson extrapolation: ``2 (e(a, dt) − e(a, dt/2))``.
  Both errors are taken against the linear model flown on the same step, so the one-frame
  command delay, which vanishes with dt on both sides, is part of it too.
* **model** ``a (y₁ − ŷ₁)``: the linear model's own disagreement with JSBSim's tangent —
  a wrong or missing derivative, a wrong engine model, a wrong unit. It is odd in ``a`` and
  linear; the odd part ``(e(a) − e(−a))/2`` holds it, the integration error and the cubic term
  ``a³ y₃``, and a second amplitude separates the last two (``odd/a = (y₁ − ŷ₁) + a² y₃``).
* **nonlinear**: the even part ``(y(a) + y(−a))/2`` plus the cubic term — what small-
  perturbation theory neglects, and the only part whose growth defines a validity limit.

The three parts add up to the total error signal. ``Validator.validate(..., decompose=True)``
(:func:`linval.validation.diagnosis.decompose_case`) flies ``±a``, ``±a/2`` and ``+a`` at
``dt/2`` (five flights and one extra baseline at ``dt/2``), and where a model part is a
candidate ``±a/4`` and ``+a`` at ``dt/4`` to decide it; what decides each diagnosis is
:mod:`linval.validation.evidence`. A sweep uses its two smallest grid amplitudes instead of
``a/2`` and ``a`` (:func:`error_model`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from linval.errors import ConfigError

#: A channel whose model part exceeds this fraction of its linear response's peak is a
#: candidate for "model": the evidence then decides (:mod:`linval.validation.evidence`:
#: linear in the amplitude, converged in dt) (linval's threshold, overridable).
MODEL_ERROR_FRACTION = 0.03
#: A channel whose nonlinear part exceeds this fraction of its linear response's peak is
#: diagnosed "nonlinear" (or "breakpoint", by its order) even while it meets its tolerance
#: (linval's threshold): the linear model describes less than nine tenths of what it does.
NONLINEAR_FRACTION = 0.10
#: The parts, in the order they are reported.
PARTS = ("nonlinear", "model", "integration")


@dataclass(frozen=True)
class ErrorModel:
    """The error's parts per unit amplitude, as time signals on the recording grid.

    ``k_model[ch]`` and ``k_integration[ch]`` are the model and integration errors divided by
    the amplitude (they are linear in it), ``k_cubic[ch]`` the cubic term divided by a³.
    Amplitudes are in the input's unit (rad or throttle fraction).
    """

    k_model: Mapping[str, np.ndarray]
    k_integration: Mapping[str, np.ndarray]
    k_cubic: Mapping[str, np.ndarray]
    amplitudes: tuple[float, float]
    reference_amplitude: float

    def linear_part(self, ch: str, a: float) -> np.ndarray:
        """Model plus integration error at signed amplitude ``a`` [channel unit]."""
        return a * (self.k_model[ch] + self.k_integration[ch])


@dataclass(frozen=True)
class ChannelParts:
    """One channel's error parts at one amplitude, what they say, and why.

    The parts are sized on what the channel's rule judges (its record window, or a thrust
    step's steady change); ``whole`` holds the same over the whole record.
    """

    name: str
    unit: str
    nonlinear: float
    model: float
    integration: float
    linear_peak: float
    diagnosis: str
    evidence: str = ""
    measured: Any = None  # linval.validation.evidence.Evidence over the judged window
    whole: ChannelParts | None = None  # the same over the whole record
    departure: Any = None  # linval.validation.evidence.Departure, for "unstable"

    def percent(self, part: str) -> float:
        """A part as a percentage of the linear response's peak (NaN if it has none)."""
        v = getattr(self, part)
        return 100.0 * v / self.linear_peak if self.linear_peak > 0 else math.nan

    def line(self) -> str:
        """``q: holds — nonlinear 0.8 % of peak, model 0.1 %, integration 1.1 %``, then the
        evidence when it says more than the parts."""
        if self.diagnosis == "not excited":
            return f"{self.name}: not excited — the input hardly moves it"
        if not math.isfinite(self.linear_peak):  # not decomposed: the evidence alone
            return f"{self.name}: {self.diagnosis} — {self.evidence}"
        n, m, i = (self.percent(p) for p in PARTS)
        head = (
            f"{self.name}: {self.diagnosis} — nonlinear {n:.2g} % of peak, "
            f"model {m:.2g} %, integration {i:.2g} %"
        )
        extra = self.evidence.split(" of peak", 1)[-1].lstrip(":; ") if self.evidence else ""
        return f"{head}; {extra}" if extra else head

    def to_dict(self) -> dict[str, Any]:
        d = {
            "error_parts": {p: float(getattr(self, p)) for p in PARTS},
            "error_parts_percent": {p: _none(self.percent(p)) for p in PARTS},
            "diagnosis": self.diagnosis,
            "evidence": self.evidence,
        }
        if self.measured is not None:
            d["evidence_measured"] = self.measured.to_dict()
        if self.departure is not None:
            d["departure"] = self.departure.to_dict()
        if self.whole is not None:
            w = self.whole
            d["error_parts_percent_whole"] = {p: _none(w.percent(p)) for p in PARTS}
            d["diagnosis_whole"] = w.diagnosis
            d["evidence_whole"] = w.evidence
        return d


@dataclass(frozen=True)
class Decomposition:
    """The error of one case split into its parts, per channel, with a diagnosis."""

    amplitude: float
    channels: tuple[ChannelParts, ...]
    diagnosis: str
    flights: int
    model_threshold: float = MODEL_ERROR_FRACTION
    meta: Mapping[str, Any] = field(default_factory=dict)
    #: Per channel, the time signals of the parts (``nonlinear``, ``model``,
    #: ``integration``) on the recording grid ``time`` [channel unit; s], for figures.
    signals: Mapping[str, Mapping[str, np.ndarray]] = field(default_factory=dict, repr=False)
    time: np.ndarray | None = field(default=None, repr=False)
    #: The case's diagnosis over the whole record (the judged window's is ``diagnosis``).
    diagnosis_whole: str | None = None
    #: What was flown: "−a, ±a/2; +a at dt/2" and, where a model part was a candidate,
    #: "±a/4; +a at dt/4".
    flown: str = "−a, ±a/2; +a at dt/2"

    def channel(self, name: str) -> ChannelParts:
        for c in self.channels:
            if c.name == name:
                return c
        raise KeyError(name)

    def text(self) -> str:
        whole = (
            f"; over the whole record: {self.diagnosis_whole}"
            if self.diagnosis_whole and self.diagnosis_whole != self.diagnosis
            else ""
        )
        lines = [
            f"error decomposition ({self.flights} more flights: {self.flown}; "
            f"model threshold {100 * self.model_threshold:g} % of peak, linval's): "
            f"{self.diagnosis}{whole}"
        ]
        if self.meta.get("note"):
            lines.append(f"  {self.meta['note']}")
        for c in self.channels:
            lines.append(f"  {c.line()}")
            w = c.whole
            if w is not None and w.diagnosis != c.diagnosis:
                lines.append(f"    over the whole record: {w.line().split(': ', 1)[1]}")
        return "\n".join(lines)


def check_threshold(value: float | None) -> float:
    """The model-error threshold as a fraction [-]: in (0, 1)."""
    if value is None:
        return MODEL_ERROR_FRACTION
    v = float(value)
    if not 0.0 < v < 1.0:
        raise ConfigError(
            None,
            "model_threshold",
            f"must be a fraction between 0 and 1 (3 % is 0.03), got {value!r}",
        )
    return v


def error_model(
    low: tuple[float, Any, Any],
    high: tuple[float, Any, Any] | None,
    refined: tuple[float, Any, Any],
    channels: Sequence[str],
) -> ErrorModel:
    """Fit the model, integration and cubic error terms from five flights (or three).

    Parameters
    ----------
    low, high : (a, (reference, prediction) at +a, (reference, prediction) at −a)
        Two amplitude magnitudes ``a_low < a_high`` flown at both signs at the step dt; each
        flight a pair of :class:`~linval.response.Response` (JSBSim, linear). Without
        ``high`` the cubic term is taken as nil: right where ``a_low`` is small enough that
        ``a² y₃`` is negligible against ``y₁ − ŷ₁`` (a sweep's smallest amplitude, 0.02°).
    refined : (a, reference, prediction)
        ``+a`` flown at ``dt/2`` (recorded on the same grid) with the linear model on that step;
        ``a`` must be one of the two amplitudes.
    """
    (a1, p1, m1), (ar, ref2, pred2) = low, refined
    a2, p2, m2 = high if high is not None else (None, None, None)
    if not (0 < a1 and (a2 is None or a1 < a2)):
        raise ValueError(f"need 0 < a_low < a_high, got {a1}, {a2}")
    k_m, k_i, k_c = {}, {}, {}
    for ch in channels:
        o1 = (_err(p1, ch) - _err(m1, ch)) / 2
        # integration error per unit amplitude: Richardson on the error at dt and dt/2
        same = p1 if ar == a1 else p2
        ki = 2.0 * (_err(same, ch) - (ref2[ch] - pred2[ch])) / ar
        r1 = o1 / a1 - ki  # (y₁ − ŷ₁) + a² y₃
        if a2 is None:
            kc = np.zeros_like(r1)
        else:
            r2 = (_err(p2, ch) - _err(m2, ch)) / 2 / a2 - ki
            kc = (r2 - r1) / (a2 * a2 - a1 * a1)
        k_m[ch], k_i[ch], k_c[ch] = r1 - a1 * a1 * kc, ki, kc
    return ErrorModel(k_m, k_i, k_c, (a1, a2 if a2 is not None else a1), ar)


def _err(pair, ch: str) -> np.ndarray:
    return pair[0][ch] - pair[1][ch]


def _none(x: float) -> float | None:
    return None if not math.isfinite(x) else float(x)


__all__ = [
    "MODEL_ERROR_FRACTION",
    "NONLINEAR_FRACTION",
    "PARTS",
    "ChannelParts",
    "Decomposition",
    "ErrorModel",
    "check_threshold",
    "error_model",
]
