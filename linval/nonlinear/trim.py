"""Flight conditions and trim: where the linear model and the nonlinear flight both start.

A :class:`FlightCondition` names an aircraft, an altitude, exactly one speed (Mach, KCAS or
KTAS), a flight-path angle, gear, flaps and fuel freeze. :func:`trim` asks JSBSim to trim it and
returns an :class:`OperatingPoint` with the trimmed states, the controls in physical units and
the residual accelerations. The session is left at the trimmed state;
:func:`reset_to_trim` brings it back there, bit-identically, in a few milliseconds (a re-trim);
:func:`restore_trim` brings it to where every flight starts — the same state on every call,
the trim to round-off — in a tenth of that (docs/jsbsim.md).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields
from typing import Any

from linval.errors import ConditionError, TrimError, unknown
from linval.nonlinear.session import Session, TrimFailure

#: Altitude range accepted [ft]: sea level to a little above the highest bundled ceilings.
MIN_ALTITUDE_FT = 0.0
MAX_ALTITUDE_FT = 100_000.0
#: Speed ranges accepted (anything outside is a typo, not a flight condition).
MAX_MACH = 6.0
MAX_KCAS = 1500.0
MAX_KTAS = 4000.0
#: |flight-path angle| accepted [deg]; steeper is no longer "steady straight flight".
MAX_GAMMA_DEG = 30.0
#: Trim tolerances [ft/s² and rad/s²]: JSBSim's FGTrim targets (1e-3 on the translational, 1e-4
#: on the rotational accelerations); a trim reported successful must meet them.
TRANSLATIONAL_TOL = 1e-3
ROTATIONAL_TOL = 1e-4
#: Trimmed incidence beyond this [rad] means the trim found a stalled or tail-first solution.
MAX_TRIM_ALPHA = math.radians(25.0)
#: Initial throttle guess written before every trim (same guess every time: bit-identical).
THROTTLE_GUESS = 0.5

TRIM_MODES = {"longitudinal": 0, "full": 1}
#: Commands a trim may move (FGTrim's pitch-trim, aileron and rudder axes) or that
#: :func:`_configure` sets; :func:`restore_trim` writes them all back.
_TRIM_COMMANDS = (
    "fcs/elevator-cmd-norm",
    "fcs/pitch-trim-cmd-norm",
    "fcs/aileron-cmd-norm",
    "fcs/rudder-cmd-norm",
    "fcs/roll-trim-cmd-norm",
    "fcs/yaw-trim-cmd-norm",
)
#: Frames :func:`restore_trim` runs at dt = 0 at most while the FCS and engines settle.
RESTORE_SETTLE_FRAMES = 1000
GEAR = ("up", "down")

_RESIDUALS = {
    "udot": "accelerations/udot-ft_sec2",
    "vdot": "accelerations/vdot-ft_sec2",
    "wdot": "accelerations/wdot-ft_sec2",
    "pdot": "accelerations/pdot-rad_sec2",
    "qdot": "accelerations/qdot-rad_sec2",
    "rdot": "accelerations/rdot-rad_sec2",
}
_STATES = {
    "u": "velocities/u-fps",
    "v": "velocities/v-fps",
    "w": "velocities/w-fps",
    "u_aero": "velocities/u-aero-fps",
    "w_aero": "velocities/w-aero-fps",
    "alpha": "aero/alpha-rad",
    "beta": "aero/beta-rad",
    "q": "velocities/q-rad_sec",
    "p": "velocities/p-rad_sec",
    "r": "velocities/r-rad_sec",
    "theta": "attitude/theta-rad",
    "phi": "attitude/phi-rad",
    "psi": "attitude/psi-rad",
    "h": "position/h-sl-ft",
    "gamma": "flight-path/gamma-rad",
    "vt": "velocities/vt-fps",
    "mach": "velocities/mach",
    "vc_kts": "velocities/vc-kts",
    "qbar": "aero/qbar-psf",
    "hdot": "velocities/h-dot-fps",
    "lat": "position/lat-gc-rad",
    "lon": "position/long-gc-rad",
}
_STATE_UNITS = {
    "u": "ft/s",
    "v": "ft/s",
    "w": "ft/s",
    "u_aero": "ft/s",
    "w_aero": "ft/s",
    "alpha": "rad",
    "beta": "rad",
    "q": "rad/s",
    "p": "rad/s",
    "r": "rad/s",
    "theta": "rad",
    "phi": "rad",
    "psi": "rad",
    "h": "ft",
    "gamma": "rad",
    "vt": "ft/s",
    "mach": "1",
    "vc_kts": "kt",
    "qbar": "lbf/ft^2",
    "hdot": "ft/s",
    "lat": "rad",
    "lon": "rad",
}


def _finite(name: str, value: Any) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConditionError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise ConditionError(f"{name} must be finite, got {value!r}")
    return v


@dataclass(frozen=True)
class FlightCondition:
    """A steady, straight, wings-level flight condition to trim.

    Parameters
    ----------
    aircraft : str
        Aircraft name (see :func:`linval.nonlinear.session.list_aircraft`).
    altitude_ft : float
        Altitude above sea level [ft], 0 to 100 000.
    mach, kcas, ktas : float, optional
        Exactly one speed: Mach number [1], calibrated airspeed [kt] or true airspeed [kt].
    gamma_deg : float
        Flight-path angle [deg], climb positive, within ±30.
    gear : str
        ``"up"`` (clean; JSBSim loads every model gear down) or ``"down"``. Fixed-gear
        aircraft (no retractable contact in the XML) always fly gear down.
    flaps : float
        Flap command, normalised 0 (up) to 1 (full).
    fuel_freeze : bool
        Freeze fuel burn (cuts the unforced drift to about a third).
    """

    aircraft: str
    altitude_ft: float
    mach: float | None = None
    kcas: float | None = None
    ktas: float | None = None
    gamma_deg: float = 0.0
    gear: str = "up"
    flaps: float = 0.0
    fuel_freeze: bool = True

    def __post_init__(self):
        if not isinstance(self.aircraft, str) or not self.aircraft.strip():
            raise ConditionError(f"aircraft must be a name, got {self.aircraft!r}")
        alt = _finite("altitude_ft", self.altitude_ft)
        if not MIN_ALTITUDE_FT <= alt <= MAX_ALTITUDE_FT:
            raise ConditionError(
                f"altitude {alt:g} ft is outside {MIN_ALTITUDE_FT:g}..{MAX_ALTITUDE_FT:g} ft "
                "(altitude is above sea level, in feet: e.g. --altitude 15000)"
            )
        object.__setattr__(self, "altitude_ft", alt)
        speeds = {"mach": self.mach, "kcas": self.kcas, "ktas": self.ktas}
        given = {k: v for k, v in speeds.items() if v is not None}
        if len(given) != 1:
            raise ConditionError(
                f"give exactly one speed (mach, kcas or ktas), got {sorted(given) or 'none'}"
            )
        ((kind, value),) = given.items()
        v = _finite(kind, value)
        limit = {"mach": MAX_MACH, "kcas": MAX_KCAS, "ktas": MAX_KTAS}[kind]
        if not 0.0 < v <= limit:
            unit = "" if kind == "mach" else " kt"
            raise ConditionError(
                f"{kind} {v:g}{unit} is outside (0, {limit:g}{unit}]; "
                "speeds are positive (Mach number or knots)"
            )
        object.__setattr__(self, kind, v)
        g = _finite("gamma_deg", self.gamma_deg)
        if abs(g) > MAX_GAMMA_DEG:
            raise ConditionError(f"flight-path angle {g:g} deg is beyond ±{MAX_GAMMA_DEG:g} deg")
        object.__setattr__(self, "gamma_deg", g)
        gear = str(self.gear).lower()
        if gear not in GEAR:
            raise ConditionError(unknown("gear position", str(self.gear), GEAR))
        object.__setattr__(self, "gear", gear)
        flaps = _finite("flaps", self.flaps)
        if not 0.0 <= flaps <= 1.0:
            raise ConditionError(f"flaps {flaps:g} must be a normalised command in 0..1")
        object.__setattr__(self, "flaps", flaps)
        object.__setattr__(self, "fuel_freeze", bool(self.fuel_freeze))

    @property
    def speed(self) -> tuple[str, float]:
        """The one speed given: (``"mach"`` | ``"kcas"`` | ``"ktas"``, value)."""
        for k in ("mach", "kcas", "ktas"):
            v = getattr(self, k)
            if v is not None:
                return k, v
        raise AssertionError("unreachable: validated in __post_init__")

    @property
    def label(self) -> str:
        """Short label: ``"A4 M0.70 15000 ft"``, ``"B747 280 KCAS 35000 ft"``."""
        kind, v = self.speed
        speed = f"M{v:.2f}" if kind == "mach" else f"{v:g} {kind.upper()}"
        out = f"{self.aircraft} {speed} {self.altitude_ft:.0f} ft"
        if self.gamma_deg:
            out += f" γ{self.gamma_deg:+g}°"
        if self.gear != "up":
            out += " gear down"
        if self.flaps:
            out += f" flaps {self.flaps:g}"
        return out

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (JSON-ready); :meth:`from_dict` inverts it."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> FlightCondition:
        """Build from a dict with the field names; unknown keys raise with the valid ones."""
        names = [f.name for f in fields(cls)]
        for k in data:
            if k not in names:
                raise ConditionError(unknown("flight-condition key", k, names))
        return cls(**data)


@dataclass(frozen=True)
class OperatingPoint:
    """A trimmed flight condition: states, controls and what is left of the accelerations.

    Parameters
    ----------
    condition : FlightCondition
        What was trimmed.
    states : dict of str to float
        Trimmed states: ``u, v, w`` [ft/s] (body, Earth-relative), ``u_aero, w_aero`` [ft/s],
        ``alpha, beta, theta, phi, psi, gamma`` [rad], ``p, q, r`` [rad/s], ``h`` [ft],
        ``vt`` [ft/s], ``mach`` [1], ``vc_kts`` [kt], ``qbar`` [lbf/ft²], ``hdot`` [ft/s].
    V0, Ue, We : float
        Trim true airspeed and its body-axis components ``V0 cos αe``, ``V0 sin αe`` [ft/s].
    theta_e, alpha_e, gamma_e : float
        Trim pitch attitude, incidence and flight-path angle [rad].
    controls : dict
        ``elevator_rad`` [rad] (surface), ``elevator_cmd_norm``, ``pitch_trim_cmd_norm`` [1],
        ``throttle`` (tuple, one per engine [1]), ``thrust_lbf`` (tuple, per engine [lbf]),
        ``gear_pos_norm`` [1] (1 for fixed gear whatever the condition says).
    residuals : dict of str to float
        ``udot, vdot, wdot`` [ft/s²], ``pdot, qdot, rdot`` [rad/s²] after the trim.
    mass_slug, iyy_slugft2, weight_lbf : float
        Mass [slug], pitch inertia [slug·ft²] and weight [lbf] at the trim.
    trim_mode : int
        JSBSim trim mode used (0 longitudinal, 1 full).
    dt : float
        Simulation time step of the session that trimmed it [s].
    restore_point : dict
        What :func:`restore_trim` writes back: the trimmed incidence (and sideslip and bank
        for a full trim) as initial conditions, and every command the trim moved or
        :func:`trim` set (JSBSim property → value). Not part of :meth:`to_dict` or equality.
    """

    condition: FlightCondition
    states: dict[str, float]
    V0: float
    Ue: float
    We: float
    theta_e: float
    alpha_e: float
    gamma_e: float
    controls: dict[str, Any]
    residuals: dict[str, float]
    mass_slug: float
    iyy_slugft2: float
    weight_lbf: float
    trim_mode: int = 0
    dt: float = 0.0
    units: dict[str, str] = field(default_factory=lambda: dict(_STATE_UNITS))
    restore_point: dict[str, dict[str, float]] = field(
        default_factory=dict, compare=False, repr=False
    )

    @property
    def label(self) -> str:
        return self.condition.label

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (JSON-ready)."""
        c = dict(self.controls)
        c["throttle"] = list(c.get("throttle", ()))
        c["thrust_lbf"] = list(c.get("thrust_lbf", ()))
        return {
            "condition": self.condition.to_dict(),
            "label": self.label,
            "states": dict(self.states),
            "units": dict(self.units),
            "V0": self.V0,
            "Ue": self.Ue,
            "We": self.We,
            "theta_e": self.theta_e,
            "alpha_e": self.alpha_e,
            "gamma_e": self.gamma_e,
            "controls": c,
            "residuals": dict(self.residuals),
            "mass_slug": self.mass_slug,
            "iyy_slugft2": self.iyy_slugft2,
            "weight_lbf": self.weight_lbf,
            "trim_mode": self.trim_mode,
            "dt": self.dt,
        }


