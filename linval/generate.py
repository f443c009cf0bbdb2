"""Generate a JSBSim aircraft whose aerodynamics *are* a table of linear derivatives.

The aircraft flies JSBSim's full nonlinear six-degree-of-freedom equations of motion, but its
body-axis aerodynamic force and moment are exactly linear in the perturbations about one trim
point (American-notation dimensional derivatives, docs/theory.md §1)::

    X = m (X_u Δu + X_w Δw + X_q q + X_u̇ u̇ + X_ẇ ẇ + X_η η) + X_e
    Z = m (Z_u Δu + Z_w Δw + Z_q q + Z_u̇ u̇ + Z_ẇ ẇ + Z_η η) + Z_e
    M = I_y (M_u Δu + M_w Δw + M_q q + M_u̇ u̇ + M_ẇ ẇ + M_η η) + M_e

with ``Δu = u − Ue`` and ``Δw = w − We`` (body axes, relative to the air) and the constants
``X_e, Z_e, M_e`` chosen so that the design point is a trim: they balance gravity and the trim
thrust. Comparing this aircraft with its own linear model isolates the kinematic and
gravitational nonlinearity of the equations of motion: nothing else differs.

A table may carry lateral derivatives too (``[jsbsim] lateral = "FILE"``, a ``linval tf``
lateral table at the same flight condition, or an inline ``[lateral]`` table); then::

    Y = m  (Y_v v + Y_p p + Y_r r + Y_ξ ξ + Y_ζ ζ)
    L = Ix (L_v v + L_p p + L_r r + L_ξ ξ + L_ζ ζ)
    N = Iz (N_v v + N_p p + N_r r + N_ξ ξ + N_ζ ζ)

(unprimed, per ft/s of v, with aileron and rudder channels in JSBSim's signs; docs/generate.md).

Other parts of the aircraft:

* **Engine**: thrust follows ``τ/ε = k_τ/(1 + sT_τ)`` exactly. An FCS channel holds the lag
  state in a property and advances it with the exact zero-order-hold update
  ``x ← x + (1 − e^(−dt/T_τ)) (ε − x)``; when the integration is suspended (``dt = 0``: trim,
  ``run_ic``, linearisation) the gain is 1 and the state *is* the throttle command, which is what
  JSBSim's trim expects from an engine in steady state, and why there is no jump when the
  flight starts from the trim. The state drives ``fcs/throttle-pos-norm`` of an electric engine
  with a direct thruster, whose thrust is proportional to the throttle position (no dynamics
  of its own).
* **Elevator**: direct linkage ``fcs/elevator-pos-rad = G (elevator-cmd + pitch-trim-cmd)``
  (symmetric gain, no actuator); the design trim is at ``η = 0``.
* **Planet**: spherical and not rotating, with ``GM`` chosen so that gravity at the design
  altitude equals the table's ``g``: the trim lands on the design point.

This module writes XML only; it never imports :mod:`jsbsim`.
"""

from __future__ import annotations

import hashlib
import math
import tomllib
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any
from xml.sax.saxutils import escape

from linval.errors import ConfigError, unknown
from linval.units import G0

#: American-notation derivative keys (docs/theory.md §1); the same set as
#: :data:`linval.linear.derivatives.AMERICAN_KEYS`.
DERIVATIVE_KEYS: tuple[str, ...] = (
    "Xu",
    "Xw",
    "Xq",
    "Xudot",
    "Xwdot",
    "Zu",
    "Zw",
    "Zq",
    "Zudot",
    "Zwdot",
    "Mu",
    "Mw",
    "Mq",
    "Mudot",
    "Mwdot",
    "Xeta",
    "Zeta",
    "Meta",
)

#: Keys of ``[derivatives]`` that are not derivatives.
CONDITION_KEYS: tuple[str, ...] = ("notation", "name", "V0", "theta_e", "gamma_e", "g", "outputs")

#: JSBSim's pound-mass to slug factor: JSBSim turns ``emptywt`` [lbf] into mass with this
#: constant, whatever the planet's gravity (FGJSBBase::slugtolb).
JSBSIM_SLUG_TO_LB = 32.174049

#: Standard gravity [ft/s²], the default ``g`` of a derivative table (:data:`linval.units.G0`).
G_STANDARD = G0

#: Planet radius [ft] (WGS84 equatorial radius); only sets how gravity varies with altitude.
PLANET_RADIUS_FT = 20_925_646.32

#: Structural-frame station of the c.g. and of the aerodynamic reference point [in]; any value
#: does, they are equal so that the aerodynamic moment needs no force × arm transfer.
CG_STATION_IN = 100.0

#: Default elevator gain [rad per unit of normalised command]: ±20° full travel.
DEFAULT_ELEVATOR_GAIN = math.radians(20.0)

#: Default aileron and rudder gains [rad per unit of normalised command]: ±20° full travel.
DEFAULT_AILERON_GAIN = math.radians(20.0)
DEFAULT_RUDDER_GAIN = math.radians(20.0)

#: Default engine lag [s] when the table gives none (illustrative, not from any data set).
DEFAULT_T_TAU = 1.0

#: Lateral derivative keys of the generated aircraft (American notation, unprimed, per ft/s
#: of side velocity v; docs/lateral.md): side force Y/m, rolling moment L/Ix, yawing moment
#: N/Iz in v, p, r, aileron ξ and rudder ζ.
LATERAL_KEYS: tuple[str, ...] = tuple(
    f"{r}{c}" for r in "YLN" for c in ("v", "p", "r", "xi", "zeta")
)
#: Keys of a lateral table that are not derivatives (the ``linval tf`` lateral model file's).
LATERAL_TABLE_KEYS: tuple[str, ...] = (
    "notation",
    "axis",
    "name",
    "V0",
    "theta_e",
    "gamma_e",
    "g",
    "Ix",
    "Iz",
    "Ixz",
    "primed",
    "inputs",
    "sideslip",
    "heading",
    "units",
    "outputs",
)
#: Tolerance [relative] within which the two tables' flight conditions count as the same.
CONDITION_RTOL = 1e-9

#: Keys accepted in ``[jsbsim]`` and ``[jsbsim.engine]``.
JSBSIM_KEYS: tuple[str, ...] = (
    "name",
    "description",
    "source",
    "altitude_ft",
    "weight_lbf",
    "mass_slug",
    "Ixx",
    "Iyy",
    "Izz",
    "Ixz",
    "wing_area_ft2",
    "wing_span_ft",
    "chord_ft",
    "elevator_gain_rad",
    "wdot",
    "engine",
    "lateral",
    "aileron_gain_rad",
    "rudder_gain_rad",
    "xi_sign",
    "zeta_sign",
    "planet_rotation_rad_s",
)
ENGINE_KEYS: tuple[str, ...] = ("k_tau", "T_tau", "trim_thrust_lbf", "kappa_deg", "z_T_ft")

