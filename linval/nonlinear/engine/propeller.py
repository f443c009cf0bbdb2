"""The propeller-speed engine model of a fixed-pitch propeller: engine states and their coupling.

A piston (or electric) engine turning a fixed-pitch propeller makes thrust from the propeller's
speed, which has its own torque-balance dynamics: the states are ``rpm`` (and the manifold
pressure ``map`` of a piston). :func:`identify_propeller_speed` linearises them from JSBSim
with the airframe frozen (:mod:`.frozen`): the throttle stepped and the airspeed, pitch rate
and height the engine sees offset, one at a time, both signs, the odd parts regressed frame by
frame in JSBSim's own order within a frame, so the coefficients are those of the continuous
model (:class:`PropellerSpeedFit`: ``ẋ_e = A x_e + b ε + E [u, w, q, h]ᵀ``, the airframe's
accelerations ``K x_e``, thrust ``c_τ · x_e``).

:func:`check_propeller_model` refuses what it does not describe — a constant-speed propeller
whose governor acts at the trim, a turboprop — with the reason measured at the trim; a
constant-speed propeller whose blade sits on a pitch stop at the trim, the governor pushing it
there (:class:`GovernorState`, :func:`governor_state`), is a fixed-pitch propeller for small
perturbations and gets this model. :func:`propeller_info` reads the propeller's pitch and speed
range from its XML (:class:`PropellerInfo`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from linval.condition import OperatingPoint
from linval.nonlinear.engine.frozen import (
    FREEZE,
    FUEL_FREEZE,
    EngineModelError,
    fly_reads,
    throttle_nodes,
    thrust_props,
    thrust_reader,
    thrust_sum,
)
from linval.nonlinear.lateral import (
    ACCEL_ROW as _ROW6,  # the row of each acceleration in ACCELERATIONS_6DOF
)
from linval.nonlinear.lateral import ACCELERATIONS_6DOF
from linval.nonlinear.linearize import scratch_session
from linval.nonlinear.session import Session

MODEL_PROPELLER = "propeller speed"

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

_PISTON_STATES = ("rpm", "map")
_RPM = "propulsion/engine[{i}]/propeller-rpm"
_MAP = "propulsion/engine[{i}]/map-inhg"
_BLADE = "propulsion/engine[{i}]/blade-angle"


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

    from linval.nonlinear.catalogue import find_file, search_dirs

    eng = session.engines[index]
    if not eng.propeller:
        return None
    info = session.info
    path = find_file(eng.thruster, search_dirs(Path(info.path), info.based_on, "Engines", "engine"))
    if path is None:
        return None
    root = ET.parse(path).getroot()

    def num(tag: str) -> float:
        text = root.findtext(tag)
        return float(text) if text is not None and text.strip() else 0.0

    return PropellerInfo(
        eng.thruster, num("minpitch"), num("maxpitch"), num("minrpm"), num("maxrpm")
    )


_ADVANCE = "fcs/advance-pos-norm[{i}]"
_CONSTANT_SPEED = "propulsion/engine[{i}]/constant-speed-mode"
#: JSBSim's ``FGPropeller`` moves a constant-speed propeller's blade only above this propeller
#: speed [rpm] ("the oil pump does not work" below it).
GOVERNOR_MIN_RPM: float = 200.0


@dataclass(frozen=True)
class GovernorState:
    """A constant-speed propeller's governor at the trim, as JSBSim's ``FGPropeller`` has it.

    Every frame the governor moves the blade by ``(rpm − rpm_set) · dt`` degrees, ``rpm_set =
    min_rpm + (max_rpm − min_rpm) · advance``, and clips it to the pitch stops. When the blade
    sits on the stop the governor pushes it towards (on the maximum-pitch stop with the
    propeller faster than ``rpm_set``, on the minimum-pitch stop slower), the governor cannot
    act: the blade angle is fixed while the propeller speed stays on that side of ``rpm_set``
    (:attr:`margin_rpm` away) — a fixed-pitch propeller for small perturbations.

    Parameters
    ----------
    index : int
        Engine index.
    file : str
        Propeller file.
    blade_deg : float
        Blade angle at the trim [deg].
    min_pitch, max_pitch : float
        Pitch stops [deg].
    rpm : float
        Propeller speed at the trim [rpm].
    rpm_set : float
        Speed the governor seeks [rpm].
    advance : float
        Propeller lever (``fcs/advance-pos-norm``) [normalised].
    constant_speed : bool
        JSBSim's ``constant-speed-mode`` (off: the pitch is set externally and held).
    """

    index: int
    file: str
    blade_deg: float
    min_pitch: float
    max_pitch: float
    rpm: float
    rpm_set: float
    advance: float
    constant_speed: bool = True

    @property
    def stop(self) -> str | None:
        """``"maximum"`` or ``"minimum"``: the pitch stop the blade sits on, if any."""
        if self.blade_deg >= self.max_pitch:
            return "maximum"
        if self.blade_deg <= self.min_pitch:
            return "minimum"
        return None

    @property
    def acts(self) -> bool:
        """True when the governor moves the blade at the trim (or would, after a small
        perturbation): the blade between its stops, or on a stop the governor pulls it off."""
        if not self.constant_speed or self.rpm <= GOVERNOR_MIN_RPM:
            return False
        if self.stop == "maximum":
            return not self.rpm > self.rpm_set
        if self.stop == "minimum":
            return not self.rpm < self.rpm_set
        return True

    @property
    def margin_rpm(self) -> float:
        """How far the propeller speed may move before the governor could act [rpm]."""
        return abs(self.rpm - self.rpm_set)

    def describe(self) -> str:
        """One phrase: what linval makes of this propeller."""
        if not self.constant_speed:
            return (
                f"variable pitch without its governor (constant-speed mode off; blade angle "
                f"{self.blade_deg:.4g}° held): modelled as fixed pitch"
            )
        if self.acts:
            return f"constant-speed, its governor acting at the trim ({self.observed()})"
        end = "max" if self.stop == "maximum" else "min"
        side = "above" if self.stop == "maximum" else "below"
        return (
            f"constant-speed, on its {self.stop}-pitch stop at the trim (blade angle "
            f"{self.blade_deg:.4g}° = {end}; {self.rpm:.0f} rpm, {self.margin_rpm:.0f} {side} "
            f"the governor's {self.rpm_set:.0f} rpm): modelled as fixed pitch"
        )

    def observed(self) -> str:
        """What was measured at the trim, in words."""
        where = (
            f"on its {self.stop}-pitch stop"
            if self.stop
            else f"between its stops {self.min_pitch:g}..{self.max_pitch:g}°"
        )
        rel = "above" if self.rpm > self.rpm_set else "below"
        text = (
            f"blade angle {self.blade_deg:.4g}° {where}; the propeller at {self.rpm:.0f} rpm, "
            f"{self.margin_rpm:.0f} rpm {rel} the {self.rpm_set:.0f} rpm the governor seeks "
            f"(advance {self.advance:.3g})"
        )
        if self.stop and self.acts:
            pull = "up" if self.rpm > self.rpm_set else "down"
            text += f": the governor moves the blade {pull} off the stop"
        return text

    def to_dict(self) -> dict:
        return {
            "engine": self.index,
            "file": self.file,
            "blade_deg": self.blade_deg,
            "min_pitch_deg": self.min_pitch,
            "max_pitch_deg": self.max_pitch,
            "rpm": self.rpm,
            "rpm_set": self.rpm_set,
            "advance": self.advance,
            "constant_speed": self.constant_speed,
            "stop": self.stop,
            "governor_acts": self.acts,
            "margin_rpm": self.margin_rpm,
            "description": self.describe(),
        }


def governor_state(session: Session, index: int) -> GovernorState | None:
    """The governor of engine ``index``'s constant-speed propeller as the session has it now
    (read at a trim, it says whether the governor can act there); None unless governed."""
    p = propeller_info(session, index)
    if p is None or not p.governed:
        return None
    adv = _ADVANCE.format(i=index)
    if not session.has(adv) and index == 0:
        adv = "fcs/advance-pos-norm"
    advance = float(session.get(adv)) if session.has(adv) else 0.0
    csm = _CONSTANT_SPEED.format(i=index)
    return GovernorState(
        index=index,
        file=p.file,
        blade_deg=float(session.get(_BLADE.format(i=index))),
        min_pitch=p.min_pitch,
        max_pitch=p.max_pitch,
        rpm=float(session.get(_RPM.format(i=index))),
        rpm_set=p.min_rpm + (p.max_rpm - p.min_rpm) * advance,
        advance=advance,
        constant_speed=bool(session.get(csm)) if session.has(csm) else True,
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
    governors : tuple of GovernorState
        The constant-speed propellers' governors at the trim, each on the pitch stop it
        pushes the blade onto (so the propeller is fixed pitch here); empty for fixed-pitch
        propellers.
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
    governors: tuple = ()

    @property
    def pitch(self) -> str:
        """The propeller's pitch in words: ``"fixed pitch"``, or a constant-speed propeller
        on its stop (:meth:`GovernorState.describe`)."""
        if not self.governors:
            return "fixed pitch"
        texts = list(dict.fromkeys(g.describe() for g in self.governors))
        if len(texts) == 1:
            return texts[0]
        return "; ".join(f"engine {g.index}: {g.describe()}" for g in self.governors)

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
            "pitch": self.pitch,
            "governors": [g.to_dict() for g in self.governors],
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
        If an engine is not a piston or electric engine with a fixed-pitch propeller (or a
        constant-speed one on the pitch stop its governor holds it on, at the trim and
        throughout the identification), or the regression leaves more than
        :data:`PROP_ID_MAX_RESIDUAL` unexplained.
    """
    from linval.nonlinear.linearize import TrimSnapshot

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
    governors: list[GovernorState] = []

    def record(sign: float) -> tuple[np.ndarray, np.ndarray]:
        """One frozen-airframe record with the inputs switched on one after another (each
        held for ``frames``): throttle, then u, w, q and h offsets added in turn (written as
        initial conditions and evaluated by ``run_ic``, which keeps the engine's state).
        Returns the samples and the input vector applied in each frame."""
        # a fresh trimmed instance (a clone and a trim): the engine starts exactly at the trim
        w = scratch_session(session, op)
        # a constant-speed propeller: only on the stop its governor holds it on at the trim
        governors[:] = check_propeller_model(w, at_trim=True)
        xnodes = [w.node(_RPM.format(i=0))] + ([w.node(_MAP.format(i=0))] if piston else [])
        x_e.update({s: float(x.get_double_value()) for s, x in zip(states, xnodes, strict=True)})
        thrust = thrust_reader(w)
        acc_nodes = [
            w.node(p) for p in ACCELERATIONS_6DOF
        ]  # u̇ v̇ ẇ ṗ q̇ ṙ: the torque rolls and yaws
        w.set_if_present(FUEL_FREEZE, 1.0)
        snap = TrimSnapshot(w)
        total = frames * len(amps)
        rows = np.empty((total + 1, len(states) + 1 + len(ACCELERATIONS_6DOF)))
        v = np.zeros((total + 1, len(amps)))
        props = (
            [_RPM.format(i=0)]
            + ([_MAP.format(i=0)] if piston else [])
            + thrust_props(w)
            + list(ACCELERATIONS_6DOF)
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
                    for node, th in zip(throttle_nodes(w), th0, strict=True):
                        node.set_double_value(th + sign * a)
                else:
                    offsets[ics[name]] = sign * a
                    w.set(FREEZE, 1.0)
                    snap.evaluate(offsets)
                w.set(FREEZE, 0.0)
                # the frames flown by the flights' recording loop, each read after its run()
                # as read() reads (the thrust summed from 0 in engine order, as thrust() sums)
                got = fly_reads(w, props, frames)
                rows[k + 1 : k + frames + 1, : len(states)] = got[:, : len(states)]
                rows[k + 1 : k + frames + 1, len(states)] = thrust_sum(
                    got[:, len(states) : len(states) + n_thrust]
                )
                rows[k + 1 : k + frames + 1, len(states) + 1 :] = got[:, len(states) + n_thrust :]
                v[k + 1 : k + frames + 1] = v[k]
                v[k + 1 : k + frames + 1, j] = sign * a
                k += frames
            _check_still_on_stop(w, governors)
        finally:
            for node, th in zip(throttle_nodes(w), th0, strict=True):
                node.set_double_value(th)
            w.set(FREEZE, 1.0)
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

    with single_thread():  # small least squares: a multi-threaded BLAS only spins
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
        governors=tuple(governors),
    )