def trim_mode_for(session: Session) -> int:
    """First JSBSim trim mode to try: full (1) for propeller aircraft, whose torque leaves a
    roll acceleration after a longitudinal trim; longitudinal (0) otherwise (:func:`trim`
    moves on to full when a longitudinal trim leaves a lateral acceleration)."""
    return TRIM_MODES["full"] if session.propeller else TRIM_MODES["longitudinal"]


def _write_canonical_ic(session: Session, cond: FlightCondition) -> None:
    """Write ``cond`` as initial conditions from a canonical start (see :func:`_prepare`)."""
    s = session.set
    # Zero the wind and the velocities first: FGInitialCondition keeps ground speed and wind
    # separately, and setting a speed on top of the previous IC leaves a 1e-13 ft/s "wind" that
    # grows with every re-trim and breaks bit-identity. From this canonical start the trim is
    # bit-identical to a fresh session's, however often it is repeated.
    for p in ("ic/vw-mag-fps", "ic/vw-dir-deg", "ic/vn-fps", "ic/ve-fps", "ic/vd-fps"):
        s(p, 0.0)
    for p in (
        "ic/lat-geod-deg",
        "ic/long-gc-deg",
        "ic/psi-true-deg",
        "ic/phi-deg",
        "ic/theta-deg",
        "ic/alpha-deg",
        "ic/beta-deg",
        "ic/p-rad_sec",
        "ic/q-rad_sec",
        "ic/r-rad_sec",
    ):
        s(p, 0.0)
    s("ic/h-sl-ft", cond.altitude_ft)
    kind, value = cond.speed
    s({"mach": "ic/mach", "kcas": "ic/vc-kts", "ktas": "ic/vt-kts"}[kind], value)
    s("ic/gamma-deg", cond.gamma_deg)


