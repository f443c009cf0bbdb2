"""linval.nonlinear.engine.spool: TODO docstring."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from linval.condition import OperatingPoint
from linval.nonlinear.engine.frozen import (
    _FREEZE,
    _FUEL_FREEZE,
    PRE_FRAMES,
    RESTORE_RTOL,
    SETTLE_WINDOW,
    _fly_frames,
    _run_until_settled,
    _throttle_nodes,
    _thrust_reader,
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
    a few ms in place, against ~0.5 s with the curve): what
    :class:`linval.validation.validator.Validator` does per condition. ``in_place`` flies the
    steps in ``session`` (see :func:`identify_engine`), else in a scratch session.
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
    throttles = _throttle_nodes(session)
    th0 = [float(v) for v in op.controls["throttle"]]
    thrust = _thrust_reader(session)
    fuel = (1.0 if op.condition.fuel_freeze else 0.0) if session.has(_FUEL_FREEZE) else None
    session.set(_FREEZE, 0.0)
    session.set_if_present(_FUEL_FREEZE, 1.0)
    dt = session.dt
    rate = 0.0
    try:
        session.run_frames(PRE_FRAMES)  # the first frame after a trim jumps (see PRE_FRAMES)
        T_e = last = thrust()
        for n, v in zip(throttles, th0, strict=True):
            n.set_double_value(v + step)
        seq = _fly_frames(session, round(SPOOL_RATE_DURATION / dt))
        if seq.size:
            steps = np.abs(seq - np.concatenate(([T_e], seq[:-1]))) / dt
            rate = max(rate, float(np.fmax.reduce(steps)))  # NaN skipped, as max() skips it
            last = float(seq[-1])
    finally:
        for n, v in zip(throttles, th0, strict=True):
            n.set_double_value(v)
        try:  # back: a turbine returns exactly (a ramp); anything else to RESTORE_RTOL
            _run_until_settled(
                session,
                thrust,
                T_e,
                None,
                scale=abs(last - T_e),
                rtol=RESTORE_RTOL,
                min_duration=SETTLE_WINDOW,
            )
        finally:
            session.set(_FREEZE, 1.0)
            if fuel is not None:
                session.set(_FUEL_FREEZE, fuel)
    return rate
