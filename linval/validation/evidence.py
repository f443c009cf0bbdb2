"""What each cause of the error looks like, measured, and the diagnosis it supports.

The error ``e = y − ŷ`` of a channel (JSBSim minus the linear model) has several possible
causes, and each has a signature that *defines* it. A channel is given a cause only when that
signature is measured — never by elimination:

* **model** — the linear model's own disagreement with JSBSim's tangent (a wrong derivative,
  engine model or unit). It is odd and *linear* in the amplitude ``a``: per unit amplitude it
  is the same at every amplitude flown (``a/4, a/2, a`` agree within
  :data:`LINEARITY_RTOL`), and it survives the integration check: extrapolating JSBSim's
  integration error from ``dt/2, dt/4`` instead of ``dt, dt/2`` leaves it where it was.
* **integration** — JSBSim's own discretisation error, which Richardson's extrapolation
  removes when it is first order in ``dt`` (successive differences ``e(dt) − e(dt/2)`` and
  ``e(dt/2) − e(dt/4)`` in the ratio 2). A "model part" that shrinks when the extrapolation
  uses finer steps is integration error that is not yet first order at ``dt`` (a stiff root
  with ``λ·dt`` far from 0): JSBSim's, not the model's.
* **breakpoint** — a kink at the trim (a table breakpoint, a saturation): the even part grows
  like ``|a|`` (order below :data:`FIRST_ORDER_EVEN`, where a smooth aircraft gives 2), or the
  linearisation's forward and backward differences disagree on the channel's axis. There is
  no tangent model there; a trim off the breakpoint has one.
* **unstable** — the linear model has a root with positive real part that the input excites:
  both responses depart, and the comparison that means something is the one up to the
  departure (:data:`DEPARTURE_DOUBLINGS` times to double after the input).
* **nonlinear** — what small-perturbation theory neglects: the even part (order 2 where the
  aircraft is smooth) and the higher odd terms (a model part per unit amplitude that grows
  with ``a`` is one).
* **not excited**, **holds** — the input hardly moves the channel; every part is small.

The thresholds are linval's (none is from a standard); every one is named in the words a
diagnosis carries.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: The model part per unit amplitude at successive amplitudes (or fitted from two amplitude
#: pairs) agrees when each difference is within this fraction of the largest (linval's): then
#: it is linear in ``a``.
LINEARITY_RTOL = 0.10
#: The model part is converged in dt when extrapolating from ``dt/2, dt/4`` moves it by less
#: than this fraction (linval's).
CONVERGENCE_RTOL = 0.25
#: Successive differences of the error at dt, dt/2, dt/4 in a ratio inside this band are
#: first order (Richardson with p = 1 applies; 2 exactly when it does) (linval's).
FIRST_ORDER_RATIO = (1.5, 2.67)
#: An even part growing with an order below this is first order in ``a`` (a kink): midway
#: (geometrically) between 1 (kink) and 2 (smooth) (linval's).
FIRST_ORDER_EVEN = 1.5
#: The per-unit model part's variation with the amplitude is smooth (a cubic or higher
#: term) when its successive changes grow at least like a^1.5 (2 for a cubic term, 1 for a
#: kink's |a|, −1 for an error that does not grow at all) (linval's).
SMOOTH_ORDER = 1.5
#: An even part below this fraction of the linear peak is too small to say anything by its
#: order (linval's).
EVEN_FLOOR = 0.005
#: An unstable root is compared up to this many times to double after the input ends.
DEPARTURE_DOUBLINGS = 3.0
#: Roots with a real part above this [1/s] are unstable (a neutral θ or h root is ~1e-15).
UNSTABLE_REAL = 1e-6
#: A root excites a channel when its residue there exceeds this fraction of the largest.
RESIDUE_FLOOR = 1e-3

#: Every diagnosis, from the most to the least serious; a case takes the first its judged
#: channels have. "model" first: it is the one that says the linear model is wrong.
DIAGNOSES = (
    "model",
    "breakpoint",
    "integration",
    "unstable",
    "nonlinear",
    "holds",
    "not excited",
)


@dataclass(frozen=True)
class Departure:
    """An excited unstable root of the linear model, and how JSBSim follows it."""

    root: complex
    time_to_double: float  # [s]
    until: float  # end of the compared window [s]
    error_percent: float  # peak error over the window, % of the linear peak there
    predicts: bool

    def words(self) -> str:
        r = self.root
        root = f"+{r.real:.3g} 1/s" if abs(r.imag) < 1e-9 else f"{r.real:+.3g} ± {abs(r.imag):.3g}j"
        head = (
            f"the linear model has an unstable root {root} (doubles in "
            f"{self.time_to_double:.3g} s) that the input excites; up to "
            f"{DEPARTURE_DOUBLINGS:g} doublings after the input (t ≤ {self.until:.3g} s)"
        )
        if self.predicts:
            return (
                f"{head} JSBSim follows it within {self.error_percent:.2g} % of its peak: "
                "the linear model predicts the departure"
            )
        return (
            f"{head} JSBSim departs from it by {self.error_percent:.2g} % of its peak: the "
            "linear model does not predict the departure"
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "root": [float(self.root.real), float(self.root.imag)],
            "time_to_double_s": float(self.time_to_double),
            "until_s": float(self.until),
            "error_percent": _finite(self.error_percent),
            "predicts": bool(self.predicts),
        }


@dataclass(frozen=True)
class Evidence:
    """The measured signatures of one channel's error over one selection of its record.

    Fractions are of the linear response's peak (or steady change) there [-]; ``per_unit``
    maps each amplitude magnitude flown to the model part per unit amplitude measured at it
    (the odd error less the integration error, over the amplitude).
    """

    linear_peak: float
    nonlinear: float
    model: float
    integration: float
    per_unit: Mapping[float, float] = field(default_factory=dict)
    model_low: float | None = None  # the model part fitted from the lower amplitude pair
    linear_in_a: bool | None = None
    model_fine: float | None = None  # the model part with the integration from dt/2, dt/4
    ratio: float | None = None  # (e(dt) − e(dt/2)) / (e(dt/2) − e(dt/4)), sized
    converged: bool | None = None
    shrinks_with_dt: bool | None = None
    #: How the per-unit model part varies between the amplitudes: its successive changes
    #: grow like a^order (2: a smooth cubic term; 1 or less: a kink).
    variation_order: float | None = None
    even_order: float | None = None
    even: float = 0.0
    reference: float = 1.0  # the amplitude the parts are sized at (1: the case's, scaled)

    def to_dict(self) -> dict[str, Any]:
        return {
            "model_per_unit_percent": {
                f"{a:.6g}": _finite(100 * v) for a, v in sorted(self.per_unit.items())
            },
            "model_low_percent": _pct(self.model_low),
            "linear_in_amplitude": self.linear_in_a,
            "model_fine_percent": _pct(self.model_fine),
            "difference_ratio": _finite(self.ratio),
            "integration_converged": self.converged,
            "shrinks_with_dt": self.shrinks_with_dt,
            "variation_order": _finite(self.variation_order),
            "even_order": _finite(self.even_order),
            "even_percent": _finite(100 * self.even),
        }


def measure(
    odd: Mapping[float, tuple[np.ndarray, np.ndarray]],
    refined: Sequence[np.ndarray],
    a_ref: float,
    prediction: np.ndarray,
    size: Callable[[np.ndarray], float],
) -> tuple[Evidence, dict[str, np.ndarray]]:
    """The evidence of one channel, and its parts' time signals at ``+a_ref``.

    Parameters
    ----------
    odd : {magnitude: (e(+a), e(−a))}
        The errors at each amplitude magnitude flown at both signs at ``dt``; ``a_ref`` is
        one of them.
    refined : [e(+a_ref) at dt, at dt/2, (at dt/4)]
        The error of ``+a_ref`` flown at successively halved steps.
    prediction : the linear response at ``+a_ref``.
    size : how a signal is sized (the peak over the judged window, or its mean there).

    The model part per unit amplitude is fitted from the two largest magnitudes, taking out a
    cubic term (``odd/a = m + a² c``); with a third magnitude it is fitted again from the two
    smallest, and the two fits agree (within :data:`LINEARITY_RTOL`) when it is linear in ``a``.
    """
    mags = sorted(odd)
    peak = size(prediction)
    unit = peak / a_ref if peak > 0 else math.nan

    def frac(v: np.ndarray | float) -> float:
        s = size(v) if isinstance(v, np.ndarray) else float(v)
        return s / (unit * a_ref) if unit > 0 else math.nan

    def r(a: float, level: int = 0) -> np.ndarray:
        """Per unit amplitude: the odd error at ``a`` less the integration error at dt
        (extrapolated from the steps ``level`` and ``level + 1``)."""
        e_p, e_m = odd[a]
        e0 = refined[0]
        limit = 2.0 * refined[level + 1] - refined[level]  # Richardson, p = 1
        return (e_p - e_m) / 2.0 / a - (e0 - limit) / a_ref

    def fit(lo: float, hi: float | None, level: int = 0) -> np.ndarray:
        if hi is None:
            return r(lo, level)
        r_lo, r_hi = r(lo, level), r(hi, level)
        return r_lo - lo * lo * (r_hi - r_lo) / (hi * hi - lo * lo)

    hi_pair = (mags[-2], mags[-1]) if len(mags) >= 2 else (mags[-1], None)
    k_model = fit(*hi_pair)
    k_integ = 2.0 * (refined[0] - refined[1]) / a_ref
    e_ref = odd[a_ref][0]
    model_sig, integ_sig = a_ref * k_model, a_ref * k_integ
    nonlinear_sig = e_ref - model_sig - integ_sig
    model = frac(model_sig)
    per_unit = {a: frac(a_ref * r(a)) for a in mags}
    model_low = linear = order = None
    if len(mags) >= 2:  # constant per unit amplitude (within LINEARITY_RTOL), or not
        steps = [frac(a_ref * (r(hi) - r(lo))) for lo, hi in itertools.pairwise(mags)]
        linear = bool(max(steps) <= LINEARITY_RTOL * max(per_unit.values()))
        model_low = per_unit[mags[0]]
    if len(mags) >= 3:
        k_low = fit(mags[0], mags[1])
        model_low = frac(a_ref * k_low)
        d_lo, d_hi = steps[-2], steps[-1]
        if d_lo > 0 and d_hi > 0:  # how the per-unit part varies: ~a² smooth, ~|a| a kink
            order = math.log(d_hi / d_lo) / math.log(mags[-1] / mags[-2])
        if not linear and order is not None and order >= SMOOTH_ORDER:
            # smooth: a cubic term on top of the model part, which both fits then agree on
            scale = max(model, model_low)
            linear = bool(frac(a_ref * (k_model - k_low)) <= LINEARITY_RTOL * scale)
    model_fine = ratio = converged = shrinks = None
    if len(refined) >= 3:
        k_fine = fit(*hi_pair, level=1)
        model_fine = frac(a_ref * k_fine)
        d1, d2 = size(refined[0] - refined[1]), size(refined[1] - refined[2])
        ratio = d1 / d2 if d2 > 0 else math.inf
        moved = frac(a_ref * (k_fine - k_model))
        lo, hi = FIRST_ORDER_RATIO
        converged = bool(moved <= CONVERGENCE_RTOL * max(model, model_fine) or lo <= ratio <= hi)
        shrinks = bool(model_fine < (1 - CONVERGENCE_RTOL) * model)
    even_order, even = None, 0.0
    if len(mags) >= 2:
        a1, a2 = mags[-2], mags[-1]
        e1, e2 = (size((odd[a][0] + odd[a][1]) / 2) for a in (a1, a2))
        even = e2 / peak if peak > 0 else 0.0
        if e1 > 0 and e2 > 0:
            even_order = math.log(e2 / e1) / math.log(a2 / a1)
    ev = Evidence(
        linear_peak=peak,
        nonlinear=frac(nonlinear_sig),
        model=model,
        integration=frac(integ_sig),
        per_unit=per_unit,
        model_low=model_low,
        linear_in_a=linear,
        model_fine=model_fine,
        ratio=ratio,
        converged=converged,
        shrinks_with_dt=shrinks,
        variation_order=order,
        even_order=even_order,
        even=even,
        reference=a_ref,
    )
    return ev, {"nonlinear": nonlinear_sig, "model": model_sig, "integration": integ_sig}


def size_abs(v: np.ndarray) -> float:
    """The peak magnitude of a signal (NaN-free records)."""
    return float(np.max(np.abs(v))) if v.size else 0.0


def diagnose(
    ev: Evidence | None,
    *,
    excited: bool,
    failed: bool,
    threshold: float,
    nonlinear_fraction: float,
    kinks: Sequence[str] = (),
    departure: Departure | None = None,
    kink_detail: str = "",
    rate_limited: bool = False,
) -> tuple[str, str]:
    """The diagnosis of one channel from its evidence, and the evidence in words.

    ``kinks`` are the linearisation's breakpoints on the channel's axis (``"udot/u"``) and
    ``kink_detail`` what it found of the first (its table, a smooth trim nearby);
    ``departure`` is the excited unstable root, where there is one. With ``rate_limited``
    (a turbine's thrust after a throttle step, no kink on the thrust's own rows) a non-smooth
    response is the spool's rate limit: nonlinear at every trim, no breakpoint to move off.
    """
    if not excited or ev is None or not ev.linear_peak > 0:
        return "not excited", "the input hardly moves it"
    if departure is not None:
        return "unstable", departure.words()
    parts = (
        f"nonlinear {_p(ev.nonlinear)}, model {_p(ev.model)}, "
        f"integration {_p(ev.integration)} of peak"
    )
    if ev.model > threshold:
        return _model_like(ev, parts, threshold, kinks, kink_detail, rate_limited)
    if failed or ev.nonlinear > nonlinear_fraction:
        if _first_order_even(ev) or (kinks and not _smooth_even(ev)):
            return _non_smooth(f"{parts}; ", ev, kinks, None, kink_detail, "", rate_limited)
        if failed and ev.integration > max(ev.nonlinear, ev.model):
            return "integration", f"{parts}: JSBSim's integration error is the largest part"
        order = "" if ev.even_order is None else f"; the even part grows like a^{ev.even_order:.2g}"
        return "nonlinear", f"{parts}{order}"
    return "holds", parts


def _model_like(
    ev: Evidence,
    parts: str,
    threshold: float,
    kinks: Sequence[str],
    kink_detail: str = "",
    rate_limited: bool = False,
):
    """A model part above the threshold: model, integration, breakpoint or nonlinear."""
    units = " → ".join(_p(v) for _, v in sorted(ev.per_unit.items()))
    series = f"model part per unit amplitude {units} at {_mags(ev)}"
    if ev.converged is False and ev.shrinks_with_dt:
        ratio = "" if ev.ratio is None else f"; successive differences in the ratio {ev.ratio:.2g}"
        return "integration", (
            f"{parts}; model part {_p(ev.model)} with JSBSim's integration error extrapolated "
            f"from dt, dt/2 and {_p(ev.model_fine)} from dt/2, dt/4{ratio} (2 if first order): "
            "it shrinks with the step — JSBSim's integration error, not converged at dt, not "
            "the model's"
        )
    unconverged = (
        f"; not converged in dt ({_p(ev.model)} from dt, dt/2, {_p(ev.model_fine)} from dt/2, dt/4)"
        if ev.converged is False
        else ""
    )
    if ev.linear_in_a is False:
        order = ev.variation_order
        varies = (
            ""
            if order is None or order < SMOOTH_ORDER
            else f" (its changes grow like a^{order:.2g})"
        )
        # a kink's |a| makes the per-unit part change like a (a fixed-size error like 1/a);
        # at large amplitudes smooth terms of both signs can mimic that, so an even part that
        # grows like a² (smooth) overrules an order between 0 and 1.5
        smooth_even = _smooth_even(ev)
        kinked = order is not None and (order < 0 or (order < SMOOTH_ORDER and not smooth_even))
        if kinked or _first_order_even(ev) or (kinks and not smooth_even):
            return _non_smooth(
                f"{series}: not linear in a, so not a model error; ",
                ev,
                kinks,
                order,
                kink_detail,
                unconverged,
                rate_limited,
            )
        return "nonlinear", (
            f"{series}{varies}: not linear in a, so not a model error — higher-order "
            "nonlinearity than a cubic term (two amplitudes separate a³, not a⁵)" + unconverged
        )
    if ev.converged is False:
        return "integration", (
            f"{parts}{unconverged}: linval cannot tell a model error from JSBSim's "
            "integration error at this step; validate with a smaller dt"
        )
    checked = []
    if ev.linear_in_a:
        fit = (
            ""
            if ev.model_low is None or len(ev.per_unit) < 3
            else f"; fitted {_p(ev.model_low)} from the two smallest"
        )
        checked.append(f"{series}: linear in a{fit}")
    if ev.model_fine is not None:
        checked.append(f"{_p(ev.model_fine)} with the integration error from dt/2, dt/4")
    if not checked:
        return "model", f"{parts}: the linear model itself is off there (not checked at a/4, dt/4)"
    return "model", f"{parts}; " + "; ".join([*checked, "the linear model itself is off there"])


def _smooth_even(ev: Evidence) -> bool:
    """The even part is measurable and grows like a² or faster: no kink on this channel."""
    return ev.even_order is not None and ev.even >= EVEN_FLOOR and ev.even_order >= FIRST_ORDER_EVEN


def _first_order_even(ev: Evidence) -> bool:
    return ev.even_order is not None and ev.even >= EVEN_FLOOR and ev.even_order < FIRST_ORDER_EVEN


def _non_smooth(
    lead: str,
    ev: Evidence,
    kinks: Sequence[str],
    order: float | None,
    detail: str,
    tail: str,
    rate_limited: bool,
) -> tuple[str, str]:
    """A breakpoint, in words — or, on a rate-limited thrust, the rate limit (nonlinear)."""
    said = _kink_words(ev, kinks, order, detail)
    if rate_limited and not kinks:
        return "nonlinear", (
            f"{lead}{said}: the spool's rate limit — JSBSim's thrust ramps at a fixed rate, so "
            "its transient is not linear in the step at any trim (the engine line says how "
            f"far a first-order lag follows it){tail}"
        )
    what = "a table breakpoint" if kinks else "a table breakpoint, a saturation or a rate limit"
    return "breakpoint", (
        f"{lead}{said}: a kink at the trim ({what}), where no tangent model exists{tail}"
    )


def _kink_words(
    ev: Evidence, kinks: Sequence[str], order: float | None = None, detail: str = ""
) -> str:
    """What shows the kink: the per-unit part's order, the even part's, the linearisation's."""
    said = []
    if order is not None and order < SMOOTH_ORDER:
        said.append(
            f"its change with the amplitude is of order {order:.2g} (a smooth aircraft's is 2 "
            "or more)"
            if order > 0
            else f"its change with the amplitude is of order {order:.2g}: part of the error does "
            "not shrink with the amplitude (a fixed-size error, which no smooth term makes)"
        )
    if _first_order_even(ev):
        said.append(f"the even part grows like a^{ev.even_order:.2g} (2 where smooth)")
    if kinks:
        more = f" and {len(kinks) - 3} more" if len(kinks) > 3 else ""
        said.append(
            "the linearisation's forward and backward differences disagree on "
            + ", ".join(kinks[:3])
            + more
            + (f" ({detail})" if detail else "")
        )
    return " and ".join(said)