#: How the ẇ (and u̇) terms read the acceleration: JSBSim's ``accelerations/wdot-ft_sec2``
#: (the body-axis derivative of the previous frame; one frame late) or ``"none"`` to refuse
#: tables with acceleration derivatives.
WDOT_SOURCES: dict[str, tuple[str, str]] = {
    "accelerations": ("accelerations/udot-ft_sec2", "accelerations/wdot-ft_sec2"),
}


@dataclass(frozen=True)
class EngineSpec:
    """The generated engine: thrust ``τ = k_τ · lag(ε)``, ``lag = 1/(1 + sT_τ)``.

    Parameters
    ----------
    k_tau : float
        Thrust per unit of normalised throttle [lbf] (thrust is proportional to throttle).
    T_tau : float
        Thrust lag time constant [s].
    trim_thrust_lbf : float
        Thrust at the design trim [lbf]; the trim throttle is ``trim_thrust_lbf / k_tau``.
    kappa : float
        Inclination of the thrust line to the body x axis, nose up positive [rad].
    z_T_ft : float
        Offset of the thrust line below the c.g. [ft] (positive: thrust pitches nose up).
    """

    k_tau: float
    T_tau: float
    trim_thrust_lbf: float
    kappa: float = 0.0
    z_T_ft: float = 0.0

    @property
    def trim_throttle(self) -> float:
        """Throttle command at the design trim [normalised]."""
        return self.trim_thrust_lbf / self.k_tau


