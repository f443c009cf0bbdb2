"""Engine thrust lag identification: ``τ(s)/ε(s) = kτ / (1 + s Tτ)`` from JSBSim itself.

:func:`identify_engine` freezes the airframe at the trim (:mod:`.frozen`), steps every throttle
by the same amount, records the total thrust change and fits a first-order lag (optionally
with a dead time) by least squares (:func:`fit_first_order`, :class:`EngineFit`). It then steps
the throttle back, waits for the engine to return, and restores the trimmed airframe.

JSBSim's turbines move N2 towards its target at a constant *rate* (a ramp, faster down than
up), so ``kτ`` and ``Tτ`` depend on the step's size and sign: :func:`engine_sweep` measures
that dependence rather than hiding it (docs/linearize.md has the numbers; the spool's own
model is :mod:`.spool`). Piston engines with propellers respond as a genuine lag (manifold
pressure and propeller inertia), which :mod:`.propeller` models as states.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from linval.condition import OperatingPoint
from linval.errors import ConfigError, LinvalError
from linval.nonlinear.engine.frozen import (
    FREEZE,
    FUEL_FREEZE,
    PRE_FRAMES,
    RESTORE_RTOL,
    SETTLE_WINDOW,
    engine_kind,
    run_until_settled,
    throttle_nodes,
    thrust_reader,
)
from linval.nonlinear.linearize import ACCELERATIONS, ensure_at_trim, scratch_session
from linval.nonlinear.session import Session
from linval.response import Response

#: Default throttle step [normalised]: 1 % is small enough to stay near the linear regime of a
#: piston engine and large enough to move the thrust by hundreds of lbf on every model.
DEFAULT_STEP: float = 0.01
#: Steps of :func:`engine_sweep` [normalised], both signs.
SWEEP_STEPS: tuple[float, ...] = (
    0.005,
    -0.005,
    0.01,
    -0.01,
    0.02,
    -0.02,
    0.05,
    -0.05,
    0.1,
    -0.1,
    0.2,
    -0.2,
)

#: Below this normalised fit [%], or with a gain of the wrong sign, the first-order model does
#: not describe the engine (DHC6: its governed propellers first lose thrust, then recover).
#: Turbine ramps fit at ~80 %, piston lags at ~82 % (93 % with a delay).
ADEQUATE_FIT_PERCENT: float = 50.0


@dataclass(frozen=True, eq=False)
class EngineFit:
    """A first-order thrust lag fitted to JSBSim's response to one throttle step.

    Parameters
    ----------
    k_tau : float
        Steady thrust change per unit throttle, all engines together [lbf].
    T_tau : float
        Time constant [s]. A value below ``dt`` means the response completed within one
        frame: the lag is not resolved (see :attr:`resolved`).
    delay : float
        Dead time before the lag [s]; 0 unless fitted (``delay=True``).
    rms_residual : float
        RMS of fitted minus recorded thrust [lbf].
    fit_percent : float
        Normalised fit ``100 (1 − ‖τ − τ̂‖ / ‖τ − mean τ‖)`` [%] (100 = exact).
    step : float
        Throttle step applied to every engine [normalised].
    kind : str
        Engine kind (``"turbine"``, ``"piston"``, ``"turboprop"``, ...); several kinds joined
        by ``"+"``.
    time : ndarray
        Sample times from the step [s] (0 = before the first frame with the new throttle).
    thrust : ndarray
        Recorded total thrust perturbation [lbf], same length as ``time``.
    thrust_e : float
        Total trim thrust [lbf].
    dt : float
        Sample interval (the session's time step) [s].
    max_rate : float
        Largest thrust rate seen [lbf/s]: for a rate-limited turbine it hardly changes with
        the step size while ``T_tau`` grows in proportion to it.
    accel_per_lbf : dict
        Measured ``x_tau, z_tau`` [ft/(s²·lbf)] and ``m_tau`` [rad/(s²·lbf)]: the change of
        the airframe's accelerations between trim and the settled step, per lbf of thrust
        change (includes slipstream effects that the geometric
        :func:`linval.nonlinear.linearize.thrust_derivatives` leaves out).
    """

    k_tau: float
    T_tau: float
    delay: float
    rms_residual: float
    fit_percent: float
    step: float
    kind: str
    time: np.ndarray = field(repr=False)
    thrust: np.ndarray = field(repr=False)
    thrust_e: float = 0.0
    dt: float = 0.0
    max_rate: float = 0.0
    accel_per_lbf: dict = field(default_factory=dict)

    @property
    def resolved(self) -> bool:
        """True when the lag is slower than one frame (``T_tau ≥ dt``)."""
        return self.T_tau >= self.dt

    @property
    def adequate(self) -> bool:
        """True when the first-order model describes the response at all: fit at least
        :data:`ADEQUATE_FIT_PERCENT` and a gain with the sign of the settled change."""
        settled = float(self.thrust[-1]) if self.thrust.size else 0.0
        return self.fit_percent >= ADEQUATE_FIT_PERCENT and self.k_tau * self.step * settled > 0

    def predict(self, t) -> np.ndarray:
        """The fitted model's thrust perturbation at times ``t`` [s] for this step [lbf]."""
        return _first_order(
            np.asarray(t, dtype=float), self.k_tau * self.step, self.T_tau, self.delay
        )

    def response(self) -> Response:
        """Recorded and fitted thrust as a :class:`Response` (``tau``, ``tau_fit`` [lbf])."""
        return Response(
            self.time,
            np.vstack([self.thrust, self.predict(self.time)]),
            ("tau", "tau_fit"),
            ("lbf", "lbf"),
            source="jsbsim",
            meta={"step": self.step, "kind": self.kind},
        )

    def to_dict(self) -> dict:
        """Scalars only (JSON-ready)."""
        return {
            "k_tau": self.k_tau,
            "T_tau": self.T_tau,
            "delay": self.delay,
            "rms_residual": self.rms_residual,
            "fit_percent": self.fit_percent,
            "step": self.step,
            "kind": self.kind,
            "thrust_e": self.thrust_e,
            "dt": self.dt,
            "max_rate": self.max_rate,
            "resolved": self.resolved,
            "adequate": self.adequate,
            "accel_per_lbf": dict(self.accel_per_lbf),
        }


def _first_order(t: np.ndarray, gain: float, T: float, delay: float) -> np.ndarray:
    tt = np.clip(t - delay, 0.0, None)
    return gain * -np.expm1(-tt / T)


def fit_first_order(
    time, thrust, step: float, *, delay: bool = False
) -> tuple[float, float, float, float, float]:
    """Least-squares fit of ``τ(t) = kτ ε (1 − exp(−(t − d)/Tτ))`` to a recorded step.

    Parameters
    ----------
    time, thrust : array_like
        Samples [s], thrust perturbation [lbf]; the step is applied at ``t = 0``.
    step : float
        Throttle step ε [normalised], non-zero.
    delay : bool
        Fit the dead time ``d`` too (else ``d = 0``).

    Returns
    -------
    tuple
        ``(k_tau [lbf], T_tau [s], delay [s], rms_residual [lbf], fit_percent [%])``.
    """
    t = np.asarray(time, dtype=float)
    y = np.asarray(thrust, dtype=float)
    final = y[-1]
    if step == 0 or final == 0:
        raise LinvalError(
            "cannot fit an engine lag to a step that did not change the thrust "
            f"(step {step:g}, final change {final:g} lbf)"
        )
    k0 = final / step
    i63 = int(np.argmax(np.abs(y) >= (1 - math.exp(-1)) * abs(final)))
    dt = float(t[1] - t[0]) if t.size > 1 else 1.0
    T0 = max(float(t[i63]), dt / 2)

    def residual(p):
        k, T, d = (p[0], p[1], p[2] if delay else 0.0)
        return _first_order(t, k * step, T, d) - y

    if delay:
        from scipy.optimize import least_squares  # here: scipy.optimize is slow to import

        p0 = [k0, T0, 0.0]
        sol = least_squares(
            residual,
            p0,
            bounds=([-np.inf, dt * 1e-3, 0.0], [np.inf, np.inf, float(t[-1])]),
            x_scale="jac",
        )
        x = sol.x
    else:
        from linval.nonlinear.engine._lagfit import fit_lag

        x = fit_lag(t, y, step, T_min=dt * 1e-3)
    res = residual(x)
    spread = np.linalg.norm(y - y.mean())
    fit = 100.0 * (1.0 - np.linalg.norm(res) / spread) if spread > 0 else float("nan")
    k, T = float(x[0]), float(x[1])
    d = float(x[2]) if delay else 0.0
    return k, T, d, float(np.sqrt(np.mean(res**2))), float(fit)


def identify_engine(
    session: Session,
    op: OperatingPoint,
    *,
    step: float = DEFAULT_STEP,
    duration: float | None = None,
    delay: bool = False,
    in_place: bool = False,
) -> EngineFit:
    """Fit ``kτ, Tτ`` of all engines together from a throttle step with the airframe frozen.

    Parameters
    ----------
    session : Session
        A session of ``op``'s aircraft; not touched unless ``in_place``: the step is flown in
        a scratch session trimmed at ``op`` (a model load and a trim).
    op : OperatingPoint
    step : float
        Throttle step applied to every engine [normalised]; the trim throttle plus the step
        must stay within 0..1.
    duration : float, optional
        Record this long [s]; default until the thrust settles (see
        :data:`~linval.nonlinear.engine.frozen.SETTLE_RTOL`).
    delay : bool
        Fit a dead time as well (piston engines: first-order + ~0.4 s delay fits better).
    in_place : bool
        Fly the step in ``session`` itself (re-trimmed first if not at ``op``). The airframe
        does not move (propagation is frozen), the throttle is stepped back and the engine
        left to settle (:data:`RESTORE_RTOL`; turbines return exactly, pistons to ~1e-7 of
        the step), fuel freeze and propagation are restored; the simulation clock has
        advanced.

    Returns
    -------
    EngineFit

    Raises
    ------
    ConfigError
        If the step is zero or would push a throttle outside 0..1 (the message gives the range
        that fits).
    """
    step = float(step)
    if session.n_engines == 0:
        raise LinvalError(f"{session.name} has no engines to identify")
    th0 = [float(v) for v in op.controls["throttle"]]
    lo, hi = -min(th0), 1.0 - max(th0)
    if step == 0 or not lo <= step <= hi or not math.isfinite(step):
        raise ConfigError(
            None,
            "step",
            f"throttle step {step:g} does not fit the trim throttle "
            f"{min(th0):.4f}..{max(th0):.4f} of {op.label}; use a non-zero step "
            f"in {lo:+.4f}..{hi:+.4f}",
        )
    if duration is not None and not (math.isfinite(duration) and duration > 2 * session.dt):
        raise ConfigError(
            None,
            "duration",
            f"duration must be a positive time [s] longer than two frames, got {duration!r}",
        )
    if in_place:
        ensure_at_trim(session, op)
    else:
        session = scratch_session(session, op)
    throttles = throttle_nodes(session)
    thrust = thrust_reader(session)
    acc_nodes = [session.node(p) for p in ACCELERATIONS]
    # propulsion/fuel_freeze always reads 0 (JSBSim ties only its setter), so what to restore
    # comes from the condition, which the trim wrote
    fuel = (1.0 if op.condition.fuel_freeze else 0.0) if session.has(FUEL_FREEZE) else None
    T_e = thrust()
    session.set(FREEZE, 0.0)
    session.set_if_present(FUEL_FREEZE, 1.0)  # mass, c.g. and inertia stay at the trim's
    y = np.zeros(1)
    try:
        session.run_frames(PRE_FRAMES)
        T_e = thrust()
        a0 = np.array([n.get_double_value() for n in acc_nodes])
        for n, v in zip(throttles, th0, strict=True):
            n.set_double_value(v + step)
        y = run_until_settled(session, thrust, T_e, duration)
        a1 = np.array([n.get_double_value() for n in acc_nodes])
    finally:
        for n, v in zip(throttles, th0, strict=True):
            n.set_double_value(v)
        try:
            if in_place:
                run_until_settled(
                    session,
                    thrust,
                    T_e,
                    None,
                    scale=abs(y[-1]),
                    rtol=RESTORE_RTOL,
                    min_duration=SETTLE_WINDOW,
                )
        finally:
            session.set(FREEZE, 1.0)
            if fuel is not None:
                session.set(FUEL_FREEZE, fuel)
    t = np.arange(y.size) * session.dt
    k, T, d, rms, fit = fit_first_order(t, y, step, delay=delay)
    dT = y[-1]
    per_lbf = (a1 - a0) / dT
    return EngineFit(
        k_tau=k,
        T_tau=T,
        delay=d,
        rms_residual=rms,
        fit_percent=fit,
        step=step,
        kind=engine_kind(session),
        time=t,
        thrust=y,
        thrust_e=T_e,
        dt=session.dt,
        max_rate=float(np.max(np.abs(np.diff(y))) / session.dt),
        accel_per_lbf={
            "x_tau": float(per_lbf[0]),
            "z_tau": float(per_lbf[1]),
            "m_tau": float(per_lbf[2]),
        },
    )


def engine_sweep(
    session: Session,
    op: OperatingPoint,
    steps=SWEEP_STEPS,
    *,
    duration: float | None = None,
    delay: bool = False,
    in_place: bool = False,
) -> list[EngineFit]:
    """:func:`identify_engine` at each throttle step, to show how ``kτ, Tτ`` depend on it.

    Steps that would push the throttle outside 0..1 at this trim are skipped (compare the
    ``step`` of each returned fit with the steps asked for).

    Parameters
    ----------
    session : Session
    op : OperatingPoint
    steps : sequence of float
        Throttle steps [normalised]; default :data:`SWEEP_STEPS` (±0.005 … ±0.2).
    duration : float, optional
        As for :func:`identify_engine`.
    delay, in_place : bool
        As for :func:`identify_engine` (without ``in_place`` all steps share one scratch
        session).

    Returns
    -------
    list of EngineFit
        In the order of ``steps``.
    """
    th0 = [op.controls["throttle"][i] for i in range(session.n_engines)]
    lo, hi = -min(th0), 1.0 - max(th0)
    work = session if in_place else scratch_session(session, op)
    # one scratch session for all steps: each step returns the engine to the trim in place
    return [
        identify_engine(work, op, step=s, duration=duration, delay=delay, in_place=True)
        for s in steps
        if s != 0 and lo <= s <= hi
    ]


# =============================================================================================
# Engine models as JSBSim flies them: propeller speed, turbine spool facts, governed refusal
# =============================================================================================
#: The engine models linval realises (``EngineModel.model``).
MODEL_LAG = "first-order lag"
