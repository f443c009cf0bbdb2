"""Flight conditions and operating points: pure data, below everything that flies JSBSim.

A :class:`FlightCondition` names an aircraft, an altitude, exactly one speed (Mach, KCAS or
KTAS), a flight-path angle, gear, flaps and fuel freeze, and refuses values outside the limits
defined here (:data:`MAX_ALTITUDE_FT`, :data:`MAX_MACH`, ...: beyond them a value is a typo,
not a flight condition). An :class:`OperatingPoint` is a trimmed condition — the states, the
controls in physical units and the residual accelerations — as
:func:`linval.nonlinear.trim.trim` returns it; :data:`STATE_PROPERTIES` names the JSBSim
property each state is read from.

No :mod:`jsbsim` import: campaign files, the judge and the report hold conditions without it.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields
from typing import Any

from linval.errors import ConditionError, unknown

#: Altitude range accepted [ft]: sea level to a little above the highest bundled ceilings.
MIN_ALTITUDE_FT = 0.0
MAX_ALTITUDE_FT = 100_000.0
#: Speed ranges accepted (anything outside is a typo, not a flight condition).
MAX_MACH = 6.0
MAX_KCAS = 1500.0
MAX_KTAS = 4000.0
#: |flight-path angle| accepted [deg]; steeper is no longer "steady straight flight".
MAX_GAMMA_DEG = 30.0

GEAR = ("up", "down")

STATE_PROPERTIES = {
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
        Aircraft name (see :func:`linval.nonlinear.catalogue.list_aircraft`).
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
        What :func:`~linval.nonlinear.trim.restore_trim` writes back: the trimmed incidence
        (and sideslip and bank for a full trim) as initial conditions, and every command the
        trim moved or :func:`~linval.nonlinear.trim.trim` set (JSBSim property → value). Not
        part of :meth:`to_dict` or equality.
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