@dataclass(frozen=True)
class AircraftSpec:
    """Everything the generator needs: the derivative table and the choices it does not fix.

    Parameters
    ----------
    name : str
        Aircraft name (directory and file stem under ``jsbsim_models/``).
    description : str
        One line about the aircraft and its data.
    source : str
        Where the numbers come from.
    derivatives : mapping of str to float
        American-notation dimensional derivatives (:data:`DERIVATIVE_KEYS`, missing = 0).
    V0 : float
        Design true airspeed [ft/s].
    theta_e, gamma_e : float
        Design pitch attitude of the body (derivative) axes and flight-path angle [rad].
    g : float
        Gravity the table assumes [ft/s²]; the generated planet matches it at the design
        altitude.
    altitude_ft : float
        Design altitude [ft]; the aerodynamics do not depend on it (no density).
    mass_slug : float
        Mass [slug].
    Ixx, Iyy, Izz, Ixz : float
        Moments and product of inertia [slug·ft²]; ``Ixz = ∫xz dm`` (Cook), so JSBSim's
        ``inertia/ixz-slugs_ft2`` (the tensor element J_xz) is ``−Ixz``.
    wing_area_ft2, wing_span_ft, chord_ft : float
        Reference geometry [ft², ft, ft] (for JSBSim's coefficients and displays only).
    elevator_gain_rad : float
        Elevator deflection per unit of normalised command [rad].
    lateral : mapping of str to float
        Lateral derivatives (:data:`LATERAL_KEYS`, unprimed, per ft/s of v, inputs in the
        table's signs); empty: the aircraft has no lateral aerodynamics.
    xi_sign, zeta_sign : float
        ±1: the table's ξ (ζ) is this sign times JSBSim's ``fcs/left-aileron-pos-rad``
        (``fcs/rudder-pos-rad``), whose positive value rolls right (yaws nose left).
    aileron_gain_rad, rudder_gain_rad : float
        Aileron and rudder deflection per unit of normalised command [rad].
    lateral_source : str
        Where the lateral derivatives came from (a file name), for the header.
    planet_rotation_rad_s : float
        Rotation rate of the generated planet [rad/s], default 0. Non-zero (Earth:
        7.292115e-5) only for experiments: Coriolis and centrifugal terms move the trim off
        the design point and break the aircraft's mirror symmetry (docs/generate.md).
    engine : EngineSpec
        The engine.
    file : str
        The TOML file the spec came from (``""`` if built in code).
    """

    name: str
    derivatives: Mapping[str, float]
    V0: float
    theta_e: float
    mass_slug: float
    Iyy: float
    engine: EngineSpec
    gamma_e: float = 0.0
    g: float = G_STANDARD
    altitude_ft: float = 5000.0
    Ixx: float = 0.0
    Izz: float = 0.0
    Ixz: float = 0.0
    wing_area_ft2: float = 1.0
    wing_span_ft: float = 1.0
    chord_ft: float = 1.0
    elevator_gain_rad: float = DEFAULT_ELEVATOR_GAIN
    description: str = ""
    source: str = ""
    file: str = ""
    wdot: str = "accelerations"
    extra: Mapping[str, Any] = field(default_factory=dict)
    lateral: Mapping[str, float] = field(default_factory=dict)
    xi_sign: float = 1.0
    zeta_sign: float = 1.0
    aileron_gain_rad: float = DEFAULT_AILERON_GAIN
    rudder_gain_rad: float = DEFAULT_RUDDER_GAIN
    lateral_source: str = ""
    planet_rotation_rad_s: float = 0.0

    def __post_init__(self):
        d = {k: float(self.derivatives.get(k, 0.0)) for k in DERIVATIVE_KEYS}
        object.__setattr__(self, "derivatives", d)
        f = self.file or None
        if self.lateral:
            for key in self.lateral:
                if key not in LATERAL_KEYS:
                    raise ConfigError(
                        f, f"lateral.{key}", unknown("lateral derivative", key, LATERAL_KEYS)
                    )
            lat = {k: float(self.lateral.get(k, 0.0)) for k in LATERAL_KEYS}
            object.__setattr__(self, "lateral", lat)
            self._check_lateral(f)
        _positive(f, "derivatives.V0", self.V0)
        _positive(f, "jsbsim.mass_slug", self.mass_slug)
        _positive(f, "jsbsim.Iyy", self.Iyy)
        _positive(f, "jsbsim.engine.k_tau", self.engine.k_tau)
        _positive(f, "jsbsim.engine.T_tau", self.engine.T_tau)
        if not 0.0 < self.engine.trim_throttle < 1.0:
            raise ConfigError(
                f,
                "jsbsim.engine.trim_thrust_lbf",
                f"trim thrust {self.engine.trim_thrust_lbf:.1f} lbf needs a "
                f"throttle of {self.engine.trim_throttle:.3f} with k_tau = "
                f"{self.engine.k_tau:.1f} lbf; it must lie in (0, 1): raise "
                "k_tau or lower trim_thrust_lbf",
            )
        if not self.altitude_ft >= 100.0:
            raise ConfigError(
                f,
                "jsbsim.altitude_ft",
                "the design altitude must be at least "
                "100 ft so that perturbed flights stay clear of the ground (the "
                "aerodynamics do not depend on altitude: fly higher)",
            )
        if self.wdot not in WDOT_SOURCES:
            raise ConfigError(f, "jsbsim.wdot", unknown("wdot source", self.wdot, WDOT_SOURCES))
        if not -1.0 < d["Zwdot"] < 1.0 or not -1.0 < d["Xudot"] < 1.0:
            # the ẇ term reads the previous frame's ẇ: a fixed-point iteration of gain Zẇ
            raise ConfigError(
                f,
                "derivatives.Zwdot",
                "|Zwdot| and |Xudot| must be < 1: the "
                "generated aircraft evaluates them with the previous frame's "
                "acceleration, which diverges otherwise",
            )

    # -- the design point ---------------------------------------------------------------------
    @property
    def alpha_e(self) -> float:
        """Design incidence of the body axes ``θe − γe`` [rad]."""
        return self.theta_e - self.gamma_e

    @property
    def Ue(self) -> float:
        """Design axial velocity ``V0 cos αe`` [ft/s]."""
        return self.V0 * math.cos(self.alpha_e)

    @property
    def We(self) -> float:
        """Design normal velocity ``V0 sin αe`` [ft/s]."""
        return self.V0 * math.sin(self.alpha_e)

    @property
    def weight_lbf(self) -> float:
        """Weight as JSBSim's ``emptywt`` [lbf] (JSBSim's fixed lb-to-slug factor)."""
        return self.mass_slug * JSBSIM_SLUG_TO_LB

    @property
    def ktas(self) -> float:
        """Design true airspeed [kt]."""
        return self.V0 / KT_TO_FPS

    def trim_loads(self) -> TrimLoads:
        """The constant aerodynamic terms that make the design point a trim.

        Body axes, straight flight at ``q = 0``: ``X_e + T cos κ − m g sin θe = 0``,
        ``Z_e − T sin κ + m g cos θe = 0``, ``M_e + z_T T cos κ = 0``.
        """
        m, g, th = self.mass_slug, self.g, self.theta_e
        T, k, zt = self.engine.trim_thrust_lbf, self.engine.kappa, self.engine.z_T_ft
        return TrimLoads(
            X_lbf=m * g * math.sin(th) - T * math.cos(k),
            Z_lbf=T * math.sin(k) - m * g * math.cos(th),
            M_lbfft=-zt * T * math.cos(k),
            thrust_lbf=T,
            throttle=self.engine.trim_throttle,
        )

    @property
    def planet_gm(self) -> float:
        """``GM`` of the generated planet [ft³/s²]: gravity ``g`` at the design altitude."""
        return self.g * (PLANET_RADIUS_FT + self.altitude_ft) ** 2

    # -- the linear model this aircraft should reproduce ------------------------------------
    def thrust_derivatives(self) -> dict[str, float]:
        """``x_τ, z_τ, m_τ`` of the generated engine [1/slug, 1/slug, 1/(slug·ft)]."""
        k = self.engine.kappa
        return {
            "x_tau": math.cos(k) / self.mass_slug,
            "z_tau": -math.sin(k) / self.mass_slug,
            "m_tau": self.engine.z_T_ft * math.cos(k) / self.Iyy,
        }

    # -- the lateral axis ---------------------------------------------------------------------
    @property
    def has_lateral(self) -> bool:
        """Whether the aircraft has lateral aerodynamics (and aileron and rudder channels)."""
        return bool(self.lateral)

    def lateral_jsbsim(self) -> dict[str, float]:
        """The lateral derivatives with ξ and ζ in JSBSim's (and linval's) signs."""
        sign = {"xi": self.xi_sign, "zeta": self.zeta_sign}
        return {k: v * sign.get(k[1:], 1.0) if v else 0.0 for k, v in self.lateral.items()}

    def lateral_model(
        self,
        *,
        V0: float | None = None,
        theta_e: float | None = None,
        gamma_e: float | None = None,
        heading: bool = False,
        sideslip: str = "v",
    ):
        """The table's lateral model in JSBSim's input signs (states v|β, p, r, φ (, ψ)).

        ``V0``, ``theta_e``, ``gamma_e`` default to the design point; pass the trim actually
        reached to compare with a linearisation there.
        """
        from linval.linear.lateral import from_american_lateral

        return from_american_lateral(
            self.lateral_jsbsim(),
            V0=self.V0 if V0 is None else V0,
            theta_e=self.theta_e if theta_e is None else theta_e,
            gamma_e=self.gamma_e if gamma_e is None else gamma_e,
            g=self.g,
            Ix=self.Ixx,
            Iz=self.Izz,
            Ixz=self.Ixz,
            heading=heading,
            sideslip=sideslip,
            name=self.name,
        )

    def _check_lateral(self, f: str | None) -> None:
        _positive(f, "jsbsim.Ixx", self.Ixx)
        _positive(f, "jsbsim.Izz", self.Izz)
        if not self.Ixz * self.Ixz < self.Ixx * self.Izz:
            raise ConfigError(
                f,
                "jsbsim.Ixz",
                f"Ixz² = {self.Ixz**2:g} must be below Ixx·Izz = {self.Ixx * self.Izz:g}",
            )
        for key in ("xi_sign", "zeta_sign"):
            if getattr(self, key) not in (1.0, -1.0):
                raise ConfigError(
                    f, f"jsbsim.{key}", f"must be 1 or -1, got {getattr(self, key)!r}"
                )
        for key in ("aileron_gain_rad", "rudder_gain_rad"):
            _positive(f, f"jsbsim.{key}", getattr(self, key))
        # JSBSim's (and linval's) signs: positive ξ rolls right, positive ζ yaws nose left
        # (rudder trailing edge left), judged on the primed (acceleration) derivatives
        from linval.linear.lateral import primed

        lat = self.lateral_jsbsim()
        l_xi = primed(lat["Lxi"], lat["Nxi"], self.Ixx, self.Izz, self.Ixz)[0]
        n_zeta = primed(lat["Lzeta"], lat["Nzeta"], self.Ixx, self.Izz, self.Ixz)[1]
        if l_xi < 0:
            raise ConfigError(
                f,
                "jsbsim.xi_sign",
                f"with xi_sign = {self.xi_sign:g} a "
                f"positive aileron rolls left (l_xi = {l_xi:.4g} 1/s²); JSBSim's "
                "and linval's positive aileron rolls right: set xi_sign = "
                f"{-self.xi_sign:g} if the table's ξ is positive right aileron "
                "down (Etkin, Nelson)",
            )
        if n_zeta > 0:
            raise ConfigError(
                f,
                "jsbsim.zeta_sign",
                f"with zeta_sign = {self.zeta_sign:g} a "
                f"positive rudder yaws nose right (n_zeta = {n_zeta:.4g} 1/s²); "
                "JSBSim's and linval's positive rudder (trailing edge left) "
                f"yaws nose left: set zeta_sign = {-self.zeta_sign:g}",
            )

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python form (for JSON and the provenance file)."""
        out = asdict(self)
        out["engine"] = asdict(self.engine)
        return out


#: Knots to feet per second.
KT_TO_FPS = 1852.0 / 0.3048 / 3600.0


@dataclass(frozen=True)
class TrimLoads:
    """The constant terms of the aerodynamic functions and the trim engine state.

    Parameters
    ----------
    X_lbf, Z_lbf : float
        Body-axis aerodynamic force at the design point [lbf].
    M_lbfft : float
        Aerodynamic pitching moment at the design point [lbf·ft].
    thrust_lbf : float
        Trim thrust [lbf].
    throttle : float
        Trim throttle [normalised].
    """

    X_lbf: float
    Z_lbf: float
    M_lbfft: float
    thrust_lbf: float
    throttle: float


@dataclass(frozen=True)
class GeneratedAircraft:
    """What :func:`write_aircraft` wrote.

    Parameters
    ----------
    name : str
        Aircraft name (pass it to :class:`linval.nonlinear.session.Session`).
    directory : str
        The aircraft directory.
    xml : str
        The aircraft file.
    spec : AircraftSpec
        The spec it was generated from.
    """

    name: str
    directory: str
    xml: str
    spec: AircraftSpec


# -- reading a derivative table -----------------------------------------------------------------
def load_spec(path: str | Path, *, name: str | None = None) -> AircraftSpec:
    """Read a derivative table (TOML) and the generator's choices into an :class:`AircraftSpec`.

    ``[derivatives]`` is the American form of ``linval tf`` model files (``theta_e`` and
    ``gamma_e`` in degrees); ``[jsbsim]`` adds what the table does not fix: ``weight_lbf`` or
    ``mass_slug``, ``Iyy`` (and ``Ixx``, ``Izz``, ``Ixz``) [slug·ft²], ``wing_area_ft2``,
    ``wing_span_ft``, ``chord_ft``, ``altitude_ft``, ``elevator_gain_rad``; ``[jsbsim.engine]``
    gives ``k_tau`` [lbf], ``T_tau`` [s], ``trim_thrust_lbf``, ``kappa_deg``, ``z_T_ft``.
    Lateral (optional): ``[jsbsim] lateral`` names a lateral derivative table relative to this
    one (or ``[lateral]`` holds one inline), whose flight condition and inertia must be this
    table's; ``xi_sign``, ``zeta_sign``, ``aileron_gain_rad``, ``rudder_gain_rad`` and
    ``planet_rotation_rad_s`` go in ``[jsbsim]``.

    Parameters
    ----------
    path : str or Path
        The TOML file.
    name : str, optional
        Aircraft name; default ``[jsbsim] name`` or the file stem.

    Raises
    ------
    ConfigError
        Naming the file, the key and the reason, for a missing or unknown key or a bad value.
    """
    path = Path(path)
    f = str(path)
    data = _read_toml(path)
    der = data.get("derivatives")
    if not isinstance(der, dict):
        raise ConfigError(
            f,
            "derivatives",
            "a derivative table needs a [derivatives] table "
            "(American notation, see docs/generate.md)",
        )
    notation = der.get("notation", "american")
    if notation != "american":
        raise ConfigError(
            f, "derivatives.notation", unknown("notation", str(notation), ["american"])
        )
    if der.get("axis", "longitudinal") != "longitudinal":
        raise ConfigError(
            f,
            "derivatives.axis",
            f"a generator table is longitudinal (got axis "
            f"= {der.get('axis')!r}); name a lateral table from one with "
            '[jsbsim] lateral = "FILE" (docs/generate.md)',
        )
    for key in der:
        if key == "axis":
            continue
        if key not in DERIVATIVE_KEYS and key not in CONDITION_KEYS:
            raise ConfigError(
                f, f"derivatives.{key}", unknown("key", key, (*DERIVATIVE_KEYS, *CONDITION_KEYS))
            )
    derivs = {k: _number(f, f"derivatives.{k}", der[k]) for k in DERIVATIVE_KEYS if k in der}
    js = data.get("jsbsim")
    if not isinstance(js, dict):
        raise ConfigError(
            f,
            "jsbsim",
            "the generator needs a [jsbsim] table with at least "
            "weight_lbf (or mass_slug) and Iyy, and [jsbsim.engine] with k_tau",
        )
    for key in js:
        if key not in JSBSIM_KEYS:
            raise ConfigError(f, f"jsbsim.{key}", unknown("key", key, JSBSIM_KEYS))
    eng = js.get("engine", {})
    if not isinstance(eng, dict):
        raise ConfigError(f, "jsbsim.engine", "must be a table ([jsbsim.engine])")
    for key in eng:
        if key not in ENGINE_KEYS:
            raise ConfigError(f, f"jsbsim.engine.{key}", unknown("key", key, ENGINE_KEYS))

    def num(table, prefix, key, default=None):
        if key not in table:
            if default is None:
                raise ConfigError(f, f"{prefix}.{key}", "missing")
            return float(default)
        return _number(f, f"{prefix}.{key}", table[key])

    V0 = num(der, "derivatives", "V0")
    theta_e = math.radians(num(der, "derivatives", "theta_e"))
    gamma_e = math.radians(num(der, "derivatives", "gamma_e", 0.0))
    g = num(der, "derivatives", "g", G_STANDARD)
    if "mass_slug" in js and "weight_lbf" in js:
        raise ConfigError(f, "jsbsim.mass_slug", "give mass_slug or weight_lbf, not both")
    if "mass_slug" in js:
        mass = num(js, "jsbsim", "mass_slug")
    elif "weight_lbf" in js:
        mass = num(js, "jsbsim", "weight_lbf") / g  # the weight at the table's own gravity
    else:
        raise ConfigError(f, "jsbsim.weight_lbf", "missing (or give mass_slug)")
    k_tau = num(eng, "jsbsim.engine", "k_tau")
    # Level-flight drag estimate when no trim thrust is given: X_u ≈ −2D/(mV0) for a drag
    # coefficient independent of speed; it only splits the trim X force between thrust and
    # aerodynamics and does not change any derivative.
    default_thrust = max(-derivs.get("Xu", 0.0) * mass * V0 / 2.0, 0.05 * k_tau)
    engine = EngineSpec(
        k_tau=k_tau,
        T_tau=num(eng, "jsbsim.engine", "T_tau", DEFAULT_T_TAU),
        trim_thrust_lbf=num(eng, "jsbsim.engine", "trim_thrust_lbf", default_thrust),
        kappa=math.radians(num(eng, "jsbsim.engine", "kappa_deg", 0.0)),
        z_T_ft=num(eng, "jsbsim.engine", "z_T_ft", 0.0),
    )
    inertia = {k: num(js, "jsbsim", k, 0.0) for k in ("Ixx", "Izz", "Ixz")}
    lateral, source = _lateral_table(
        data, js, path, {"V0": V0, "theta_e": theta_e, "gamma_e": gamma_e, "g": g}, inertia
    )
    label = name or js.get("name") or der.get("name") or path.stem
    return AircraftSpec(
        name=_aircraft_name(f, str(label)),
        description=str(js.get("description", der.get("name", ""))),
        source=str(js.get("source", "")),
        derivatives=derivs,
        V0=V0,
        theta_e=theta_e,
        gamma_e=gamma_e,
        g=g,
        altitude_ft=num(js, "jsbsim", "altitude_ft", 5000.0),
        mass_slug=mass,
        Ixx=inertia["Ixx"],
        Iyy=num(js, "jsbsim", "Iyy"),
        Izz=inertia["Izz"],
        Ixz=inertia["Ixz"],
        wing_area_ft2=num(js, "jsbsim", "wing_area_ft2", 1.0),
        wing_span_ft=num(js, "jsbsim", "wing_span_ft", 1.0),
        chord_ft=num(js, "jsbsim", "chord_ft", 1.0),
        elevator_gain_rad=num(js, "jsbsim", "elevator_gain_rad", DEFAULT_ELEVATOR_GAIN),
        wdot=str(js.get("wdot", "accelerations")),
        engine=engine,
        file=f,
        lateral=lateral,
        lateral_source=source,
        xi_sign=num(js, "jsbsim", "xi_sign", 1.0),
        zeta_sign=num(js, "jsbsim", "zeta_sign", 1.0),
        aileron_gain_rad=num(js, "jsbsim", "aileron_gain_rad", DEFAULT_AILERON_GAIN),
        rudder_gain_rad=num(js, "jsbsim", "rudder_gain_rad", DEFAULT_RUDDER_GAIN),
        planet_rotation_rad_s=num(js, "jsbsim", "planet_rotation_rad_s", 0.0),
    )


def _lateral_table(
    data: Mapping[str, Any],
    js: Mapping[str, Any],
    path: Path,
    condition: Mapping[str, float],
    inertia: dict[str, float],
) -> tuple[dict[str, float], str]:
    """The lateral derivatives of a table: ``[jsbsim] lateral = "FILE"`` (a ``linval tf``
    lateral model file, relative to the table) or an inline ``[lateral]`` table.

    Returns the derivatives (:data:`LATERAL_KEYS`, unprimed, per ft/s of v) and their source
    (the file name, or ``"[lateral]"``), or ``({}, "")`` for a longitudinal-only table. The
    lateral table's flight condition must be the longitudinal one's (``V0``, ``theta_e``,
    ``gamma_e``, ``g`` to :data:`CONDITION_RTOL`, the defaults of a ``linval tf`` file for
    missing ones) and its inertia ``[jsbsim]``'s; ``inertia`` is completed from it.
    """
    f = str(path)
    ref = js.get("lateral")
    if ref is not None and "lateral" in data:
        raise ConfigError(
            f,
            "jsbsim.lateral",
            "give the lateral derivatives as a file "
            "(jsbsim.lateral) or as a [lateral] table, not both",
        )
    if ref is None and "lateral" not in data:
        return {}, ""
    if ref is None:
        t, lf, prefix, source = data["lateral"], f, "lateral", "[lateral]"
        if not isinstance(t, dict):
            raise ConfigError(f, "lateral", "must be a table ([lateral])")
        t = {"axis": "lateral", **t}
    else:
        if not isinstance(ref, str) or not ref:
            raise ConfigError(
                f,
                "jsbsim.lateral",
                f"must be a file name (a lateral derivative "
                f"table, relative to {path.name}), got {ref!r}",
            )
        lpath = path.parent / ref
        lf, prefix, source = str(lpath), "derivatives", Path(ref).name
        t = _read_toml(lpath, referenced_by=(f, "jsbsim.lateral")).get("derivatives")
        if not isinstance(t, dict):
            raise ConfigError(
                lf,
                "derivatives",
                'a lateral derivative table needs a [derivatives] table with axis = "lateral"',
            )
    if t.get("axis") != "lateral":
        raise ConfigError(
            lf,
            f"{prefix}.axis",
            f'must be "lateral" for lateral derivatives, got {t.get("axis")!r}',
        )
    if t.get("notation", "american") != "american":
        raise ConfigError(
            lf, f"{prefix}.notation", unknown("notation", str(t.get("notation")), ["american"])
        )
    inputs = t.get("inputs", ["xi", "zeta"])
    if not isinstance(inputs, list) or not set(inputs) <= {"xi", "zeta"}:
        raise ConfigError(
            lf,
            f"{prefix}.inputs",
            f"the generated aircraft has the inputs xi (aileron) and zeta (rudder); got {inputs!r}",
        )
    valid = {*(f"{r}{c}" for r in "YLN" for c in ("v", "p", "r", "beta", *inputs))}
    for key in t:
        if key not in valid and key not in LATERAL_TABLE_KEYS:
            raise ConfigError(
                lf,
                f"{prefix}.{key}",
                unknown("lateral derivative", key, (*valid, *LATERAL_TABLE_KEYS)),
            )
    got = {k: _number(lf, f"{prefix}.{k}", t[k]) for k in valid if k in t}
    # the lateral table must describe the longitudinal table's flight condition (a missing
    # key: a linval tf file's default, or, inline, the longitudinal table's own value)
    file_defaults = {"theta_e": 0.0, "gamma_e": 0.0, "g": G_STANDARD}
    for key, want in condition.items():
        deg = key in ("theta_e", "gamma_e")
        if key in t:
            have = _number(lf, f"{prefix}.{key}", t[key])
            have = math.radians(have) if deg else have
        elif ref is None:
            continue
        elif key in file_defaults:
            have = file_defaults[key]
        else:
            raise ConfigError(lf, f"{prefix}.{key}", "missing")
        if not abs(have - want) <= CONDITION_RTOL * max(1.0, abs(want)):
            a, b = (math.degrees(have), math.degrees(want)) if deg else (have, want)
            unit = " deg" if deg else ""
            raise ConfigError(
                lf,
                f"{prefix}.{key}",
                f"{key} = {a!r}{unit} differs from "
                f"{path.name}'s {b!r}{unit}: the lateral and longitudinal "
                "derivatives must describe one flight condition",
            )
    for key, jkey in (("Ix", "Ixx"), ("Iz", "Izz"), ("Ixz", "Ixz")):
        if key in t:
            have = _number(lf, f"{prefix}.{key}", t[key])
            if jkey in js and not math.isclose(have, inertia[jkey], rel_tol=CONDITION_RTOL):
                raise ConfigError(
                    lf,
                    f"{prefix}.{key}",
                    f"{key} = {have!r} differs from "
                    f"jsbsim.{jkey} = {inertia[jkey]!r} in {path.name}",
                )
            inertia[jkey] = have
    from linval.linear.lateral import per_side_velocity

    got = per_side_velocity(got, condition["V0"], file=lf, prefix=f"{prefix}.")
    primed = t.get("primed", False)
    if not isinstance(primed, bool):
        raise ConfigError(lf, f"{prefix}.primed", f"must be true or false, got {primed!r}")
    if primed and inertia["Ixz"]:
        # unprime: L = L′ − (Ixz/Ix) N′, N = N′ − (Ixz/Iz) L′ (the inverse of linear.primed)
        ix, iz, ixz = inertia["Ixx"], inertia["Izz"], inertia["Ixz"]
        if not (ix > 0 and iz > 0):
            raise ConfigError(f, "jsbsim.Ixx", "primed derivatives with Ixz ≠ 0 need Ixx and Izz")
        for c in ("v", "p", "r", "xi", "zeta"):
            lp, np_ = got.get(f"L{c}", 0.0), got.get(f"N{c}", 0.0)
            got[f"L{c}"], got[f"N{c}"] = lp - ixz / ix * np_, np_ - ixz / iz * lp
    return {k: got.get(k, 0.0) for k in LATERAL_KEYS}, source


def _read_toml(path: Path, referenced_by: tuple[str, str] | None = None) -> dict[str, Any]:
    """The TOML file ``path``; a missing one is reported against ``referenced_by`` (the file
    and key naming it) when given."""
    try:
        return tomllib.loads(path.read_text())
    except FileNotFoundError:
        where = referenced_by or (str(path), None)
        raise ConfigError(
            *where, f"no such file {path}" if referenced_by else "no such file"
        ) from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(str(path), None, f"not valid TOML ({exc})") from None


def _aircraft_name(file: str | None, name: str) -> str:
    ok = name.replace("_", "").replace("-", "").isalnum() and name[:1].isalpha()
    if not ok:
        raise ConfigError(
            file,
            "jsbsim.name",
            f"aircraft name {name!r} must start with a "
            "letter and hold only letters, digits, '_' and '-' (it names a "
            "directory and a JSBSim model file)",
        )
    return name


def _number(file: str, key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ConfigError(file, key, f"must be a finite number, got {value!r}")
    return float(value)


def _positive(file: str | None, key: str, value: float) -> None:
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
        raise ConfigError(file, key, f"must be a positive number, got {value!r}")


# -- writing the aircraft -----------------------------------------------------------------------
def write_aircraft(spec: AircraftSpec, out: str | Path) -> GeneratedAircraft:
    """Write the JSBSim aircraft of ``spec`` into directory ``out``.

    The directory's name is the aircraft name JSBSim loads (``out/<name>.xml``); if ``out``'s
    last component differs from ``spec.name``, the directory name wins.

    Parameters
    ----------
    spec : AircraftSpec
        What to generate.
    out : str or Path
        The aircraft directory, e.g. ``jsbsim_models/cook_f104``; created if missing.

    Returns
    -------
    GeneratedAircraft
    """
    out = Path(out)
    name = _aircraft_name(None, out.name)
    if name != spec.name:
        spec = AircraftSpec(**{**_fields(spec), "name": name})
    out.mkdir(parents=True, exist_ok=True)
    xml = out / f"{name}.xml"
    text = aircraft_xml(spec)
    tmp = xml.with_suffix(".xml.tmp")
    tmp.write_text(text)
    tmp.replace(xml)
    return GeneratedAircraft(name, str(out), str(xml), spec)


def _fields(spec: AircraftSpec) -> dict[str, Any]:
    return {k: getattr(spec, k) for k in spec.__dataclass_fields__}


def _fmt(x: float) -> str:
    return repr(float(x))


def _term(coeff: float, prop: str, offset: float | None = None) -> str:
    """``coeff * (prop - offset)`` as a JSBSim function element, or "" when coeff is 0."""
    if coeff == 0.0:
        return ""
    if offset is None:
        arg = f"<property>{prop}</property>"
    else:
        arg = f"<difference><property>{prop}</property><value>{_fmt(offset)}</value></difference>"
    return f"\n          <product><value>{_fmt(coeff)}</value>{arg}</product>"


def _axis_function(spec: AircraftSpec, axis: str, scale: float, constant: float) -> str:
    d = spec.derivatives
    udot, wdot = WDOT_SOURCES[spec.wdot]
    p = axis[0].upper() if axis != "PITCH" else "M"
    terms = "".join(
        (
            _term(scale * d[f"{p}u"], "velocities/u-aero-fps", spec.Ue),
            _term(scale * d[f"{p}w"], "velocities/w-aero-fps", spec.We),
            _term(scale * d[f"{p}q"], "velocities/q-rad_sec"),
            _term(scale * d[f"{p}udot"], udot),
            _term(scale * d[f"{p}wdot"], wdot),
            _term(scale * d[f"{p}eta"], "fcs/elevator-pos-rad"),
        )
    )
    unit = "lbf·ft" if axis == "PITCH" else "lbf"
    factor = "Iyy" if axis == "PITCH" else "m"
    return _axis_element(
        axis,
        f"{factor} × ({p}_u Δu + {p}_w Δw + {p}_q q + {p}_u̇ u̇ + "
        f"{p}_ẇ ẇ + {p}_η η) + trim constant [{unit}]",
        constant,
        terms,
    )


#: Properties the lateral aerodynamics read: body-axis side velocity relative to the air,
#: body rates, the surfaces in radians (JSBSim's signs: ξ rolls right, ζ yaws nose left).
LATERAL_PROPERTIES: dict[str, str] = {
    "v": "velocities/v-aero-fps",
    "p": "velocities/p-rad_sec",
    "r": "velocities/r-rad_sec",
    "xi": "fcs/left-aileron-pos-rad",
    "zeta": "fcs/rudder-pos-rad",
}


def _lateral_axis_function(spec: AircraftSpec, axis: str, row: str, scale: float) -> str:
    d = spec.lateral_jsbsim()
    terms = "".join(_term(scale * d[f"{row}{c}"], prop) for c, prop in LATERAL_PROPERTIES.items())
    unit = "lbf" if row == "Y" else "lbf·ft"
    factor = {"Y": "m", "L": "Ixx", "N": "Izz"}[row]
    return _axis_element(
        axis,
        f"{factor} × ({row}_v v + {row}_p p + {row}_r r + {row}_ξ ξ + "
        f"{row}_ζ ζ) [{unit}], unprimed, ξ and ζ in JSBSim's signs",
        0.0,
        terms,
    )


def _axis_element(axis: str, description: str, constant: float, terms: str) -> str:
    return f"""
    <axis name="{axis}">
      <function name="aero/linval/{axis.lower()}">
        <description>{description}</description>
        <sum>
          <value>{_fmt(constant)}</value>{terms}
        </sum>
      </function>
    </axis>"""


def _surface_channel(
    channel: str,
    cmd: str,
    trim_cmd: str,
    total: str,
    surfaces: tuple[tuple[str, str, str], ...],
    gain: float,
) -> str:
    """An FCS channel: command + trim command clipped at ±1, scaled to ±gain rad on each
    surface ``(component name, input sign "" or "-", output property)``."""
    scales = "".join(
        f"""
      <aerosurface_scale name="{name}">
        <input>{sign}{total}</input>
        <range><min>{_fmt(-gain)}</min><max>{_fmt(gain)}</max></range>
        <output>{out}</output>
      </aerosurface_scale>"""
        for name, sign, out in surfaces
    )
    return f"""
    <channel name="{channel}">
      <summer name="{total}">
        <input>{cmd}</input>
        <input>{trim_cmd}</input>
        <clipto><min>-1</min><max>1</max></clipto>
      </summer>{scales}
    </channel>"""


def aircraft_xml(spec: AircraftSpec) -> str:
    """The JSBSim aircraft file of ``spec`` as text (one self-contained file)."""
    loads = spec.trim_loads()
    m, iyy = spec.mass_slug, spec.Iyy
    eng = spec.engine
    cg = CG_STATION_IN
    # thruster: at the c.g. station, z_T below the c.g. (structural z is up), pitched by κ
    thr_z = -12.0 * eng.z_T_ft
    # electric engine: HP = W·throttle/745.7 and the direct thruster makes thrust [lbf] equal
    # to the power in ft·lbf/s (550 per HP), so W = k_tau·745.7/550 gives thrust = k_tau·throttle.
    power_w = eng.k_tau * 745.7 / 550.0
    lag = eng.T_tau
    d = spec.derivatives
    table = "\n".join(f"    {k:6s} = {d[k]!r}" for k in DERIVATIVE_KEYS if d[k] != 0.0)
    channels = _surface_channel(
        "Pitch",
        "fcs/elevator-cmd-norm",
        "fcs/pitch-trim-cmd-norm",
        "fcs/pitch-trim-sum",
        (("fcs/elevator-control", "", "fcs/elevator-pos-rad"),),
        spec.elevator_gain_rad,
    )
    lateral_axes = lateral_header = ""
    rotation = _fmt(spec.planet_rotation_rad_s) if spec.planet_rotation_rad_s else "0"
    planet_comment = (
        "  <!-- Spherical, non-rotating planet: gravity GM/r^2 equals the table's g at the design"
        "\n       altitude, so the trim lands on the design point; no Coriolis or centrifugal "
        "terms. -->"
        if not spec.planet_rotation_rad_s
        else "  <!-- Spherical planet, rotating (an experiment): Coriolis and centrifugal terms"
        " move\n       the trim off the design point and break the mirror symmetry. -->"
    )
    if spec.has_lateral:
        channels += _surface_channel(
            "Roll",
            "fcs/aileron-cmd-norm",
            "fcs/roll-trim-cmd-norm",
            "fcs/roll-trim-sum",
            (
                ("fcs/left-aileron-control", "", "fcs/left-aileron-pos-rad"),
                ("fcs/right-aileron-control", "-", "fcs/right-aileron-pos-rad"),
            ),
            spec.aileron_gain_rad,
        )
        channels += _surface_channel(
            "Yaw",
            "fcs/rudder-cmd-norm",
            "fcs/yaw-trim-cmd-norm",
            "fcs/yaw-trim-sum",
            (("fcs/rudder-control", "", "fcs/rudder-pos-rad"),),
            spec.rudder_gain_rad,
        )
        lateral_axes = "".join(
            _lateral_axis_function(spec, axis, row, scale)
            for axis, row, scale in (("Y", "Y", m), ("ROLL", "L", spec.Ixx), ("YAW", "N", spec.Izz))
        )
        lat = spec.lateral
        lateral_header = (
            f"  Lateral derivatives from {spec.lateral_source} (unprimed, per ft/s of v; "
            f"the table's xi = {spec.xi_sign:+g} x JSBSim's aileron, zeta = "
            f"{spec.zeta_sign:+g} x JSBSim's rudder):\n"
            + "\n".join(f"    {k:6s} = {lat[k]!r}" for k in LATERAL_KEYS if lat[k] != 0.0)
            + "\n"
        )
    # provenance digest over the content, not the file's location (a longitudinal-only
    # table's digest leaves out the lateral fields, so it is what it was before they existed)
    lateral_fields = (
        "lateral",
        "xi_sign",
        "zeta_sign",
        "aileron_gain_rad",
        "rudder_gain_rad",
        "lateral_source",
    )
    skip = (
        "file",
        "name",
        *(() if spec.has_lateral else lateral_fields),
        *(() if spec.planet_rotation_rad_s else ("planet_rotation_rad_s",)),
    )
    content = {k: v for k, v in spec.to_dict().items() if k not in skip}
    digest = hashlib.sha256(repr(sorted(content.items())).encode()).hexdigest()[:16]
    header = escape(
        f"Generated by linval jsbsim-model from {Path(spec.file).name or 'an AircraftSpec'} "
        f"(spec digest {digest}). Do not edit: regenerate.\n"
        f"  {spec.description}\n  Source: {spec.source}\n"
        f"  Design point: V0 = {spec.V0!r} ft/s, theta_e = {math.degrees(spec.theta_e)!r} deg, "
        f"gamma_e = {math.degrees(spec.gamma_e)!r} deg, g = {spec.g!r} ft/s2, "
        f"altitude {spec.altitude_ft!r} ft\n"
        f"  Ue = {spec.Ue!r} ft/s, We = {spec.We!r} ft/s; trim throttle {loads.throttle!r}, "
        f"trim thrust {loads.thrust_lbf!r} lbf\n"
        f"  Engine: k_tau = {eng.k_tau!r} lbf, T_tau = {eng.T_tau!r} s, "
        f"kappa = {math.degrees(eng.kappa)!r} deg, z_T = {eng.z_T_ft!r} ft\n"
        f"  American-notation derivatives (per unit mass / inertia):\n{table}\n"
        f"{lateral_header}"
    )
    return f"""<?xml version="1.0"?>