def _prepare(session: Session, cond: FlightCondition) -> None:
    """Write the initial conditions, configuration and control guesses, then reset to them.

    Everything that influences the trim is written every time, so a re-trim starts from exactly
    the same place (bit-identical results). The canonical writes only work on initial
    conditions that came from them: after :func:`restore_trim` wrote a trimmed attitude there
    (``session.ic_owner`` set), the model is reloaded first.
    """
    if session.ic_owner is not None:
        session.reload()
    session.fdm.set_dt(session.dt)
    _write_canonical_ic(session, cond)
    _configure(session, cond)
    session.reset()  # engines restarted, linval's integrators re-applied
    _configure(session, cond)


def _configure_writes(session: Session, cond: FlightCondition) -> list[tuple[str, float]]:
    """The configuration and control guesses written around every reset (present properties)."""
    gear = 0.0 if cond.gear == "up" and session.retractable_gear else 1.0
    out = [
        ("gear/gear-cmd-norm", gear),
        ("gear/gear-pos-norm", gear),
        ("fcs/flap-cmd-norm", cond.flaps),
        ("fcs/flap-pos-norm", cond.flaps),
        ("propulsion/fuel_freeze", 1.0 if cond.fuel_freeze else 0.0),
    ]
    out += [(p, 0.0) for p in _TRIM_COMMANDS]
    for i in range(session.n_engines):
        out += [
            (f"fcs/throttle-cmd-norm[{i}]", THROTTLE_GUESS),
            (f"fcs/mixture-cmd-norm[{i}]", 1.0),
        ]
    return [(p, float(v)) for p, v in out if session.has(p)]