def _check_still_on_stop(session: Session, governors) -> None:
    """Refuse if a governor moved its blade off the stop during the identification."""
    for g in governors:
        now = governor_state(session, g.index)
        if now is not None and now.blade_deg != g.blade_deg:
            raise EngineModelError(
                f"{session.name}: engine {g.index}'s constant-speed propeller left its "
                f"{g.stop}-pitch stop during the identification (blade angle "
                f"{g.blade_deg:.4g}° at the trim, {now.blade_deg:.4g}° after the throttle, "
                f"speed and height perturbations; {now.rpm:.0f} rpm against the governor's "
                f"{now.rpm_set:.0f}): its governor acts within the perturbations, and linval "
                "has no linear model of it"
            )


def check_propeller_model(session: Session, *, at_trim: bool = False) -> tuple:
    """Refuse, with the reason, an engine the propeller-speed model does not describe.

    Parameters
    ----------
    at_trim : bool
        The session sits at the trim the model is for: a constant-speed propeller is then
        judged by its governor there (:func:`governor_state`). Without it every
        constant-speed propeller is refused (whether its governor acts shows at a trim only).

    Returns
    -------
    tuple of GovernorState
        The constant-speed propellers' governors, each on the stop it holds the blade on (a
        fixed pitch for this model).

    Raises
    ------
    EngineModelError
        For a constant-speed propeller whose governor acts at the trim (blade angle between
        its stops, or on a stop the governor pulls it off; the message gives the blade angle,
        the propeller speed and the speed the governor seeks), for a turboprop, or for an
        engine kind other than piston or electric. A variable-pitch propeller without a
        governor holds the pitch its lever sets (JSBSim: ``min + (max − min) · advance``), a
        fixed pitch for this model.
    """
    governors = []
    for e in session.engines:
        if not e.propeller:
            raise EngineModelError(
                f"{session.name}: engine {e.index} ({e.kind}, thruster "
                f"{e.thruster!r}) has no propeller"
            )
        p = propeller_info(session, e.index)
        g = None
        if p is not None and p.governed:
            what = (
                f"{session.name}: engine {e.index} drives a constant-speed propeller "
                f"({p.file}: blade angle {p.min_pitch:g}..{p.max_pitch:g} deg, governed to "
                f"{p.min_rpm:g}..{p.max_rpm:g} rpm)"
            )
            if not at_trim:
                raise EngineModelError(
                    f"{what}; linval models it only where its blade sits on the pitch stop "
                    "the governor holds it on at the trim (then it is fixed pitch), which "
                    "shows at a trim only"
                )
            g = governor_state(session, e.index)
            if g is not None and g.acts:
                raise EngineModelError(
                    f"{what}, and at the trim its governor acts: {g.observed()}. JSBSim's "
                    "governor moves the blade by (rpm error) · dt degrees every frame, an "
                    "integral loop linval has no linear model of; it refuses rather than "
                    "validate the propeller as fixed pitch"
                )
        if e.kind not in ("piston", "electric"):
            on = f", {g.observed()}" if g else ""
            raise EngineModelError(
                f"{session.name}: engine {e.index} is a {e.kind} engine driving a "
                f"{'constant-speed ' if g else ''}propeller{on}; linval's propeller-speed "
                "model covers piston and electric engines with fixed-pitch propellers (or "
                "constant-speed ones held on a pitch stop)"
            )
        if g is not None and g.constant_speed:
            governors.append(g)
    return tuple(governors)
