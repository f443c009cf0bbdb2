"""A derivative table read and checked: the aircraft it describes, before any XML is written.

The generated aircraft flies JSBSim's full nonlinear six-degree-of-freedom equations of motion,
but its body-axis aerodynamic force and moment are exactly linear in the perturbations about
one trim point (American-notation dimensional derivatives, docs/theory.md §1)::

    X = m (X_u Δu + X_w Δw + X_q q + X_u̇ u̇ + X_ẇ ẇ + X_η η) + X_e
    Z = m (Z_u Δu + Z_w Δw + Z_q q + Z_u̇ u̇ + Z_ẇ ẇ + Z_η η) + Z_e
    M = I_y (M_u Δu + M_w Δw + M_q q + M_u̇ u̇ + M_ẇ ẇ + M_η η) + M_e

with ``Δu = u − Ue`` and ``Δw = w − We`` (body axes, relative to the air) and the constants
``X_e, Z_e, M_e`` chosen so that the design point is a trim: they balance gravity and the trim
thrust (:class:`TrimLoads`). Comparing this aircraft with its own linear model isolates the
kinematic and gravitational nonlinearity of the equations of motion: nothing else differs.

A table may carry lateral derivatives too (``[jsbsim] lateral = "FILE"``, a ``linval tf``
lateral table at the same flight condition, or an inline ``[lateral]`` table, read by
:mod:`linval.generate.lateral`); then::

    Y = m  (Y_v v + Y_p p + Y_r r + Y_ξ ξ + Y_ζ ζ)
    L = Ix (L_v v + L_p p + L_r r + L_ξ ξ + L_ζ ζ)
    N = Iz (N_v v + N_p p + N_r r + N_ξ ξ + N_ζ ζ)

(unprimed, per ft/s of v, with aileron and rudder channels in JSBSim's signs; docs/generate.md).

:func:`load_spec` reads a table into an :class:`AircraftSpec` (its :class:`EngineSpec`; keys
and defaults in :mod:`linval.generate.table`); :mod:`linval.generate.writer` writes the
aircraft (:class:`GeneratedAircraft`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from linval.errors import ConfigError, unknown
from linval.generate.lateral import lateral_table
from linval.generate.table import (
    CONDITION_KEYS,
    DEFAULT_AILERON_GAIN,
    DEFAULT_ELEVATOR_GAIN,
    DEFAULT_RUDDER_GAIN,
    DEFAULT_T_TAU,
    DERIVATIVE_KEYS,
    ENGINE_KEYS,
    G_STANDARD,
    JSBSIM_KEYS,
    JSBSIM_SLUG_TO_LB,
    LATERAL_KEYS,
    PLANET_RADIUS_FT,
    WDOT_SOURCES,
    aircraft_name,
    number,
    positive,
    read_toml,
)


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
        positive(f, "derivatives.V0", self.V0)
        positive(f, "jsbsim.mass_slug", self.mass_slug)
        positive(f, "jsbsim.Iyy", self.Iyy)
        positive(f, "jsbsim.engine.k_tau", self.engine.k_tau)
        positive(f, "jsbsim.engine.T_tau", self.engine.T_tau)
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
        positive(f, "jsbsim.Ixx", self.Ixx)
        positive(f, "jsbsim.Izz", self.Izz)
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
            positive(f, f"jsbsim.{key}", getattr(self, key))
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
    """What :func:`~linval.generate.writer.write_aircraft` wrote.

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
    data = read_toml(path)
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
    derivs = {k: number(f, f"derivatives.{k}", der[k]) for k in DERIVATIVE_KEYS if k in der}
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
        return number(f, f"{prefix}.{key}", table[key])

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
    lateral, source = lateral_table(
        data, js, path, {"V0": V0, "theta_e": theta_e, "gamma_e": gamma_e, "g": g}, inertia
    )
    label = name or js.get("name") or der.get("name") or path.stem
    return AircraftSpec(
        name=aircraft_name(f, str(label)),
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