def _configure(session: Session, cond: FlightCondition) -> None:
    for p, v in _configure_writes(session, cond):
        session.node(p).set_double_value(v)


def _residuals(session: Session) -> dict[str, float]:
    return {k: session.get(p) for k, p in _RESIDUALS.items()}


def _fmt(res: dict[str, float]) -> str:
    return ", ".join(f"{k} {v:+.2e}" for k, v in res.items())


def _advice(cond: FlightCondition) -> str:
    tips = [
        "another speed (too slow stalls, too fast runs out of thrust or elevator)",
        "another altitude",
    ]
    if cond.gear == "down":
        tips.append("gear up (--gear up)")
    if cond.flaps == 0.0:
        tips.append("flaps for low speed")
    if cond.gamma_deg:
        tips.append("level flight (--gamma 0)")
    return "; try " + ", ".join(tips)


def trim(session: Session, condition: FlightCondition) -> OperatingPoint:
    """Trim ``condition`` and return its :class:`OperatingPoint`; the session stays there.

    Parameters
    ----------
    session : Session
        A session of the condition's aircraft.
    condition : FlightCondition
        What to trim.

    Returns
    -------
    OperatingPoint

    Raises
    ------
    ConditionError
        If the session holds another aircraft.
    TrimError
        If JSBSim cannot trim it, or the result misses the tolerances or is stalled; the
        message names the condition, the residuals and what to try.
    """
    if condition.aircraft.lower() != session.name.lower():
        raise ConditionError(
            f"condition is for {condition.aircraft!r} but the session holds {session.name!r}"
        )
    mode = trim_mode_for(session)
    _run_trim(session, condition, mode)
    if mode == TRIM_MODES["longitudinal"] and _lateral_left(session):
        # some jets (fokker100, Concorde) are asymmetric enough that a longitudinal trim
        # leaves a roll or yaw acceleration; the full trim removes it when it can
        try:
            _run_trim(session, condition, TRIM_MODES["full"])
            mode = TRIM_MODES["full"]
        except TrimError:
            _run_trim(session, condition, mode)
    return _operating_point(session, condition, mode)


