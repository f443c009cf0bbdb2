"""The JSBSim session: the only module of linval that imports :mod:`jsbsim`.

A :class:`Session` owns one ``jsbsim.FGFDMExec`` loaded with one aircraft, found along the
search path of :mod:`linval.nonlinear.catalogue` (whose names this module re-exports). Before
loading, a child process checks that JSBSim will not abort on the model
(:mod:`linval.nonlinear.probe`). It loads quietly, sets linval's integrators
(:data:`INTEGRATORS`) after every reset, and guards every property access: JSBSim silently
*creates* a property when a misspelled name is written, so :meth:`Session.set` refuses names
that do not exist. :meth:`Session.fg_linearization` runs JSBSim's own ``FGLinearization``
(:class:`FGLinearizationResult`), the yardstick of linval's linearisation.

Hot loops use :meth:`Session.node`, a cached ``FGPropertyNode`` whose ``get_double_value`` /
``set_double_value`` cost about a tenth of a ``get_property_value`` call.
"""

from __future__ import annotations

import difflib
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from linval.errors import AircraftError, PropertyError
from linval.nonlinear.catalogue import (
    BUNDLED_ROOT,
    MODELS_ENV,
    PROPELLER_KINDS,
    AircraftInfo,
    EngineInfo,
    SearchRoot,
    list_aircraft,
    load_paths,
    missing_external,
    models_dir,
    pitch_channel,
    resolve,
    retractable_gear,
    search_roots,
    xml_engines,
)
from linval.paths import AIRCRAFT_PATH_ENV, add_aircraft_path, aircraft_path, aircraft_path_added

os.environ.setdefault("JSBSIM_DEBUG", "0")  # before the first FGFDMExec: no banner, no chatter
import jsbsim  # must follow the environment setting above

jsbsim.set_logger(jsbsim.DefaultLogger(jsbsim.LogLevel.FATAL))  # silence trim-failure chatter

#: Simulation time step [s]. With the integrators below, an A4 (M0.7, 15000 ft) elevator
#: doublet against the exact zero-order-hold solution of its own linearisation (1e-5 rad, so
#: nonlinearity is negligible): worst-sample pitch-rate error 1.25 %, RMS 0.36 % of peak at
#: 1/240 s (JSBSim's default integrators: 1.67 %, 0.67 %); the worst samples sit at the input's
#: discontinuities and halve with dt. 1/480 s halves them again for twice the cost; 1/240 s
#: keeps a 60 s flight at 14 400 steps. Measurements: docs/jsbsim.md.
DEFAULT_DT: float = 1.0 / 240.0

#: Integrators written after every reset (``reset_to_initial_conditions`` restores JSBSim's
#: defaults: Euler for the rotational rate and position, Adams-Bashforth 2/3 for the
#: translational ones). Codes: 1 rectangular Euler, 2 trapezoidal, 3/4/5 Adams-Bashforth
#: 2/3/4. Second-order Adams-Bashforth everywhere was the best of those measured against the
#: exact ZOH linear response (AB3/AB4 get the peaks as right but overshoot more at input
#: discontinuities), at the same CPU cost, with a flat unforced baseline and no start-up kick.
INTEGRATORS: dict[str, int] = {
    "simulation/integrator/rate/rotational": 3,
    "simulation/integrator/rate/translational": 3,
    "simulation/integrator/position/rotational": 3,
    "simulation/integrator/position/translational": 3,
}


__all__ = [
    "AIRCRAFT_PATH_ENV",
    "BUNDLED_ROOT",
    "DEFAULT_DT",
    "MODELS_ENV",
    "AircraftInfo",
    "EngineInfo",
    "SearchRoot",
    "Session",
    "add_aircraft_path",
    "aircraft_path",
    "aircraft_path_added",
    "list_aircraft",
    "load_paths",
    "models_dir",
    "pitch_channel",
    "resolve",
    "search_roots",
]


# -- FGLinearization result --------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class FGLinearizationResult:
    """``jsbsim.FGLinearization`` matrices with their names (its own states and inputs).

    States are JSBSim's (``Vt, Alpha, Theta, Q, ...``), inputs the *normalised* commands
    (``ThtlCmd, DaCmd, DeCmd, DrCmd``); units in ``x_units``/``u_units``.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    x_names: tuple[str, ...]
    x_units: tuple[str, ...]
    u_names: tuple[str, ...]
    u_units: tuple[str, ...]
    y_names: tuple[str, ...]
    x0: np.ndarray
    u0: np.ndarray

    @property
    def system_matrix(self) -> np.ndarray:
        """``A``, under FGLinearization's own name."""
        return self.A

    @property
    def input_matrix(self) -> np.ndarray:
        """``B``, under FGLinearization's own name."""
        return self.B