def _mags(ev: Evidence) -> str:
    """The amplitudes flown: as fractions of the case's (``a/4, a/2, a``) where the reference
    amplitude is 1 (a case's decomposition), else as values (a sweep's grid)."""
    mags = sorted(ev.per_unit)
    if ev.reference == 1.0:
        return ", ".join("a" if m == 1.0 else f"a/{round(1 / m):d}" for m in mags)
    return ", ".join(f"{a:.3g}" for a in mags)


def departure(
    model,
    inputs: Sequence[str],
    output: str,
    time: np.ndarray,
    error: np.ndarray,
    prediction: np.ndarray,
    input_end: float,
    nonlinear_fraction: float,
) -> Departure | None:
    """The most unstable root of ``model`` that ``inputs`` excite in ``output``, and how the
    error ``error`` (JSBSim − linear) compares with ``prediction`` up to the departure; None
    when there is none or it does not double within the record after the input (a height
    mode's +5e-6 1/s is no departure)."""
    root = excited_unstable_root(model, inputs, output)
    if root is None:
        return None
    t2 = math.log(2.0) / root.real
    if not time.size or input_end + t2 > float(time[-1]):
        return None  # it does not double within the record: no departure to speak of
    until = input_end + DEPARTURE_DOUBLINGS * t2
    sel = time <= until + 1e-9
    peak = size_abs(prediction[sel])
    pct = 100.0 * size_abs(error[sel]) / peak if peak > 0 else math.nan
    return Departure(root, t2, until, pct, bool(pct <= 100 * nonlinear_fraction))