def _lateral_left(session: Session) -> bool:
    r = _residuals(session)
    return (
        abs(r["vdot"]) > TRANSLATIONAL_TOL
        or abs(r["pdot"]) > ROTATIONAL_TOL
        or abs(r["rdot"]) > ROTATIONAL_TOL
    )


def _run_trim(session: Session, cond: FlightCondition, mode: int) -> None:
    _prepare(session, cond)
    try:
        session.fdm["simulation/do_simple_trim"] = mode
    except TrimFailure:
        res = _residuals(session)
        raise TrimError(
            f"JSBSim could not trim {cond.label} (trim mode {mode}); residuals "
            f"at the last iterate: {_fmt(res)}" + _advice(cond),
            res,
        ) from None
    res = _residuals(session)
    bad = {
        k: v
        for k, v in res.items()
        if abs(v) > (TRANSLATIONAL_TOL if k in ("udot", "vdot", "wdot") else ROTATIONAL_TOL)
        and (mode == 1 or k in ("udot", "wdot", "qdot"))
    }
    if bad:
        raise TrimError(
            f"trim of {cond.label} left residual accelerations beyond JSBSim's "
            f"tolerances: {_fmt(res)}" + _advice(cond),
            res,
        )
    alpha = session.get("aero/alpha-rad")
    if abs(alpha) > MAX_TRIM_ALPHA:
        raise TrimError(
            f"trim of {cond.label} converged at alpha {math.degrees(alpha):.1f} "
            f"deg, beyond ±{math.degrees(MAX_TRIM_ALPHA):.0f} deg (stalled)" + _advice(cond),
            res,
        )


