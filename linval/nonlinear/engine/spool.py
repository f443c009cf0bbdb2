"""A turbine's spool: its rate limits and amplitude-dependent lag, beside the small-signal fit.

JSBSim's turbines move N2 towards its target at a fixed rate, so thrust follows a throttle step
as a ramp: a small step is a fast lag (the small-signal tangent of :mod:`.lag`), a large one a
slow ramp. :func:`identify_spool` measures, with the airframe frozen (:mod:`.frozen`), the
largest thrust rates up and down (:data:`SPOOL_RATE_STEP`) and, optionally, the curve T_τ(a) of
fitted lags over :data:`SPOOL_STEPS` against the describing-function estimate ``k_τ|a| / (2R)``
(:class:`SpoolFacts`). The validator measures the rate limits per condition; ``linval engine``
shows the curve too.

For one throttle step, :func:`equivalent_lag` gives Cook's τ of that step
(:class:`EquivalentLag`): the first-order lag with the same area between the thrust and its
final value as JSBSim's ramp (:func:`area_lag`), measured from that step with the airframe
frozen, beside the spool-rate estimate ``k_τ|a| / (2R)``, how well a first-order lag fits the
ramp at best, and the step's own steady gain against the tangent's (the spool's curvature).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from linval.condition import OperatingPoint
from linval.nonlinear.engine.frozen import (
    FREEZE,
    FUEL_FREEZE,
    PRE_FRAMES,
    RESTORE_RTOL,
    SETTLE_WINDOW,
    fly_frames,
    run_until_settled,
    throttle_nodes,
    thrust_reader,
)
from linval.nonlinear.engine.lag import EngineFit, identify_engine
from linval.nonlinear.linearize import ensure_at_trim, scratch_session
from linval.nonlinear.session import Session

MODEL_SPOOL = "turbine spool"

#: Throttle steps of the turbine describing-function curve T_τ(a) [normalised].
SPOOL_STEPS: tuple[float, ...] = (0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1)
#: Step used to measure the spool's thrust rate limits [normalised]: large enough for a ramp
#: of many frames (A4: 5 % ramps for ~0.12 s).
SPOOL_RATE_STEP: float = 0.05
#: ... recorded this long [s]: the slowest such ramp seen (737, 24 klbf per unit throttle at
#: ~4 klbf/s) lasts 0.3 s, and thrust ∝ N2² makes the rate largest at the ramp's end.
SPOOL_RATE_DURATION: float = 0.6


@dataclass(frozen=True, eq=False)
class SpoolFacts:
    """What a rate-limited turbine spool does to thrust (JSBSim's FGTurbine).

    Parameters
    ----------
    rate_up, rate_down : float
        Largest thrust rate seen after a :data:`SPOOL_RATE_STEP` step up and down [lbf/s]
        (both positive).
    k_tau : float
        Small-signal gain (the 0.1 % fit) [lbf per unit throttle].
    T_tau_small : float
        Small-signal time constant [s].
    dt : float
        Time step [s].
    within_frame_step : float
        Throttle step below which the ramp completes within one frame at ``dt``
        [normalised]: ``min(rate_up, rate_down) · dt / k_tau``.
    curve : tuple of dict
        T_τ(a): for each step ``a`` (both signs) the fitted ``T_tau`` [s], ``k_tau`` [lbf],
        ``fit_percent`` and the describing-function estimate ``T_eq = k_τ|a|/(2R)`` [s]
        (area of a ramp of rate R against a first-order lag).
    """

    rate_up: float
    rate_down: float
    k_tau: float
    T_tau_small: float
    dt: float
    within_frame_step: float
    curve: tuple

    @property
    def lag_resolved(self) -> bool:
        """False when the small-signal lag is shorter than a frame: a static gain at dt."""
        return self.T_tau_small >= self.dt

    def T_eq(self, a: float) -> float:
        """Describing-function equivalent lag of a step ``a`` [s]: ``k_τ|a| / (2R)``."""
        R = self.rate_up if a > 0 else self.rate_down
        return abs(self.k_tau * a) / (2.0 * R) if R > 0 else float("nan")

    def to_dict(self) -> dict:
        return {
            "rate_up": self.rate_up,
            "rate_down": self.rate_down,
            "k_tau": self.k_tau,
            "T_tau_small": self.T_tau_small,
            "dt": self.dt,
            "within_frame_step": self.within_frame_step,
            "lag_resolved": self.lag_resolved,
            "curve": [dict(c) for c in self.curve],
        }


def identify_spool(
    session: Session,
    op: OperatingPoint,
    small: EngineFit,
    *,
    steps=SPOOL_STEPS,
    in_place: bool = False,
) -> SpoolFacts:
    """Rate limits and the amplitude-dependent lag T_τ(a) of a turbine (airframe frozen).

    ``steps=()`` measures the rate limits only (two steps of :data:`SPOOL_RATE_DURATION`,
    a small fraction of the curve's cost): what
    :class:`linval.validation.validator.Validator`
    does per condition. ``in_place`` flies the steps in ``session`` (see
    :func:`identify_engine`), else in a scratch session.
    """
    work = session if in_place else scratch_session(session, op)
    th0 = [float(v) for v in op.controls["throttle"]]
    lo, hi = -min(th0), 1.0 - max(th0)
    rates = {}
    for sign in (1.0, -1.0):
        a = sign * min(SPOOL_RATE_STEP, 0.5 * (hi if sign > 0 else -lo))
        if a == 0:
            rates[sign] = float("nan")
            continue
        rates[sign] = _max_thrust_rate(work, op, a)
    k = small.k_tau
    R = (
        min(r for r in rates.values() if math.isfinite(r))
        if any(math.isfinite(r) for r in rates.values())
        else float("nan")
    )
    facts = SpoolFacts(
        rates[1.0],
        rates[-1.0],
        k,
        small.T_tau,
        small.dt,
        R * small.dt / abs(k) if k else float("nan"),
        (),
    )
    curve = []
    for s in steps:
        for a in (s, -s):
            if not lo <= a <= hi:
                continue
            f = identify_engine(work, op, step=a, in_place=True)
            curve.append(
                {
                    "step": a,
                    "T_tau": f.T_tau,
                    "k_tau": f.k_tau,
                    "fit_percent": f.fit_percent,
                    "T_eq": facts.T_eq(a),
                    "resolved": f.resolved,
                }
            )
    return replace(facts, curve=tuple(curve))


def _max_thrust_rate(session: Session, op: OperatingPoint, step: float) -> float:
    """Largest thrust rate [lbf/s] over :data:`SPOOL_RATE_DURATION` after a throttle step,
    airframe frozen, in ``session`` (at ``op``'s trim): the step and the way back, without
    the first-order fit :func:`identify_engine` would add."""
    ensure_at_trim(session, op)
    throttles = throttle_nodes(session)
    th0 = [float(v) for v in op.controls["throttle"]]
    thrust = thrust_reader(session)
    fuel = (1.0 if op.condition.fuel_freeze else 0.0) if session.has(FUEL_FREEZE) else None
    session.set(FREEZE, 0.0)
    session.set_if_present(FUEL_FREEZE, 1.0)
    dt = session.dt
    rate = 0.0
    try:
        session.run_frames(PRE_FRAMES)  # the first frame after a trim jumps (see PRE_FRAMES)
        T_e = last = thrust()
        for n, v in zip(throttles, th0, strict=True):
            n.set_double_value(v + step)
        seq = fly_frames(session, round(SPOOL_RATE_DURATION / dt))
        if seq.size:
            steps = np.abs(seq - np.concatenate(([T_e], seq[:-1]))) / dt
            rate = max(rate, float(np.fmax.reduce(steps)))  # NaN skipped, as max() skips it
            last = float(seq[-1])
    finally:
        for n, v in zip(throttles, th0, strict=True):
            n.set_double_value(v)
        try:  # back: a turbine returns exactly (a ramp); anything else to RESTORE_RTOL
            run_until_settled(
                session,
                thrust,
                T_e,
                None,
                scale=abs(last - T_e),
                rtol=RESTORE_RTOL,
                min_duration=SETTLE_WINDOW,
            )
        finally:
            session.set(FREEZE, 1.0)
            if fuel is not None:
                session.set(FUEL_FREEZE, fuel)
    return rate


def area_lag(time, y) -> float:
    """The time constant [s] of the discrete first-order lag with the area of the sampled step
    response ``y`` (``y[0]`` before the first frame of the new input, ``y[k]`` after k frames,
    the last sample the final value).

    The area between a response and its final value over the final value, ``S = Σ_k (1 −
    y_k/y_∞) dt``, is for the lag ``y_k = y_∞ (1 − e^{−k dt/T})`` (the exact zero-order-hold
    discretisation linval flies) ``dt / (1 − e^{−dt/T})``, so ``T = −dt / ln(1 − dt/S)``
    (→ S − dt/2 for T ≫ dt). It is the equal-area (describing-function) lag of a rate-limited
    ramp: ``t_r/2`` for a linear ramp of duration t_r. NaN when the response does not settle
    away from 0; 0 when it is complete within the first frame.
    """
    t = np.asarray(time, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.size < 2 or not y[-1] or not np.isfinite(y).all():
        return math.nan
    dt = float(t[1] - t[0])
    S = float(np.sum(1.0 - y / y[-1])) * dt
    if not S > dt * (1.0 + 1e-12):
        return 0.0 if abs(S - dt) <= 1e-12 * dt else math.nan
    return -dt / math.log1p(-dt / S)


@dataclass(frozen=True, eq=False)
class EquivalentLag:
    """Cook's τ for one throttle step of a rate-limited turbine: the first-order lag with the
    spool ramp's area, and how far such a lag represents the ramp.

    Parameters
    ----------
    step : float
        Throttle step [normalised].
    T_eq : float
        The equal-area lag of JSBSim's thrust after this step, airframe frozen
        (:func:`area_lag`) [s].
    T_spool : float
        The spool-rate estimate ``k_τ|a| / (2R)`` (:meth:`SpoolFacts.T_eq`) [s]; NaN without
        spool facts.
    T_small : float
        The small-signal lag the tangent model has [s] (a floor: a step whose ramp ends within
        the first frame keeps it).
    k_tau : float
        The tangent gain the linear model keeps [lbf per unit throttle].
    measured : EngineFit
        The step at this amplitude, airframe frozen, with the best first-order fit to it.
    """

    step: float
    T_eq: float
    T_spool: float
    T_small: float
    k_tau: float
    measured: EngineFit

    @property
    def dt(self) -> float:
        return self.measured.dt

    @property
    def T_model(self) -> float:
        """The lag the linear model realises for this step [s]: T_eq, at least the tangent's."""
        T = self.T_eq if math.isfinite(self.T_eq) else 0.0
        return max(T, self.T_small)

    @property
    def resolved(self) -> bool:
        """True when the equivalent lag is at least a frame: the model then has a transient."""
        return self.T_model >= self.dt

    @property
    def first_order_fit_percent(self) -> float:
        """Normalised fit [%] of the best first-order lag (gain and time constant free) to the
        spool's response at this step: how far Cook's τ can represent it at all."""
        return self.measured.fit_percent

    @property
    def lag_fit_percent(self) -> float:
        """Normalised fit [%] of the model's lag (tangent gain, :attr:`T_model`) to it."""
        y, t = self.measured.thrust, self.measured.time
        pred = self.k_tau * self.step * -np.expm1(-t / self.T_model)
        spread = np.linalg.norm(y - y.mean())
        return float(100.0 * (1.0 - np.linalg.norm(pred - y) / spread)) if spread else math.nan

    @property
    def steady_ratio(self) -> float:
        """JSBSim's settled thrust change at this step over the tangent's ``k_τ · step`` [1]:
        above 1 by the spool's curvature (thrust grows like N2²)."""
        return float(self.measured.thrust[-1]) / (self.k_tau * self.step)

    @property
    def ramp_rise(self) -> float:
        """10–90 % rise time of the spool's thrust at this step, airframe frozen [s]."""
        y, t = self.measured.thrust, self.measured.time
        r = y / y[-1]
        return float(t[np.argmax(r >= 0.9)] - t[np.argmax(r >= 0.1)])

    @property
    def lag_rise(self) -> float:
        """10–90 % rise time of the model's lag, ``ln 9 · T_model`` [s]."""
        return math.log(9.0) * self.T_model

    def describe(self) -> str:
        """One phrase for the engine line."""
        if not self.resolved:
            return (
                f"a {self.step:+g} throttle step's spool ramp ends within a frame "
                f"(equivalent lag {1e3 * self.T_model:.3g} ms < dt): a static gain still"
            )
        return (
            f"for this {self.step:+g} throttle step Cook's τ is the lag with the spool ramp's "
            f"area, T_eq {1e3 * self.T_model:.3g} ms (spool-rate estimate k_τ|a|/2R "
            f"{1e3 * self.T_spool:.3g} ms); a first-order lag fits the ramp to "
            f"{self.first_order_fit_percent:.1f} % at best, this one to "
            f"{self.lag_fit_percent:.1f} % (10-90 % rise {1e3 * self.lag_rise:.3g} ms against "
            f"the ramp's {1e3 * self.ramp_rise:.3g} ms, airframe frozen); the step's settled "
            f"thrust change is {100 * (self.steady_ratio - 1):+.1f} % off the tangent k_τ's"
        )

    def to_dict(self) -> dict:
        return {
            "step": self.step,
            "T_eq": self.T_model,
            "T_area": self.T_eq,
            "T_spool_rate": self.T_spool,
            "T_small_signal": self.T_small,
            "resolved": self.resolved,
            "first_order_fit_percent": self.first_order_fit_percent,
            "first_order_T_tau": self.measured.T_tau,
            "first_order_k_tau": self.measured.k_tau,
            "lag_fit_percent": self.lag_fit_percent,
            "ramp_rise_10_90": self.ramp_rise,
            "lag_rise_10_90": self.lag_rise,
            "steady_ratio": self.steady_ratio,
            "dt": self.dt,
            "description": self.describe(),
        }


def equivalent_lag(
    session: Session,
    op: OperatingPoint,
    small: EngineFit,
    step: float,
    *,
    spool: SpoolFacts | None = None,
    in_place: bool = False,
) -> EquivalentLag:
    """Cook's τ of a throttle ``step`` of a turbine at ``op``: the step flown with the airframe
    frozen (:func:`identify_engine`, a scratch session unless ``in_place``), its equal-area lag
    (:func:`area_lag`) and best first-order fit, against the tangent ``small``."""
    f = identify_engine(session, op, step=step, in_place=in_place)
    return EquivalentLag(
        step=float(step),
        T_eq=area_lag(f.time, f.thrust),
        T_spool=spool.T_eq(step) if spool is not None else math.nan,
        T_small=small.T_tau,
        k_tau=small.k_tau,
        measured=f,
    )