<!--
{header}-->
<fdm_config name="{escape(spec.name)}" version="2.0" release="BETA">
  <fileheader>
    <author>linval jsbsim-model</author>
    <description>{escape(spec.description or spec.name)}: linear aerodynamics from a \
derivative table, flown by JSBSim's nonlinear equations of motion</description>
    <reference refID="derivatives" author="" title="{escape(spec.source)}" date=""/>
  </fileheader>

  <metrics>
    <wingarea unit="FT2">{_fmt(spec.wing_area_ft2)}</wingarea>
    <wingspan unit="FT">{_fmt(spec.wing_span_ft)}</wingspan>
    <chord unit="FT">{_fmt(spec.chord_ft)}</chord>
    <htailarea unit="FT2">0</htailarea>
    <htailarm unit="FT">0</htailarm>
    <vtailarea unit="FT2">0</vtailarea>
    <vtailarm unit="FT">0</vtailarm>
    <location name="AERORP" unit="IN"><x>{cg}</x><y>0</y><z>0</z></location>
    <location name="EYEPOINT" unit="IN"><x>{cg}</x><y>0</y><z>0</z></location>
    <location name="VRP" unit="IN"><x>{cg}</x><y>0</y><z>0</z></location>
  </metrics>

  <!-- ixz is JSBSim's tensor element J_xz = -Ixz, Ixz = integral of x z dm (body axes) -->
  <mass_balance>
    <ixx unit="SLUG*FT2">{_fmt(spec.Ixx)}</ixx>
    <iyy unit="SLUG*FT2">{_fmt(iyy)}</iyy>
    <izz unit="SLUG*FT2">{_fmt(spec.Izz)}</izz>
    <ixz unit="SLUG*FT2">{_fmt(0.0 - spec.Ixz)}</ixz>
    <emptywt unit="LBS">{_fmt(spec.weight_lbf)}</emptywt>
    <location name="CG" unit="IN"><x>{cg}</x><y>0</y><z>0</z></location>
  </mass_balance>