def _operating_point(session: Session, cond: FlightCondition, mode: int) -> OperatingPoint:
    g = session.get
    states = {k: g(p) for k, p in _STATES.items()}
    n = session.n_engines
    controls = {
        "elevator_rad": g("fcs/elevator-pos-rad")
        if session.has("fcs/elevator-pos-rad")
        else float("nan"),
        "elevator_cmd_norm": g("fcs/elevator-cmd-norm"),
        "pitch_trim_cmd_norm": g("fcs/pitch-trim-cmd-norm"),
        "throttle": tuple(g(f"fcs/throttle-cmd-norm[{i}]") for i in range(n)),
        "thrust_lbf": tuple(g(f"propulsion/engine[{i}]/thrust-lbs") for i in range(n)),
        "gear_pos_norm": g("gear/gear-pos-norm")
        if session.has("gear/gear-pos-norm")
        else float("nan"),
    }
    V0, alpha = states["vt"], states["alpha"]
    angles = {"ic/alpha-rad": alpha}
    if mode == TRIM_MODES["full"]:  # the full trim also moves sideslip and bank
        angles.update({"ic/beta-rad": states["beta"], "ic/phi-rad": states["phi"]})
    commands = [p for p in _TRIM_COMMANDS if session.has(p)]
    commands += [
        f"fcs/{k}-cmd-norm[{i}]"
        for i in range(n)
        for k in ("throttle", "mixture")
        if session.has(f"fcs/{k}-cmd-norm[{i}]")
    ]
    return OperatingPoint(
        condition=cond,
        states=states,
        V0=V0,
        Ue=V0 * math.cos(alpha),
        We=V0 * math.sin(alpha),
        theta_e=states["theta"],
        alpha_e=alpha,
        gamma_e=states["gamma"],
        controls=controls,
        residuals=_residuals(session),
        mass_slug=session.mass_slug,
        iyy_slugft2=session.iyy_slugft2,
        weight_lbf=session.weight_lbf,
        trim_mode=mode,
        dt=session.dt,
        restore_point={"ic": angles, "commands": {p: g(p) for p in commands}},
    )


def reset_to_trim(session: Session, op: OperatingPoint) -> None:
    """Bring ``session`` back to the trimmed state of ``op`` (a few ms, bit-identical).

    Re-writes the initial conditions (``FGLinearization`` overwrites them), resets, restarts
    the engines and re-trims in the same mode from the same guesses; a session whose initial
    conditions :func:`restore_trim` owns is reloaded first (see :func:`_prepare`). Flights
    start from :func:`restore_trim` instead, a tenth of the cost.

    Raises
    ------
    TrimError
        If the re-trim does not land on ``op`` exactly (another dt, or the session was
        changed in a way the trim does not overwrite).
    """
    if session.dt != op.dt:
        raise TrimError(
            f"cannot reset to {op.label}: it was trimmed with dt={op.dt!r}, the "
            f"session runs dt={session.dt!r}; trim again in this session",
            op.residuals,
        )
    if session.ic_overwritten:
        raise TrimError(
            f"cannot reset {session.name} to {op.label} bit-identically: an "
            "in-place FGLinearization overwrote its initial conditions; use "
            "session.fg_linearization(condition) or a new Session",
            op.residuals,
        )
    _run_trim(session, op.condition, op.trim_mode)
    for k in ("u", "w", "q", "theta", "h"):
        if session.get(_STATES[k]) != op.states[k]:
            raise TrimError(
                f"re-trim of {op.label} did not reproduce the trim exactly "
                f"({k}: {session.get(_STATES[k])!r} vs {op.states[k]!r}); "
                "trim again in a fresh session",
                op.residuals,
            )


