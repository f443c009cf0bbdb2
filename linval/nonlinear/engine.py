"""Engine thrust lag identification: ``τ(s)/ε(s) = kτ / (1 + s Tτ)`` from JSBSim itself.

:func:`identify_engine` freezes the airframe at the trim (``simulation/models/FGPropagate/
enabled = 0``: the states stop moving but every other model still runs, so the engines keep
seeing the trim airspeed and altitude; ``forces/hold-down`` would zero the airspeed), steps
every throttle by the same amount, records the total thrust change and fits a first-order lag
(optionally with a dead time) by least squares. It then steps the throttle back, waits for the
engine to return, and restores the trimmed airframe.

JSBSim's turbines move N2 towards its target at a constant *rate* (a ramp, faster down than
up), so ``kτ`` and ``Tτ`` depend on the step's size and sign: :func:`engine_sweep` measures
that dependence rather than hiding it (docs/linearize.md has the numbers). Piston engines with
propellers respond as a genuine lag (manifold pressure and propeller inertia).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from linval.condition import OperatingPoint
from linval.errors import ConfigError, LinvalError
from linval.nonlinear.lateral import _ACC6
from linval.nonlinear.lateral import _ROW as _ROW6  # the row of each acceleration in _ACC6
from linval.nonlinear.linearize import _ACC, ensure_at_trim, scratch_session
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
#: Without a given duration, record until the thrust has changed by less than
#: SETTLE_RTOL·|Δτ| over the last SETTLE_WINDOW seconds (at least MIN_DURATION, at most
#: MAX_DURATION). 1e-4 of the change is far below any fit residual seen (≥ 0.1 %); the window
#: is a third of the slowest lag seen (c172p, 1.5 s), whose change over it is then ~0.3 of
#: what is left, so stopping leaves < 3e-4 of Δτ unrecorded.
SETTLE_RTOL: float = 1e-4
SETTLE_WINDOW: float = 0.5
#: ... and at least TAIL_FACTOR times the time the thrust took to reach 63 % of its current
#: change: a first-order lag seen for 10 T is within e⁻¹⁰ of its final value, and the fit
#: then weighs rise and tail as for a lag (a shorter tail let the c172p's S-shaped response
#: pull k_tau 9 % above the settled change; at 10·t63 it is within 2 %).
TAIL_FACTOR: float = 10.0
MIN_DURATION: float = 1.0
MAX_DURATION: float = 60.0
#: Settling tolerance when stepping back to the trim throttle: tighter, because what is left
#: of the step stays in the trim (piston lag: ~1e-7 of Δτ costs ~20 s of simulated time,
#: ~25 ms, and leaves u̇ within ~1e-8 ft/s² of the trim's).
RESTORE_RTOL: float = 1e-7

#: Frames run at the trim throttle, airframe frozen, before the step. Measured trap: in the
#: first frame after a trim (or run_ic) JSBSim's turbines still jump straight to the N2 of the
#: commanded throttle (their trim behaviour), so a step in that frame looks instantaneous
#: (A4: Tτ = 0.0004 s instead of 0.1 s for a 10 % step). One frame clears it; 2 for margin.
PRE_FRAMES: int = 2

#: Below this normalised fit [%], or with a gain of the wrong sign, the first-order model does
#: not describe the engine (DHC6: its governed propellers first lose thrust, then recover).
#: Turbine ramps fit at ~80 %, piston lags at ~82 % (93 % with a delay).
ADEQUATE_FIT_PERCENT: float = 50.0

_FREEZE = "simulation/models/FGPropagate/enabled"
_FUEL_FREEZE = "propulsion/fuel_freeze"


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
        from scipy.optimize import least_squares  # here: scipy.optimize costs ~0.4 s to import

        p0 = [k0, T0, 0.0]
        sol = least_squares(
            residual,
            p0,
            bounds=([-np.inf, dt * 1e-3, 0.0], [np.inf, np.inf, float(t[-1])]),
            x_scale="jac",
        )
        x = sol.x
    else:
        from linval.nonlinear._lagfit import fit_lag

        x = fit_lag(t, y, step, T_min=dt * 1e-3)
    res = residual(x)
    spread = np.linalg.norm(y - y.mean())
    fit = 100.0 * (1.0 - np.linalg.norm(res) / spread) if spread > 0 else float("nan")
    k, T = float(x[0]), float(x[1])
    d = float(x[2]) if delay else 0.0
    return k, T, d, float(np.sqrt(np.mean(res**2))), float(fit)


def _engine_kind(session: Session) -> str:
    kinds = sorted({e.kind for e in session.engines})
    return "+".join(kinds) if kinds else "none"


def _throttle_nodes(session: Session) -> list:
    return [session.node(f"fcs/throttle-cmd-norm[{i}]") for i in range(session.n_engines)]


def _thrust_props(session: Session) -> list[str]:
    return [f"propulsion/engine[{i}]/thrust-lbs" for i in range(session.n_engines)]


def _thrust_reader(session: Session):
    nodes = [session.node(p) for p in _thrust_props(session)]
    return lambda: sum(n.get_double_value() for n in nodes)


def _fly_reads(session: Session, props: list[str], n: int) -> np.ndarray:
    """Run ``n`` frames and read ``props`` after each: an array ``(n, len(props))``.

    The frames are flown by the flights' recording loop (:func:`linval.nonlinear.fly._stepper`),
    not by a Python loop around ``run()`` and the reads: the same calls and values, and less a
    frame (A4: 1.7 µs on the engine identification with the C loop since removed; 0.75 µs with
    the generated Python loop, five reads a frame, measured after the removal).
    """
    from linval.nonlinear.fly import _stepper

    if n <= 0:
        return np.zeros((0, len(props)))
    buf = bytearray(8 * len(props) * (n + 1))  # sample r (after r frames) at row r
    _stepper(session, (), props, 1, True)(1, n + 1, buf)
    return np.frombuffer(buf, dtype=np.float64).reshape(n + 1, len(props))[1:]


def _thrust_sum(reads: np.ndarray) -> np.ndarray:
    """The engines' thrusts (columns, in engine order) summed as :func:`_thrust_reader`'s
    ``sum()`` sums them: from the integer 0 (so -0.0 becomes 0.0), left to right."""
    total = np.zeros(reads.shape[0])
    for j in range(reads.shape[1]):
        total = total + reads[:, j]
    return total


def _fly_frames(session: Session, n: int) -> np.ndarray:
    """Run ``n`` frames: the total thrust after each [lbf], as :func:`_thrust_reader` sums it
    (the same bits), flown by the recording loop (:func:`_fly_reads`; without engines the
    frames still run, and the thrust is 0)."""
    return _thrust_sum(_fly_reads(session, _thrust_props(session), n))


def _run_until_settled(
    session: Session,
    thrust,
    base: float,
    duration: float | None,
    scale: float = 0.0,
    rtol: float = SETTLE_RTOL,
    min_duration: float = MIN_DURATION,
) -> np.ndarray:
    """Run frames recording ``thrust() − base`` until settled (or for ``duration`` [s]).

    Settled: the last :data:`SETTLE_WINDOW` changed it by at most
    ``rtol · max(scale, max |thrust − base|)`` [lbf].
    """
    dt = session.dt
    window = max(round(SETTLE_WINDOW / dt), 1)
    if duration is not None:
        n_max = n_min = round(duration / dt)
    else:
        n_min, n_max = round(min_duration / dt), round(MAX_DURATION / dt)
    y = np.empty(n_max + 1)
    y[0] = thrust() - base
    peak = abs(float(y[0]))
    k = 0
    while k < n_max:
        # the frames up to the next settling check (a whole number of windows) or the end
        end = min(n_max, (k // window + 1) * window)
        part = _fly_frames(session, end - k) - base
        y[k + 1 : end + 1] = part
        # the running maximum, NaN skipped as max(peak, nan) skips it
        peak = max(peak, float(np.fmax.reduce(np.abs(part))))
        k = end
        if duration is None and k >= n_min and k % window == 0:
            change = abs(y[k] - y[k - window])
            if change <= rtol * max(scale, peak, 1e-9) and k >= TAIL_FACTOR * _k63(y[: k + 1]):
                break
    return y[: k + 1].copy()


def _k63(y: list[float]) -> int:
    """Frames the record took to first cover 63 % of its change so far."""
    arr = np.abs(np.asarray(y) - y[0])
    if arr[-1] == 0:
        return 0
    return int(np.argmax(arr >= (1 - math.exp(-1)) * arr[-1]))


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
        a scratch session trimmed at ``op`` (5-20 ms).
    op : OperatingPoint
    step : float
        Throttle step applied to every engine [normalised]; the trim throttle plus the step
        must stay within 0..1.
    duration : float, optional
        Record this long [s]; default until the thrust settles (see :data:`SETTLE_RTOL`).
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
    throttles = _throttle_nodes(session)
    thrust = _thrust_reader(session)
    acc_nodes = [session.node(p) for p in _ACC]
    # propulsion/fuel_freeze always reads 0 (JSBSim ties only its setter), so what to restore
    # comes from the condition, which the trim wrote
    fuel = (1.0 if op.condition.fuel_freeze else 0.0) if session.has(_FUEL_FREEZE) else None
    T_e = thrust()
    session.set(_FREEZE, 0.0)
    session.set_if_present(_FUEL_FREEZE, 1.0)  # mass, c.g. and inertia stay at the trim's
    y = np.zeros(1)
    try:
        session.run_frames(PRE_FRAMES)
        T_e = thrust()
        a0 = np.array([n.get_double_value() for n in acc_nodes])
        for n, v in zip(throttles, th0, strict=True):
            n.set_double_value(v + step)
        y = _run_until_settled(session, thrust, T_e, duration)
        a1 = np.array([n.get_double_value() for n in acc_nodes])
    finally:
        for n, v in zip(throttles, th0, strict=True):
            n.set_double_value(v)
        try:
            if in_place:
                _run_until_settled(
                    session,
                    thrust,
                    T_e,
                    None,
                    scale=abs(y[-1]),
                    rtol=RESTORE_RTOL,
                    min_duration=SETTLE_WINDOW,
                )
        finally:
            session.set(_FREEZE, 1.0)
            if fuel is not None:
                session.set(_FUEL_FREEZE, fuel)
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
        kind=_engine_kind(session),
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
MODEL_PROPELLER = "propeller speed"
MODEL_SPOOL = "turbine spool"

#: Identification of the propeller-speed model: each input is flown at ± this amplitude with
#: the airframe frozen and the odd part ``(y(+a) − y(−a))/2`` is regressed, so quadratic terms
#: cancel (c172p: the regression residual falls from 2 % to 1e-5 of the signal). Throttle
#: [normalised], body speeds as a fraction of V0, pitch rate [rad/s], height [ft].
PROP_ID_THROTTLE: float = 0.002
PROP_ID_SPEED_REL: float = 1e-3
PROP_ID_Q: float = 1e-3
PROP_ID_HEIGHT_FT: float = 20.0
#: Record length [s]: the slowest engine root seen (c172p ≈ −1.2 ± 0.55j 1/s, manifold lag 1 s)
#: has decayed by e⁻²·⁴ in 2 s; the regression needs excitation, not a settled tail.
PROP_ID_DURATION: float = 2.0
#: Above this relative residual the regression does not describe the engine as LTI in the
#: assumed states (a boosted engine, a governor): refuse rather than use it.
PROP_ID_MAX_RESIDUAL: float = 1e-3

#: Throttle steps of the turbine describing-function curve T_τ(a) [normalised].
SPOOL_STEPS: tuple[float, ...] = (0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1)
#: Step used to measure the spool's thrust rate limits [normalised]: large enough for a ramp
#: of many frames (A4: 5 % ramps for ~0.12 s).
SPOOL_RATE_STEP: float = 0.05
#: ... recorded this long [s]: the slowest such ramp seen (737, 24 klbf per unit throttle at
#: ~4 klbf/s) lasts 0.3 s, and thrust ∝ N2² makes the rate largest at the ramp's end.
SPOOL_RATE_DURATION: float = 0.6

_PISTON_STATES = ("rpm", "map")
_RPM = "propulsion/engine[{i}]/propeller-rpm"
_MAP = "propulsion/engine[{i}]/map-inhg"
_BLADE = "propulsion/engine[{i}]/blade-angle"


class EngineModelError(LinvalError):
    """linval has no honest linear model of this engine (the reason says why)."""


@dataclass(frozen=True)
class PropellerInfo:
    """A propeller's pitch and speed range, from its XML file.

    Parameters
    ----------
    file : str
    min_pitch, max_pitch : float
        Blade angle range [deg]; equal for a fixed-pitch propeller.
    min_rpm, max_rpm : float
        Governed speed range [rpm]; equal (or absent, 0) unless the propeller is
        constant-speed.
    """

    file: str
    min_pitch: float
    max_pitch: float
    min_rpm: float
    max_rpm: float

    @property
    def fixed_pitch(self) -> bool:
        return self.min_pitch == self.max_pitch

    @property
    def governed(self) -> bool:
        """True for a constant-speed propeller (JSBSim moves the pitch to hold an rpm)."""
        return not self.fixed_pitch and self.min_rpm != self.max_rpm


def propeller_info(session: Session, index: int) -> PropellerInfo | None:
    """The propeller of engine ``index`` as its XML describes it, or None if not a propeller."""
    import xml.etree.ElementTree as ET
    from pathlib import Path

    from linval.nonlinear.catalogue import _find_file, _search_dirs

    eng = session.engines[index]
    if not eng.propeller:
        return None
    info = session.info
    path = _find_file(
        eng.thruster, _search_dirs(Path(info.path), info.based_on, "Engines", "engine")
    )
    if path is None:
        return None
    root = ET.parse(path).getroot()

    def num(tag: str) -> float:
        text = root.findtext(tag)
        return float(text) if text is not None and text.strip() else 0.0

    return PropellerInfo(
        eng.thruster, num("minpitch"), num("maxpitch"), num("minrpm"), num("maxrpm")
    )


@dataclass(frozen=True, eq=False)
class PropellerSpeedFit:
    """The propeller-speed engine model, linearised from JSBSim's engine and propeller.

    ``ẋ_e = A x_e + b ε + E [u, w, q, h]ᵀ``, ``[u̇, ẇ, q̇] += K x_e``, ``τ = c_τ · x_e`` with
    ``x_e`` the propeller speed Ω [rpm] and, for a piston engine, the manifold pressure
    ``map`` [inHg] (JSBSim's manifold lag). Rows of ``A, b, E`` are the torque balance
    ``I_p Ω̇ = Q_engine − Q_prop`` (divided by ``I_p``, in rpm/s) and the manifold lag.

    Parameters
    ----------
    states : tuple of str
        ``("rpm", "map")`` or ``("rpm",)``.
    units : dict
    A : ndarray (n, n)
        [1/s] (off-diagonal: rpm/s per inHg, inHg/s per rpm).
    b : ndarray (n,)
        Throttle column [state unit/s per unit throttle].
    E : ndarray (n, 4)
        ``u, w`` [state unit/s per ft/s], ``q`` [state unit/s per rad/s] and ``h`` [state
        unit/s per ft] columns (JSBSim's propeller sees the axial speed at its own location,
        ``u + q z_p``).
    K : ndarray (3, n)
        Airframe accelerations ``u̇, ẇ`` [ft/s²] and ``q̇`` [rad/s²] per state unit (thrust,
        and slipstream where the aerodynamics read the propeller).
    c_tau : ndarray (n,)
        Total thrust per state unit [lbf/rpm, lbf/inHg].
    thrust_uwqh : ndarray (4,)
        Thrust per ``u, w`` [lbf/(ft/s)], ``q`` [lbf/(rad/s)] and ``h`` [lbf/ft] at fixed
        engine state.
    accel_uwqh : ndarray (3, 4)
        Airframe accelerations per ``u, w, q, h`` at fixed engine state, from the same runs
        (the airframe derivatives, a cross-check of the linearisation).
    residual : float
        Relative RMS residual of the regression (odd parts, all records) [1].
    x_e : dict
        Trim values of the states.
    amplitudes : dict
        Throttle [1], u and w [ft/s], h [ft] amplitudes flown.
    dt : float
        Time step of the identification [s].
    n_engines : int
        Engines lumped into the model (identical engines, symmetric throttle: the states
        are engine 0's, the thrust and accelerations those of all engines together).
    K_lat : ndarray (3, n), optional
        ``v̇`` [ft/s²] and ``ṗ, ṙ`` [rad/s²] per state unit: the propeller's torque reaction
        ``−sense·P/Ω`` (through the engine power, hence the manifold-pressure column) and the
        thrust's yawing and rolling arms (P-factor shifts the thrust line with α).
    b_lat : ndarray (3,), optional
        Direct throttle terms of ``v̇, ṗ, ṙ`` [per unit throttle] (an electric engine's power
        follows the throttle within the frame; ~0 for a piston engine).
    accel_lat_uwqh : ndarray (3, 4), optional
        ``v̇, ṗ, ṙ`` per ``u, w, q, h`` at fixed engine state (a cross-check of the 6-DoF
        linearisation; its h column is the torque's density dependence).
    """

    states: tuple[str, ...]
    units: dict
    A: np.ndarray
    b: np.ndarray
    E: np.ndarray
    K: np.ndarray
    c_tau: np.ndarray
    thrust_uwqh: np.ndarray
    accel_uwqh: np.ndarray
    residual: float
    x_e: dict
    amplitudes: dict
    dt: float
    n_engines: int = 1
    K_lat: np.ndarray | None = None
    b_lat: np.ndarray | None = None
    accel_lat_uwqh: np.ndarray | None = None

    @property
    def K6(self) -> np.ndarray:
        """``K`` of all six body accelerations, rows ``u̇, v̇, ẇ, ṗ, q̇, ṙ`` (the lateral rows
        zero when they were not identified)."""
        K6 = np.zeros((6, len(self.states)))
        K6[[_ROW6["u"], _ROW6["w"], _ROW6["q"]]] = self.K
        if self.K_lat is not None:
            K6[[_ROW6["v"], _ROW6["p"], _ROW6["r"]]] = self.K_lat
        return K6

    @property
    def eigenvalues(self) -> np.ndarray:
        """Roots of the engine alone, airframe frozen [1/s]."""
        return np.linalg.eigvals(self.A)

    @property
    def k_tau(self) -> float:
        """Settled thrust change per unit throttle, airframe frozen [lbf]: ``−c_τ A⁻¹ b``."""
        return float(-self.c_tau @ np.linalg.solve(self.A, self.b))

    @property
    def rpm_per_throttle(self) -> float:
        """Settled propeller speed change per unit throttle, airframe frozen [rpm]."""
        return float(-np.linalg.solve(self.A, self.b)[0])

    @property
    def rpm_per_speed(self) -> float:
        """Settled propeller speed change per ft/s of u, airframe frozen [rpm/(ft/s)]."""
        return float(-np.linalg.solve(self.A, self.E[:, 0])[0])

    def step_thrust(self, time, step: float) -> np.ndarray:
        """Thrust change after a throttle ``step`` at ``t = 0``, airframe frozen [lbf], sampled
        as JSBSim records it (the thrust of frame k comes from the rpm after frame k − 1)."""
        from scipy.linalg import expm

        t = np.asarray(time, dtype=float)
        dt = float(t[1] - t[0]) if t.size > 1 else self.dt
        n = self.A.shape[0]
        M = np.zeros((n + 1, n + 1))
        M[:n, :n], M[:n, n] = self.A * dt, self.b * step * dt
        F = expm(M)
        x = np.zeros(n)
        out = np.zeros(t.size)
        for k in range(1, t.size):
            out[k] = self.c_tau @ x
            x = F[:n, :n] @ x + F[:n, n]
        return out

    def to_dict(self) -> dict:
        """JSON-ready."""
        return {
            "states": list(self.states),
            "units": dict(self.units),
            "A": self.A.tolist(),
            "b": self.b.tolist(),
            "E": self.E.tolist(),
            "K": self.K.tolist(),
            "c_tau": self.c_tau.tolist(),
            "thrust_uwqh": self.thrust_uwqh.tolist(),
            "accel_uwqh": self.accel_uwqh.tolist(),
            "residual": self.residual,
            "x_e": dict(self.x_e),
            "amplitudes": dict(self.amplitudes),
            "dt": self.dt,
            "n_engines": self.n_engines,
            "k_tau": self.k_tau,
            "K_lat": None if self.K_lat is None else self.K_lat.tolist(),
            "b_lat": None if self.b_lat is None else self.b_lat.tolist(),
            "rpm_per_throttle": self.rpm_per_throttle,
            "rpm_per_speed": self.rpm_per_speed,
            "eigenvalues": [[float(z.real), float(z.imag)] for z in self.eigenvalues],
        }


def identify_propeller_speed(
    session: Session,
    op: OperatingPoint,
    *,
    throttle: float = PROP_ID_THROTTLE,
    speed_rel: float = PROP_ID_SPEED_REL,
    height_ft: float = PROP_ID_HEIGHT_FT,
    duration: float = PROP_ID_DURATION,
) -> PropellerSpeedFit:
    """Linearise the engine and propeller of a fixed-pitch propeller aircraft.

    The airframe is frozen at the trim (``FGPropagate`` off) and, one at a time, the throttle
    is stepped or the airspeed, pitch rate and height the engine sees offset (``u, w, q, h``
    written as initial
    conditions, evaluated with ``run_ic`` and then held), each by ±a; the engine states,
    total thrust and the airframe's accelerations are recorded every frame for ``duration``.
    The odd parts are regressed frame by frame in JSBSim's own order within a frame —
    manifold pressure first (from the previous rpm), then the power, thrust and
    accelerations from the previous rpm, then the rpm from the new manifold pressure — so
    the coefficients are those of the continuous model that JSBSim's frame discretises, not
    of the frame map (no O(dt) bias).

    Parameters
    ----------
    session : Session
        Of ``op``'s aircraft; a scratch session trimmed at ``op`` does the work.
    op : OperatingPoint
    throttle, speed_rel, height_ft : float
        Amplitudes [normalised, fraction of V0, ft].
    duration : float
        Record length [s].

    Returns
    -------
    PropellerSpeedFit

    Raises
    ------
    EngineModelError
        If an engine is not a piston or electric engine with a fixed-pitch propeller, or the
        regression leaves more than :data:`PROP_ID_MAX_RESIDUAL` unexplained.
    """
    from linval.nonlinear.linearize import TrimSnapshot

    check_propeller_model(session)
    n = session.n_engines
    piston = all(e.kind == "piston" for e in session.engines)
    dt = float(op.dt or session.dt)  # what scratch_session integrates at
    states = _PISTON_STATES if piston else ("rpm",)
    th0 = [float(v) for v in op.controls["throttle"]]
    if max(th0) + throttle > 1.0 or min(th0) - throttle < 0.0:
        throttle = 0.5 * min(1.0 - max(th0), min(th0))
    dv = speed_rel * op.V0
    amps = {"epsilon": throttle, "u": dv, "w": dv, "q": PROP_ID_Q, "h": height_ft}
    ics = {"u": "ic/u-fps", "w": "ic/w-fps", "q": "ic/q-rad_sec", "h": "ic/h-sl-ft"}
    frames = max(round(duration / dt), 10)
    x_e: dict[str, float] = {}

    def record(sign: float) -> tuple[np.ndarray, np.ndarray]:
        """One frozen-airframe record with the inputs switched on one after another (each
        held for ``frames``): throttle, then u, w, q and h offsets added in turn (written as
        initial conditions and evaluated by ``run_ic``, which keeps the engine's state).
        Returns the samples and the input vector applied in each frame."""
        # a fresh trimmed instance (a clone and a trim): the engine starts exactly at the trim
        w = scratch_session(session, op)
        xnodes = [w.node(_RPM.format(i=0))] + ([w.node(_MAP.format(i=0))] if piston else [])
        x_e.update({s: float(x.get_double_value()) for s, x in zip(states, xnodes, strict=True)})
        thrust = _thrust_reader(w)
        acc_nodes = [w.node(p) for p in _ACC6]  # u̇ v̇ ẇ ṗ q̇ ṙ: the torque rolls and yaws
        w.set_if_present(_FUEL_FREEZE, 1.0)
        snap = TrimSnapshot(w)
        total = frames * len(amps)
        rows = np.empty((total + 1, len(states) + 1 + len(_ACC6)))
        v = np.zeros((total + 1, len(amps)))
        props = (
            [_RPM.format(i=0)]
            + ([_MAP.format(i=0)] if piston else [])
            + _thrust_props(w)
            + list(_ACC6)
        )
        n_thrust = w.n_engines
        offsets: dict[str, float] = {}
        snap.evaluate()

        def read(k):
            rows[k, : len(states)] = [x.get_double_value() for x in xnodes]
            rows[k, len(states)] = thrust()
            rows[k, len(states) + 1 :] = [m.get_double_value() for m in acc_nodes]

        read(0)
        try:
            k = 0
            for j, (name, a) in enumerate(amps.items()):
                if name == "epsilon":
                    for node, th in zip(_throttle_nodes(w), th0, strict=True):
                        node.set_double_value(th + sign * a)
                else:
                    offsets[ics[name]] = sign * a
                    w.set(_FREEZE, 1.0)
                    snap.evaluate(offsets)
                w.set(_FREEZE, 0.0)
                # the frames flown by the flights' recording loop, each read after its run()
                # as read() reads (the thrust summed from 0 in engine order, as thrust() sums)
                got = _fly_reads(w, props, frames)
                rows[k + 1 : k + frames + 1, : len(states)] = got[:, : len(states)]
                rows[k + 1 : k + frames + 1, len(states)] = _thrust_sum(
                    got[:, len(states) : len(states) + n_thrust]
                )
                rows[k + 1 : k + frames + 1, len(states) + 1 :] = got[:, len(states) + n_thrust :]
                v[k + 1 : k + frames + 1] = v[k]
                v[k + 1 : k + frames + 1, j] = sign * a
                k += frames
        finally:
            for node, th in zip(_throttle_nodes(w), th0, strict=True):
                node.set_double_value(th)
            w.set(_FREEZE, 1.0)
        return rows, v

    (rp, vp), (rm, _) = record(1.0), record(-1.0)
    r = (rp - rm) / 2.0  # the odd part: quadratic terms cancel
    v = vp
    ne = len(states)
    # regressors per frame k ≥ 1: previous states, this frame's map (for the rpm row) and
    # the inputs applied in the frame
    drivers = list(amps)
    prev, cur, vk = r[:-1, :ne], r[1:, :ne], v[1:]
    if piston:
        reg_rpm = [np.column_stack([prev[:, 0], cur[:, 1], vk])]
        reg_map = [np.column_stack([prev, vk])]
        d_map = [(cur[:, 1] - prev[:, 1]) / dt]
    else:
        reg_rpm = [np.column_stack([prev[:, 0], vk])]
    d_rpm = [(cur[:, 0] - prev[:, 0]) / dt]
    reg_out = [np.column_stack([prev[:, 0], vk])]
    # thrust, u̇, ẇ, q̇ (from the previous rpm), and v̇, ṗ, ṙ: the propeller's torque reaction
    # −sense·P/Ω reads this frame's engine power, so the lateral rows regress on this frame's
    # manifold pressure too (the rpm row's regressors); their ε column is a direct term
    acc = r[1:, ne + 1 :]
    out = [np.column_stack([r[1:, ne], acc[:, [_ROW6["u"], _ROW6["w"], _ROW6["q"]]]])]
    out_lat = [acc[:, [_ROW6["v"], _ROW6["p"], _ROW6["r"]]]]
    reg_lat = reg_rpm
    res_sq, tot_sq = 0.0, 0.0

    def lsq(X, y, judged=True):
        nonlocal res_sq, tot_sq
        X, y = np.vstack(X), np.concatenate(y) if y[0].ndim == 1 else np.vstack(y)
        scale = np.max(np.abs(X), axis=0)
        scale[scale == 0] = 1.0
        coef = np.linalg.lstsq(X / scale, y, rcond=None)[0]
        coef = (coef.T / scale).T
        if judged:
            fit = X @ coef
            res_sq += float(np.sum((fit - y) ** 2 / np.maximum(np.sum(y**2, axis=0), 1e-300)))
            tot_sq += 1.0 if y.ndim == 1 else y.shape[1]
        return coef

    from linval._blas import single_thread

    with single_thread():  # small least squares: a multi-threaded BLAS only spins (36 ms each)
        c_rpm = lsq(reg_rpm, d_rpm)
        c_out = lsq(reg_out, out)  # (1 + 5, 4): rows rpm, eps, u, w, q, h; cols T, u̇, ẇ, q̇
        # not judged: without propeller sense (or torque) these rows are round-off;
        # rows rpm[, map], eps, u, w, q, h; cols v̇, ṗ, ṙ
        c_lat = lsq(reg_lat, out_lat, judged=False)
        c_map = lsq(reg_map, d_map) if piston else None
    A = np.zeros((ne, ne))
    Bv = np.zeros((ne, len(drivers)))
    A[0, 0] = c_rpm[0]
    if piston:
        A[0, 1] = c_rpm[1]
        Bv[0] = c_rpm[2:]
        A[1] = c_map[:2]
        Bv[1] = c_map[2:]
    else:
        Bv[0] = c_rpm[1:]
    residual = math.sqrt(res_sq / tot_sq)
    if not residual <= PROP_ID_MAX_RESIDUAL:
        raise EngineModelError(
            f"{session.name}: the engine and propeller do not behave as a linear system in "
            f"{', '.join(states)} (regression residual {100 * residual:.2g} % of the signal, "
            f"limit {100 * PROP_ID_MAX_RESIDUAL:.2g} %); linval has no propeller-speed model "
            "for it"
        )
    K = np.zeros((3, ne))
    K[:, 0] = c_out[0, 1:]
    K_lat = c_lat[:ne].T.copy()  # (3, ne): v̇, ṗ, ṙ per rpm[, map]
    c_tau = np.zeros(ne)
    c_tau[0] = c_out[0, 0]
    units = {"rpm": "rpm", "map": "inHg"}
    return PropellerSpeedFit(
        states=states,
        units={s: units[s] for s in states},
        A=A,
        b=Bv[:, 0].copy(),
        E=Bv[:, 1:].copy(),
        K=K,
        c_tau=c_tau,
        thrust_uwqh=c_out[2:, 0].copy(),
        accel_uwqh=c_out[2:, 1:].T.copy(),
        residual=residual,
        x_e=x_e,
        amplitudes=amps,
        dt=dt,
        n_engines=n,
        K_lat=K_lat,
        b_lat=c_lat[ne].copy(),
        accel_lat_uwqh=c_lat[ne + 1 :].T.copy(),
    )


def torque_couples_axes(session: Session, engine: EngineModel) -> bool:
    """True when the propeller-speed engine's torque couples the lateral motion into the
    longitudinal one: some propeller turns with ``propeller-sense`` ≠ 0 (JSBSim multiplies the
    torque reaction, gyroscopic moment and P-factor by it). A throttle input then rolls and
    yaws the aeroplane, and the gyroscopic moment ``(p, q, r) × I_p Ω`` pitches it; linval
    validates such an aircraft with the 6-DoF model (docs/linearize.md)."""
    if getattr(engine, "propeller", None) is None:
        return False
    return any(
        session.get(f"propulsion/engine[{i}]/propeller-sense") != 0
        for i in range(session.n_engines)
        if session.has(f"propulsion/engine[{i}]/propeller-sense")
    )


def check_propeller_model(session: Session) -> None:
    """Refuse, with the reason, an engine the propeller-speed model does not describe.

    Raises
    ------
    EngineModelError
        For a constant-speed (governed) propeller, a turboprop, or an engine kind other than
        piston or electric. A variable-pitch propeller without a governor holds the pitch its
        lever sets (JSBSim: ``min + (max − min) · advance``), a fixed pitch for this model.
    """
    for e in session.engines:
        if not e.propeller:
            raise EngineModelError(
                f"{session.name}: engine {e.index} ({e.kind}, thruster "
                f"{e.thruster!r}) has no propeller"
            )
        p = propeller_info(session, e.index)
        if p is not None and p.governed:
            raise EngineModelError(
                f"{session.name}: engine {e.index} drives a constant-speed propeller "
                f"({p.file}: blade angle {p.min_pitch:g}..{p.max_pitch:g} deg, governed to "
                f"{p.min_rpm:g}..{p.max_rpm:g} rpm). JSBSim's governor moves the blade angle "
                "by (rpm error)/10 deg every frame, an integral loop whose gain scales with "
                "1/dt, and the first-order thrust lag of such an engine has a gain of the wrong "
                "sign; linval has no linear model of it and refuses rather than validate a "
                "wrong one"
            )
        if e.kind not in ("piston", "electric"):
            raise EngineModelError(
                f"{session.name}: engine {e.index} is a {e.kind} engine driving a propeller; "
                "linval's propeller-speed model covers piston and electric engines with "
                "fixed-pitch propellers"
            )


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
    a few ms in place, against ~0.5 s with the curve): what :class:`linval.validation.validator.Validator`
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


@dataclass(frozen=True, eq=False)
class EngineModel:
    """The engine model linval validates with, and why it was chosen.

    The first-order fit (``lag``) is kept for every engine: its ``k_tau, T_tau`` remain the
    book's view and the summary columns. ``model`` says which component
    :func:`linval.validation.validator.validation_model` realises.

    Parameters
    ----------
    model : str
        :data:`MODEL_LAG`, :data:`MODEL_PROPELLER` or :data:`MODEL_SPOOL` (a turbine: the lag
        at small signal, or a static gain when the lag is shorter than a frame).
    lag : EngineFit
        The first-order fit at the small step.
    propeller : PropellerSpeedFit, optional
    spool : SpoolFacts, optional
    reason : str
        One line: why this model.
    """

    model: str
    lag: EngineFit
    propeller: PropellerSpeedFit | None = None
    spool: SpoolFacts | None = None
    reason: str = ""

    # the first-order fit's attributes, so that callers that knew EngineFit keep working
    def __getattr__(self, name):
        if name.startswith("__") or name in ("model", "lag", "propeller", "spool", "reason"):
            raise AttributeError(name)
        return getattr(self.lag, name)

    @property
    def static_gain(self) -> bool:
        """True when the realised thrust lag is shorter than a frame (turbines at small
        signal): the model is then a static gain — lag not resolved at dt."""
        return self.model != MODEL_PROPELLER and not self.lag.resolved

    @property
    def states(self) -> tuple[str, ...]:
        """The engine's states in the linear model."""
        return self.propeller.states if self.propeller is not None else ("tau",)

    def describe(self) -> str:
        """One line for consoles and reports."""
        lag = self.lag
        if self.model == MODEL_PROPELLER:
            p = self.propeller
            eig = ", ".join(_fmt_root(z) for z in _upper(p.eigenvalues))
            return (
                f"propeller speed: states {', '.join(p.states)}; roots {eig} 1/s; "
                f"k_tau {p.k_tau:.5g} lbf; {p.rpm_per_speed:.3g} rpm per ft/s; fit "
                f"{self.model_fit_percent:.1f} % at a {lag.step:g} throttle step"
            )
        if self.static_gain:
            text = (
                f"k_tau {lag.k_tau:.5g} lbf, static gain — lag not resolved at dt "
                f"({lag.dt:.4g} s; fit {lag.fit_percent:.1f} % at a {lag.step:g} step)"
            )
        else:
            text = (
                f"k_tau {lag.k_tau:.5g} lbf, T_tau {lag.T_tau:.4g} s (first-order fit "
                f"{lag.fit_percent:.1f} % at a {lag.step:g} throttle step)"
            )
        if self.spool is not None:
            s = self.spool
            text += (
                f"; spool rate limits +{s.rate_up:.4g} / −{s.rate_down:.4g} lbf/s, "
                f"ramp within one frame below a {s.within_frame_step:.3g} step"
            )
        return text

    def rise_time(self, step: float) -> float:
        """10–90 % rise time of the thrust after a throttle ``step``, airframe frozen [s], as
        JSBSim's engine produces it according to this model.

        Propeller speed: from the realised model. Turbine (with spool facts): the larger of
        the small-signal lag's ``ln 9 · T_τ`` and the ramp's ``0.8 k_τ |a| / R``, R the rate
        limit in the step's direction (the ramp dominates above :attr:`SpoolFacts.
        within_frame_step`). First-order lag: ``ln 9 · T_τ``.
        """
        lag = self.lag
        if self.propeller is not None:
            t = np.arange(0.0, MAX_DURATION, lag.dt)
            y = self.propeller.step_thrust(t, step)
            return float(_rise_time(t, y))
        small = math.log(9.0) * lag.T_tau
        if self.spool is not None:
            R = self.spool.rate_up if step * lag.k_tau > 0 else self.spool.rate_down
            if math.isfinite(R) and R > 0:
                return max(small, 0.8 * abs(lag.k_tau * step) / R)
        return small

    @property
    def model_fit_percent(self) -> float:
        """Normalised fit [%] of the realised model to the recorded throttle step of ``lag``
        (airframe frozen): the first-order fit's for a lag, the propeller-speed model's own
        prediction for that model."""
        if self.propeller is None:
            return self.lag.fit_percent
        y = self.lag.thrust
        pred = self.propeller.step_thrust(self.lag.time, self.lag.step)
        spread = np.linalg.norm(y - y.mean())
        return float(100.0 * (1.0 - np.linalg.norm(pred - y) / spread)) if spread else math.nan

    def to_dict(self) -> dict:
        """JSON-ready; the keys of :meth:`EngineFit.to_dict` plus the model's own."""
        d = self.lag.to_dict()
        d["model_fit_percent"] = self.model_fit_percent
        d["rise_time_10_90"] = self.rise_time(self.lag.step)
        d.update(
            {
                "model": self.model,
                "reason": self.reason,
                "states": list(self.states),
                "static_gain": self.static_gain,
                "description": self.describe(),
                "propeller": None if self.propeller is None else self.propeller.to_dict(),
                "spool": None if self.spool is None else self.spool.to_dict(),
            }
        )
        if self.static_gain:
            d["T_tau_display"] = "static gain — lag not resolved at dt"
        return d


def _rise_time(t: np.ndarray, y: np.ndarray) -> float:
    """10–90 % rise time of a step response ``y(t)`` towards its last value [s]."""
    final = float(y[-1])
    if final == 0:
        return math.nan
    r = np.asarray(y) / final
    return float(t[np.argmax(r >= 0.9)] - t[np.argmax(r >= 0.1)])


def _upper(z) -> list[complex]:
    z = [complex(v) for v in z]
    return sorted([v for v in z if v.imag >= 0], key=lambda v: v.real)


def _fmt_root(z: complex) -> str:
    return f"{z.real:.4g} ± {abs(z.imag):.4g}j" if z.imag else f"{z.real:.4g}"


def identify_engine_model(
    session: Session,
    op: OperatingPoint,
    *,
    step: float,
    spool: bool = True,
    curve: bool = True,
    in_place: bool = False,
) -> EngineModel:
    """Choose and identify the engine model of ``op`` (see :class:`EngineModel`).

    * piston or electric engines with fixed-pitch propellers: the propeller-speed model;
    * governed (constant-speed) propellers, turboprops: refused (:class:`EngineModelError`);
    * turbines: the small-signal lag plus (``spool``) the spool rate limits and T_τ(a);
    * anything else (rockets, mixed): the first-order lag.

    Parameters
    ----------
    step : float
        Throttle step of the first-order fit [normalised].
    spool, curve : bool
        For turbines: measure the spool rate limits, and the T_τ(a) curve too.
    in_place : bool
        Passed to :func:`identify_engine` (the other identifications use scratch sessions).
    """
    kinds = {e.kind for e in session.engines}
    if any(e.propeller for e in session.engines):
        check_propeller_model(session)
        lag = identify_engine(session, op, step=step, in_place=in_place)
        prop = identify_propeller_speed(session, op)
        return EngineModel(
            MODEL_PROPELLER,
            lag,
            propeller=prop,
            reason="fixed-pitch propeller: thrust follows propeller speed, "
            "which has its own torque-balance dynamics",
        )
    lag = identify_engine(session, op, step=step, in_place=in_place)
    if kinds == {"turbine"}:
        facts = (
            identify_spool(session, op, lag, steps=SPOOL_STEPS if curve else (), in_place=in_place)
            if spool
            else None
        )
        return EngineModel(
            MODEL_SPOOL,
            lag,
            spool=facts,
            reason="turbine: N2 seeks its target at a fixed rate; the small-"
            "signal tangent is the fastest lag",
        )
    return EngineModel(MODEL_LAG, lag, reason=f"{'+'.join(sorted(kinds))}: first-order lag")


def augmented_propeller_model(
    op: OperatingPoint, airframe, fit: PropellerSpeedFit, *, height: bool = True
):
    """The augmented model with the propeller-speed engine (states ``u, w, q, theta, h,
    rpm[, map]``; inputs ``eta, epsilon``; outputs ``u, w, alpha, q, theta, h, gamma, tau``
    and the engine states).

    A 6-DoF ``airframe`` (:func:`linval.nonlinear.lateral.linearize_axis` with ``axis="both"``:
    states ``v, p, r, phi[, psi]`` too, inputs ``xi, zeta`` too) gets the engine's lateral rows
    as well (:attr:`PropellerSpeedFit.K6`: the torque reaction through the engine power and
    the thrust's arms), so that a throttle input rolls and yaws the aeroplane and the
    airframe's cross terms (the propeller's gyroscopic moment, P-factor) bring that back into
    the longitudinal states; the lateral states stay in the model, not in its outputs.

    The airframe derivatives of :func:`linval.nonlinear.linearize.linearize` are taken with
    the engine state held (``run_ic`` keeps rpm and manifold pressure), which is what this
    model needs: the speed dependence of thrust at fixed Ω is in the airframe's ``x_u``, the
    rest comes through Ω. ``height=False`` drops the engine's density dependence (the E
    column of h), so that height stays Cook's pure integrator (``linearize --book``).
    """
    from linval.linear.augment import add_engine_states, add_gamma, add_height, add_output
    from linval.linear.model import LinearModel

    m = add_height(airframe)
    E = fit.E if height else np.column_stack([fit.E[:, :3], np.zeros(len(fit.states))])
    if "p" in airframe.states and fit.K_lat is not None:  # 6-DoF: the torque rolls and yaws
        rows = tuple(sorted(_ROW6, key=_ROW6.get))
        direct = np.zeros(6)
        direct[[_ROW6["v"], _ROW6["p"], _ROW6["r"]]] = fit.b_lat
        m = add_engine_states(
            m,
            fit.states,
            fit.A,
            fit.b,
            E,
            fit.K6,
            fit.c_tau,
            units=fit.units,
            kind=MODEL_PROPELLER,
            K_rows=rows,
            direct=direct,
        )
    else:
        m = add_engine_states(
            m, fit.states, fit.A, fit.b, E, fit.K, fit.c_tau, units=fit.units, kind=MODEL_PROPELLER
        )
    # the propeller's thrust at fixed rpm changes with q too (it sees u + q z_p); u, w and h
    # terms are added with the rest of JSBSim's coupling (linval.validation.validator)
    C = m.C
    C[m.output_index("tau"), m.state_index("q")] += fit.thrust_uwqh[2]
    m = m.with_matrices(C=C)
    alpha = np.zeros(len(m.states))
    alpha[m.state_index("u")] = -op.We / op.V0**2
    alpha[m.state_index("w")] = op.Ue / op.V0**2
    m = add_output(m, "alpha", alpha, unit="rad")
    m = add_gamma(m)
    order = ["u", "w", "alpha", "q", "theta", "h", "gamma", "tau", *fit.states]
    rows = [m.output_index(o) for o in order]
    return LinearModel.from_matrices(
        m.A,
        m.B,
        m.C[rows],
        m.D[rows],
        states=m.states,
        inputs=m.inputs,
        outputs=order,
        units=m.units,
        name=f"{op.label} (JSBSim, augmented, propeller speed)"
        if "p" not in m.states
        else f"{op.label} (JSBSim, 6-DoF augmented, propeller speed; the propeller's "
        "torque couples the axes)",
        condition={**m.condition, "engine": fit, "axes_coupled": "p" in m.states},
    )