{planet_comment}
  <planet name="linval-{escape(spec.name)}">
    <equatorial_radius unit="FT">{_fmt(PLANET_RADIUS_FT)}</equatorial_radius>
    <polar_radius unit="FT">{_fmt(PLANET_RADIUS_FT)}</polar_radius>
    <rotation_rate unit="RAD/SEC">{rotation}</rotation_rate>
    <GM unit="FT3/SEC2">{_fmt(spec.planet_gm)}</GM>
    <J2>0</J2>
  </planet>

  <!-- One structural contact point far below the c.g.: JSBSim requires ground reactions;
       it only touches if the aircraft hits the ground. -->
  <ground_reactions>
    <contact type="STRUCTURE" name="BELLY">
      <location unit="IN"><x>{cg}</x><y>0</y><z>-60</z></location>
      <static_friction>0.8</static_friction>
      <dynamic_friction>0.5</dynamic_friction>
      <spring_coeff unit="LBS/FT">{_fmt(10.0 * spec.weight_lbf)}</spring_coeff>
      <damping_coeff unit="LBS/FT/SEC">{_fmt(2.0 * spec.weight_lbf)}</damping_coeff>
    </contact>
  </ground_reactions>

  <propulsion>
    <engine name="lag">
      <electric_engine name="linval-lag">
        <power unit="WATTS">{_fmt(power_w)}</power>
      </electric_engine>
      <thruster name="direct">
        <direct name="direct"/>
        <location unit="IN"><x>{cg}</x><y>0</y><z>{_fmt(thr_z)}</z></location>
        <orient unit="RAD"><pitch>{_fmt(eng.kappa)}</pitch><roll>0</roll><yaw>0</yaw></orient>
      </thruster>
    </engine>
  </propulsion>

  <flight_control name="FCS">
    <property value="{_fmt(loads.throttle)}">systems/linval/lag-state</property>{channels}
    <!-- Thrust lag tau/eps = 1/(1 + s T), T = {_fmt(lag)} s, as an exact zero-order-hold
         update of a state held in a property. With dt = 0 (trim, run_ic, linearisation) the
         gain is 1: the state equals the throttle command (engine in steady state). -->
    <channel name="Engine lag">
      <fcs_function name="systems/linval/lag-gain">
        <function>
          <ifthen>
            <gt><property>simulation/dt</property><value>0</value></gt>
            <difference>
              <value>1</value>
              <exp><quotient><property>simulation/dt</property><value>{_fmt(-lag)}</value>\
</quotient></exp>
            </difference>
            <value>1</value>
          </ifthen>
        </function>
      </fcs_function>
      <fcs_function name="systems/linval/lag-update">
        <function>
          <sum>
            <property>systems/linval/lag-state</property>
            <product>
              <property>systems/linval/lag-gain</property>
              <difference>
                <property>fcs/throttle-cmd-norm[0]</property>
                <property>systems/linval/lag-state</property>
              </difference>
            </product>
          </sum>
        </function>
        <output>systems/linval/lag-state</output>
        <output>fcs/throttle-pos-norm[0]</output>
      </fcs_function>
    </channel>
  </flight_control>

  <aerodynamics>{_axis_function(spec, "X", m, loads.X_lbf)}\
{_axis_function(spec, "Z", m, loads.Z_lbf)}{_axis_function(spec, "PITCH", iyy, loads.M_lbfft)}\
{lateral_axes}
  </aerodynamics>
</fdm_config>
"""