#: How far a restored state may sit from the trim before :func:`restore_trim` distrusts it and
#: falls back to re-trimming: velocities [fraction of V0], angles [rad], height [ft] and thrust
#: [fraction]; the residual accelerations must also meet the trim's tolerances. Measured on 17
#: aircraft: velocities and thrust within 1e-12 relative; θ within 1e-13 rad on jets but up to
#: 1.8e-8 rad after a full trim (pa28; c182 3.7e-9, c172p 1.2e-10), whose bank and sideslip are
#: written back in another order than FGTrim set them — with the residuals unchanged: 1e-6 rad
#: of attitude moves the gravity components by 3e-5 ft/s², against the trim's 1e-3. (The c310
#: missed by 291 lbf of thrust, its governed propellers, while the engines were iterated at full
#: throttle before the trimmed one: see Session.reset.)
RESTORE_TOL = {"velocity": 1e-8, "angle": 1e-6, "h": 1e-6, "thrust": 1e-6}


def _restore_key(op: OperatingPoint) -> tuple:
    return (op.condition, op.trim_mode, op.dt)


def restore_trim(session: Session, op: OperatingPoint) -> str:
    """Bring ``session`` to the trim ``op`` for a flight: 0.1-0.25 ms instead of a re-trim.

    The first call for ``op`` in a session re-trims exactly (:func:`reset_to_trim`, reloading
    the model if another trim's restore owned the initial conditions), then writes the trimmed
    attitude into the initial conditions — the canonical writes of the trim plus the trimmed
    incidence (and sideslip and bank for a full trim), which is what FGTrim's own copy of
    them holds at the end. Every call then resets every model (FCS, engines, tanks,
    integrator histories) to those initial conditions with the trimmed commands, lets the FCS
    settle at dt = 0, brings the engines to their steady state, settles again and ends with
    ``run_ic``, as FGTrim ends.

    The state reached is a function of ``op`` alone: bit-identical on every call, whatever
    was flown before (throttle steps, stalls, divergence), and in any session of the same
    aircraft and dt. It is not bit-identical to the trimmed state itself — velocities agree to
    ~1e-12 ft/s on jets and ~1e-13 on the c172p, where θ differs by ~1e-10 rad and the residual
    accelerations by 1e-8 — which is why flights and their baselines both start from it. A
    restored state farther from the trim than :data:`RESTORE_TOL` is not trusted: that trim
    is then restored by re-trimming for the rest of the session.

    Returns
    -------
    str
        ``"restore"`` or ``"re-trim"`` (the method used).

    Raises
    ------
    TrimError
        As :func:`reset_to_trim` (another dt, or the re-trim does not reproduce ``op``).
    """
    key = _restore_key(op)
    slow = ("restore_by_retrim", key)
    if session.cache.get(slow):
        reset_to_trim(session, op)
        return "re-trim"
    point = op.restore_point
    if not point:
        raise TrimError(
            f"operating point {op.label} carries no restore point (was it built "
            "by hand?); trim it with linval.nonlinear.trim.trim",
            op.residuals,
        )
    if session.ic_owner != key:
        reset_to_trim(session, op)  # reloads first if another restore owns the IC
        _write_canonical_ic(session, op.condition)
        for prop, value in point["ic"].items():
            session.set(prop, value)
        session.ic_owner = key
    writes, watch = _restore_plan(session, op)
    fdm = session.fdm
    fdm.set_dt(session.dt)
    for node, value in writes:  # the trimmed commands (the reset keeps them)
        node.set_double_value(value)
    session.reset(steady=False)  # every model back to the IC; engines restarted, integrators
    #                              re-applied; their steady state is found below, at the trim
    for node, value in writes:  # configuration, then the trimmed commands over the guesses
        node.set_double_value(value)
    _settle(fdm, watch)
    fdm.get_propulsion().get_steady_state()
    _settle(fdm, watch)
    fdm.run_ic()
    if key not in session.cache.setdefault("restore_checked", set()):
        bad = _restore_mismatch(session, op)
        session.cache["restore_checked"].add(key)
        if bad:
            session.cache[slow] = bad
            reset_to_trim(session, op)
            return "re-trim"
    return "restore"