def excited_unstable_root(model, inputs: Sequence[str], output: str) -> complex | None:
    """The root with the largest positive real part whose residue from ``inputs`` to
    ``output`` is not negligible (:data:`RESIDUE_FLOOR` of the largest), or None."""
    ins = [model.input_index(i) for i in inputs if i in model.inputs]
    if not ins or output not in model.outputs:
        return None
    A, B, C = model.A, model.B[:, ins], model.C[model.output_index(output)]
    lam, V = np.linalg.eig(A)
    if not np.any(lam.real > UNSTABLE_REAL):
        return None
    try:
        W = np.linalg.inv(V)
    except np.linalg.LinAlgError:
        return None
    residues = np.abs(C @ V) * np.max(np.abs(W @ B), axis=1)
    top = float(np.max(residues)) if residues.size else 0.0
    best = None
    for k in np.argsort(-lam.real):
        if lam[k].real <= UNSTABLE_REAL:
            break
        if top > 0 and residues[k] > RESIDUE_FLOOR * top:
            best = complex(lam[k])
            break
    return best


def worst(diagnoses: Sequence[str]) -> str:
    """The most serious of several diagnoses (:data:`DIAGNOSES` order)."""
    for d in DIAGNOSES:
        if d in diagnoses:
            return d
    return "not excited"


def _p(x: float | None) -> str:
    return "–" if x is None or not math.isfinite(x) else f"{100 * x:.2g} %"


def _pct(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else float(100 * x)


def _finite(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


__all__ = [
    "CONVERGENCE_RTOL",
    "DEPARTURE_DOUBLINGS",
    "DIAGNOSES",
    "EVEN_FLOOR",
    "FIRST_ORDER_EVEN",
    "FIRST_ORDER_RATIO",
    "LINEARITY_RTOL",
    "SMOOTH_ORDER",
    "Departure",
    "Evidence",
    "departure",
    "diagnose",
    "excited_unstable_root",
    "measure",
    "size_abs",
    "worst",
]