#: (AircraftInfo, model file mtime) of the models that passed the abort probe in this process.
_PROBED: set[tuple[AircraftInfo, int]] = set()


# -- the session ------------------------------------------------------------------------------
class Session:
    """One loaded JSBSim aircraft.

    Parameters
    ----------
    aircraft : str or AircraftInfo
        Aircraft name (see :func:`~linval.nonlinear.catalogue.list_aircraft`), looked up along
        :func:`~linval.nonlinear.catalogue.search_roots`.
        Matching is exact, then case-insensitive. An :class:`AircraftInfo` (from
        :func:`resolve`) is taken as it is.
    dt : float
        Simulation time step [s] (default :data:`DEFAULT_DT`).

    Attributes
    ----------
    fdm : jsbsim.FGFDMExec
        The executive itself, for code that needs the raw API (linearisation).
    info : AircraftInfo
        Where the model came from and its pitch-channel class.
    """

    def __init__(self, aircraft: str | AircraftInfo, *, dt: float = DEFAULT_DT):
        if not (isinstance(dt, int | float) and 0 < dt <= 0.1 and math.isfinite(dt)):
            raise AircraftError(f"dt must be a time step in (0, 0.1] s, got {dt!r}")
        self.info = aircraft if isinstance(aircraft, AircraftInfo) else resolve(aircraft)
        self.name = self.info.name
        self.dt = float(dt)
        self._nodes: dict[str, object] = {}
        self._writable: dict[str, object] = {}  # nodes checked writable by set()
        self.cache: dict[object, object] = {}  # per-session results keyed by their inputs
        self.ic_overwritten = False  # set by an in-place FGLinearization (see there)
        #: What last wrote non-canonical initial conditions: None (only the trim's canonical
        #: writes since the load) or the key of the trim :func:`~linval.nonlinear.trim.
        #: restore_trim` wrote there. A trim in a session that is not None reloads first.
        self.ic_owner: object | None = None
        xml = Path(self.info.path)
        self._load(xml)
        self.integrators = dict(INTEGRATORS)
        self.apply_integrators()
        self._xml_engines = xml_engines(xml, self.info.based_on, self.info.engine_dir)

    def _load(self, xml: Path) -> None:
        key = (self.info, xml.stat().st_mtime_ns if xml.exists() else 0)
        if key not in _PROBED:  # reloads and clones of a model probed in this process skip it
            from linval.nonlinear.probe import check_loads

            check_loads(self.info)  # in a child process, once per file: JSBSim must not abort
            _PROBED.add(key)
        fdm = jsbsim.FGFDMExec(str(BUNDLED_ROOT))
        fdm.disable_output()
        try:
            if self.info.source == "bundled":
                ok = fdm.load_model(self.name)
            else:
                ok = fdm.load_model_with_paths(self.name, *load_paths(self.info), True)
        except Exception as exc:  # JSBSim's LogExceptionError on a malformed XML file
            why = " ".join(str(exc).split())
            raise AircraftError(
                f"JSBSim could not load aircraft {self.name!r} from {xml}: {why}"
            ) from None
        if not ok:
            raise AircraftError(
                f"JSBSim could not load aircraft {self.name!r} from {xml}; "
                "check the XML (run `linval aircraft` for working models)"
            )
        fdm.disable_input()  # the 737 opens a TCP listener on port 5137 otherwise
        pm = fdm.get_property_manager()
        missing = [
            q
            for q in missing_external(str(xml), self.info.based_on, self.info.systems_dir)
            if not pm.hasNode(q)
        ]
        if missing:
            raise AircraftError(
                f"aircraft {self.name!r} reads properties that only FlightGear provides "
                f"({', '.join(missing)}); JSBSim would abort the whole process when flying "
                "it. Pick another aircraft (`linval aircraft`) or put a fixed copy on your "
                "aircraft path (--aircraft-path DIR; see docs/aircraft.md)"
            )
        fdm.set_dt(self.dt)
        self.fdm = fdm
        self._pm = fdm.get_property_manager()

    def reload(self) -> None:
        """Load the model again into a new executive, in place (same dt and integrators).

        The only way back to pristine initial conditions once something other than the trim's
        canonical writes went into ``ic/…`` (no sequence of ``ic/`` writes clears a vertical
        IC wind of 1e-14 ft/s, and a later trim inherits it). The node cache is dropped; the
        per-session result cache is kept: its entries depend on the model, not the instance,
        except the generated steppers and restore plans, which hold nodes and are stored with
        the executive they were made for (a new executive makes them anew). References to the
        old ``fdm`` held elsewhere go stale.
        """
        self._nodes = {}
        self._writable = {}
        self._load(Path(self.info.path))
        self.apply_integrators()
        self.ic_owner = None
        self.ic_overwritten = False

    def clone(self) -> Session:
        """A new, untrimmed session of the same aircraft, dt and integrators (for scratch work
        that must not disturb this one: a trim there is bit-identical to a trim here)."""
        other = Session(self.info, dt=self.dt)  # the name is resolved already
        other.integrators = dict(self.integrators)
        other.apply_integrators()
        return other

    def __repr__(self) -> str:
        return f"Session({self.name!r}, dt={self.dt!r}, source={self.info.source!r})"

    # -- properties ---------------------------------------------------------------------------
    def has(self, name: str) -> bool:
        """True when property ``name`` exists."""
        return bool(self._pm.hasNode(name))

    def _check(self, name: str, write: bool = False) -> None:
        if not self.has(name):
            raise PropertyError(self._unknown_message(name))
        if write:
            node = self.node(name)
            if not node.get_attribute(jsbsim.Attribute.WRITE):
                raise PropertyError(f"property {name!r} of {self.name} is read-only")

    def _unknown_message(self, name: str) -> str:
        catalog = [p.split(" (")[0] for p in self.fdm.get_property_catalog()]
        near = difflib.get_close_matches(name, catalog, n=5, cutoff=0.6)
        msg = f"unknown JSBSim property {name!r} for {self.name}"
        if near:
            msg += f"; did you mean {', '.join(repr(c) for c in near)}?"
        return msg + " (writing it would silently create a new, unused property)"

    def get(self, name: str) -> float:
        """Value of property ``name`` [its JSBSim unit]; an unknown name raises PropertyError."""
        return self.node(name).get_double_value()

    def set(self, name: str, value: float) -> None:
        """Write property ``name``; unknown or read-only names raise PropertyError."""
        node = self._writable.get(name)
        if node is None:
            self._check(name, write=True)
            node = self._writable[name] = self.node(name)
        node.set_double_value(float(value))

    def node(self, name: str):
        """Cached ``FGPropertyNode`` of ``name`` (``get_double_value``/``set_double_value``).

        For hot loops (a tenth of ``get_property_value``'s cost). Unknown names raise
        :class:`PropertyError`; a node
        never creates a property.
        """
        node = self._nodes.get(name)
        if node is None:
            if not self.has(name):
                raise PropertyError(self._unknown_message(name))
            node = self._pm.get_node(name, False)
            self._nodes[name] = node
        return node

    def set_if_present(self, name: str, value: float) -> bool:
        """Write ``name`` if the model has it (for optional systems such as gear or flaps)."""
        if self.has(name):
            self.node(name).set_double_value(float(value))
            return True
        return False

    # -- engines and mass ---------------------------------------------------------------------
    @property
    def n_engines(self) -> int:
        """Number of engines."""
        return int(self.fdm.get_propulsion().get_num_engines())

    @property
    def engines(self) -> tuple[EngineInfo, ...]:
        """Every engine: kind, files, thruster location [in] and orientation [rad]."""
        out = []
        for i in range(self.n_engines):
            efile, kind, tfile, is_prop = (
                self._xml_engines[i] if i < len(self._xml_engines) else ("", "unknown", "", False)
            )
            base = f"propulsion/engine[{i}]"
            loc = tuple(
                self.get(f"{base}/{a}-position")
                if self.has(f"{base}/{a}-position")
                else float("nan")
                for a in "xyz"
            )
            pitch = (
                self.get(f"{base}/pitch-angle-rad") if self.has(f"{base}/pitch-angle-rad") else 0.0
            )
            yaw = self.get(f"{base}/yaw-angle-rad") if self.has(f"{base}/yaw-angle-rad") else 0.0
            out.append(EngineInfo(i, kind, efile, tfile, is_prop, loc, pitch, yaw))
        return tuple(out)

    @property
    def retractable_gear(self) -> bool:
        """True when any landing-gear contact is retractable (from the XML).

        Fixed-gear models still have ``gear/gear-pos-norm`` (some, e.g. pa28, scale their gear
        drag by it), so the trim keeps their gear down whatever the condition says.
        """
        return retractable_gear(self.info.path)

    @property
    def propeller(self) -> bool:
        """True when any thruster is a propeller (its torque needs a full trim)."""
        return any(e.propeller or e.kind in PROPELLER_KINDS for e in self.engines)

    def engine_arm_ft(self, index: int) -> tuple[float, float, float]:
        """Thruster position relative to the c.g. in body axes [ft] (x fwd, y right, z down).

        The structural frame has x aft and z up, so body ``x = -(x_s - x_cg)``,
        ``z = -(z_s - z_cg)``. Valid after ``run_ic`` (the c.g. is computed there).
        """
        e = self.engines[index]
        cg = (self.get("inertia/cg-x-in"), self.get("inertia/cg-y-in"), self.get("inertia/cg-z-in"))
        dx, dy, dz = (e.location_in[k] - cg[k] for k in range(3))
        return (-dx / 12.0, dy / 12.0, -dz / 12.0)

    @property
    def mass_slug(self) -> float:
        """Total mass [slug]."""
        return self.get("inertia/mass-slugs")

    @property
    def weight_lbf(self) -> float:
        """Total weight [lbf]."""
        return self.get("inertia/weight-lbs")

    @property
    def iyy_slugft2(self) -> float:
        """Pitch moment of inertia about the c.g. [slug·ft²]."""
        return self.get("inertia/iyy-slugs_ft2")

    @property
    def cg_in(self) -> tuple[float, float, float]:
        """Centre of gravity in the structural frame [in]."""
        return tuple(self.get(f"inertia/cg-{a}-in") for a in "xyz")

    # -- running ------------------------------------------------------------------------------
    def run_frames(self, n: int) -> bool:
        """Run ``n`` frames of ``dt``; False if JSBSim asked to stop."""
        run = self.fdm.run
        for _ in range(int(n)):
            if not run():
                return False
        return True

    def reset(self, steady: bool = True) -> None:
        """Back to the initial conditions (``ic/…``) with the engines running again.

        ``reset_to_initial_conditions`` stops the engines, so they are started again:
        ``propulsion/set-running = -1``, which also sets every throttle and mixture to 1 and
        iterates the engines to their steady state there. With ``steady=False`` each engine
        is only started (``FGEngine::InitRunning``), for a caller that writes its own
        commands and finds the engines' steady state itself
        (:func:`~linval.nonlinear.trim.restore_trim`): the full-throttle iteration is then
        wasted, and on a governed turboprop it is the largest part of a flight's start (the
        flights are bit-identical either way on the A4, 737, c172p and DHC6,
        tests/test_restore.py).
        """
        self.fdm.set_dt(self.dt)
        self.fdm.reset_to_initial_conditions(0)
        if steady:
            self.fdm["propulsion/set-running"] = -1
        else:
            prop = self.fdm.get_propulsion()
            for i in range(prop.get_num_engines()):
                prop.get_engine(i).init_running()
        self.apply_integrators()

    def apply_integrators(self) -> None:
        """Write :attr:`integrators` (property → JSBSim integrator code) to the executive.

        ``reset_to_initial_conditions`` puts JSBSim's defaults back, so this runs after every
        reset (:meth:`reset` and the trim do it).
        """
        for prop, code in self.integrators.items():
            self.set(prop, code)

    @property
    def time(self) -> float:
        """Simulation time [s]."""
        return float(self.fdm.get_sim_time())

    def fg_linearization(self) -> FGLinearizationResult:
        """Run ``jsbsim.FGLinearization`` here, about the current state, and return its
        matrices, leaving this session usable.

        :func:`linval.nonlinear.linearize.fg_linearization` runs it in a freshly trimmed
        scratch session instead, leaving this one untouched (trimming is not this module's
        business: :mod:`linval.nonlinear.trim` builds on the session).

        Notes
        -----
        ``FGLinearization`` leaves ``dt = 0`` (a nested integration suspend that
        ``resume_integration`` does not undo), enables output and overwrites the initial
        conditions with values that no ``ic/`` write fully clears (a 1e-13 ft/s vertical IC
        wind, ψ = 2π). dt and output are restored here; the initial conditions cannot be, so
        after an in-place run :func:`linval.nonlinear.trim.reset_to_trim` refuses to claim a
        bit-identical trim. :func:`linval.nonlinear.linearize.fg_linearization` with a
        condition avoids all of this (it costs one load and one trim, a fraction of
        ``FGLinearization`` itself).
        """
        dt = self.fdm.get_delta_t()
        self.ic_overwritten = True
        try:
            lin = jsbsim.FGLinearization(self.fdm)
            A, B, C, D = (np.array(m, dtype=float) for m in lin.state_space)
            res = FGLinearizationResult(
                A,
                B,
                C,
                D,
                tuple(lin.x_names),
                tuple(lin.x_units),
                tuple(lin.u_names),
                tuple(lin.u_units),
                tuple(lin.y_names),
                np.array(lin.x0, dtype=float),
                np.array(lin.u0, dtype=float),
            )
        finally:
            if self.fdm.integration_suspended():
                self.fdm.resume_integration()
            self.fdm.set_dt(dt)
            self.fdm.disable_output()
        return res


TrimFailure = jsbsim.TrimFailureError  #: JSBSim's trim failure, for trim.py to catch
JSBSimError = jsbsim.BaseError  #: base of every error the jsbsim package raises