def _restore_plan(session: Session, op: OperatingPoint):
    """(writes, watched nodes) of :func:`restore_trim` for ``op``, cached per executive.

    ``writes`` is the configuration of :func:`_configure` followed by every trimmed command, as
    (node, value); the watched nodes are the accelerations, the thrusts and the elevator.
    """
    key = ("restore_plan", _restore_key(op))
    hit = session.cache.get(key)
    if hit is not None and hit[0] is session.fdm:
        return hit[1]
    node = session.node
    commands = op.restore_point["commands"]
    writes = [
        (node(p), v) for p, v in _configure_writes(session, op.condition) if p not in commands
    ]
    writes += [(node(p), float(v)) for p, v in commands.items()]
    watch = [node(p) for p in _RESIDUALS.values()]
    watch += [node(f"propulsion/engine[{i}]/thrust-lbs") for i in range(session.n_engines)]
    if session.has("fcs/elevator-pos-rad"):
        watch.append(node("fcs/elevator-pos-rad"))
    session.cache[key] = (session.fdm, (writes, watch))
    return writes, watch


def _settle(fdm, watch) -> int:
    """Run frames at dt = 0 until every watched node repeats exactly (at most
    :data:`RESTORE_SETTLE_FRAMES`); the number run."""
    fdm.suspend_integration()
    try:
        last = None
        for n in range(1, RESTORE_SETTLE_FRAMES + 1):
            fdm.run()
            now = [w.get_double_value() for w in watch]
            if now == last:
                return n
            last = now
        return RESTORE_SETTLE_FRAMES
    finally:
        fdm.resume_integration()


def _restore_mismatch(session: Session, op: OperatingPoint) -> str:
    """Why the restored state cannot stand for ``op`` ("" when it can)."""
    tol = RESTORE_TOL
    out = []
    for k, scale, lim in (
        ("u", op.V0, tol["velocity"]),
        ("w", op.V0, tol["velocity"]),
        ("q", 1.0, tol["angle"]),
        ("theta", 1.0, tol["angle"]),
        ("h", 1.0, tol["h"]),
    ):
        d = session.get(_STATES[k]) - op.states[k]
        if not abs(d) <= lim * scale:
            out.append(f"{k} {d:+.2e}")
    for i, t0 in enumerate(op.controls.get("thrust_lbf", ())):
        d = session.get(f"propulsion/engine[{i}]/thrust-lbs") - t0
        if not abs(d) <= tol["thrust"] * (abs(t0) + 1.0):
            out.append(f"thrust[{i}] {d:+.2e} lbf")
    res = _residuals(session)
    for k, v in res.items():
        lim = TRANSLATIONAL_TOL if k in ("udot", "vdot", "wdot") else ROTATIONAL_TOL
        if not abs(v) <= lim and (op.trim_mode == 1 or k in ("udot", "wdot", "qdot")):
            out.append(f"{k} {v:+.2e}")
    return ", ".join(out)
