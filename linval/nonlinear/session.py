"""The JSBSim session: the only module of linval that imports :mod:`jsbsim`.

A :class:`Session` owns one ``jsbsim.FGFDMExec`` loaded with one aircraft. It resolves the
aircraft name along the search path (:func:`search_roots`): the user's directories
(``--aircraft-path``, ``$LINVAL_AIRCRAFT_PATH``), then ``jsbsim_models/`` (linval's fixed copies
of bundled aircraft that fail to load, and its generated aircraft), then the aircraft bundled
with the ``jsbsim`` wheel. Before loading, a child process checks that JSBSim will not abort on
the model (:mod:`linval.nonlinear.probe`). It loads quietly and guards every property
access: JSBSim silently *creates* a property when a misspelled name is
written, so :meth:`Session.set` refuses names that do not exist.

Hot loops use :meth:`Session.node`, a cached ``FGPropertyNode`` whose ``get_double_value`` /
``set_double_value`` cost about 0.03 µs, against 0.3 µs for ``get_property_value``.
"""

from __future__ import annotations

import difflib
import functools
import json
import math
import os
import re
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from linval.errors import AircraftError, PropertyError, unknown
from linval.paths import AIRCRAFT_PATH_ENV, add_aircraft_path, aircraft_path, aircraft_path_added

os.environ.setdefault("JSBSIM_DEBUG", "0")  # before the first FGFDMExec: no banner, no chatter
import jsbsim  # must follow the environment setting above

jsbsim.set_logger(jsbsim.DefaultLogger(jsbsim.LogLevel.FATAL))  # silence trim-failure chatter

#: Simulation time step [s]. With the integrators below, an A4 (M0.7, 15000 ft) elevator
#: doublet against the exact zero-order-hold solution of its own linearisation (1e-5 rad, so
#: nonlinearity is negligible): worst-sample pitch-rate error 1.25 %, RMS 0.36 % of peak at
#: 1/240 s (JSBSim's default integrators: 1.67 %, 0.67 %); the worst samples sit at the input's
#: discontinuities and halve with dt. 1/480 s halves them again for twice the cost; 1/240 s
#: keeps a 60 s flight at 14 400 steps (~75 ms). Measurements: docs/jsbsim.md.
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

#: Environment variable that replaces linval's own model directory (``jsbsim_models/``).
MODELS_ENV = "LINVAL_MODELS"


#: Root directory of the aircraft, engines and systems shipped with the ``jsbsim`` wheel.
BUNDLED_ROOT = Path(jsbsim.get_default_root_dir())

#: States the FCS pitch chain may feed back; their presence means the pitch channel is closed.
_FEEDBACK_PREFIXES = (
    "velocities/",
    "accelerations/",
    "aero/alpha",
    "attitude/",
    "aero/beta",
    "aero/qbar",
    "imu/",
    "sensors/",
)
_SCHEDULE_PREFIXES = ("velocities/mach", "aero/qbar", "velocities/vc", "position/h")

#: Engine XML root tags and the kind linval reports.
_ENGINE_KINDS = {
    "turbine_engine": "turbine",
    "piston_engine": "piston",
    "turboprop_engine": "turboprop",
    "rocket_engine": "rocket",
    "electric_engine": "electric",
}
_PROPELLER_KINDS = ("piston", "turboprop", "electric")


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


def models_dir() -> Path:
    """Directory of linval's own models: ``$LINVAL_MODELS`` or the shipped ``jsbsim_models``
    (the repository's in a checkout, the package's copy in a wheel)."""
    env = os.environ.get(MODELS_ENV)
    if env:
        return Path(env).expanduser().resolve()
    from linval.paths import data_dir

    return data_dir("jsbsim_models")


@dataclass(frozen=True)
class SearchRoot:
    """One place aircraft are looked up in.

    Parameters
    ----------
    source : str
        ``"user"`` (``--aircraft-path`` / ``$LINVAL_AIRCRAFT_PATH``), ``"jsbsim_models"``
        (linval's models) or ``"bundled"`` (shipped with jsbsim).
    path : Path
        The directory as the user gave it.
    aircraft : Path
        The directory holding ``NAME/NAME.xml`` (``path/aircraft`` for a JSBSim root).
    engine, systems : Path
        Where JSBSim looks for engine and system files the aircraft's own folder lacks: the
        root's ``engine/`` and ``systems/`` when it has them, else JSBSim's bundled ones.
    only : str
        For a ``path`` that is itself one aircraft folder, its name (else ``""``).
    """

    source: str
    path: Path
    aircraft: Path
    engine: Path
    systems: Path
    only: str = ""


def _user_root(d: Path) -> SearchRoot:
    engine, systems = BUNDLED_ROOT / "engine", BUNDLED_ROOT / "systems"
    if (d / "aircraft").is_dir():  # a JSBSim root
        eng, sysd = d / "engine", d / "systems"
        return SearchRoot(
            "user",
            d,
            d / "aircraft",
            eng if eng.is_dir() else engine,
            sysd if sysd.is_dir() else systems,
        )
    if (d / f"{d.name}.xml").is_file():  # one aircraft folder
        return SearchRoot("user", d, d.parent, engine, systems, only=d.name)
    return SearchRoot("user", d, d, engine, systems)  # a folder of aircraft folders


def search_roots() -> list[SearchRoot]:
    """Where aircraft names are looked up, first match wins: the user's directories
    (:func:`aircraft_path`), linval's models (:func:`models_dir`), JSBSim's bundled aircraft."""
    roots = [_user_root(d) for d in aircraft_path() if d.is_dir()]
    mine = models_dir()
    if mine.is_dir():
        roots.append(
            SearchRoot(
                "jsbsim_models", mine, mine, BUNDLED_ROOT / "engine", BUNDLED_ROOT / "systems"
            )
        )
    roots.append(
        SearchRoot(
            "bundled",
            BUNDLED_ROOT / "aircraft",
            BUNDLED_ROOT / "aircraft",
            BUNDLED_ROOT / "engine",
            BUNDLED_ROOT / "systems",
        )
    )
    return roots


# -- aircraft catalogue ---------------------------------------------------------------------------
@dataclass(frozen=True)
class AircraftInfo:
    """An aircraft linval can load.

    Parameters
    ----------
    name : str
        The name to pass to :class:`Session` (the model file's stem).
    source : str
        ``"user"`` (the user's aircraft path), ``"jsbsim_models"`` (linval's own models) or
        ``"bundled"`` (shipped with jsbsim).
    path : str
        The model's XML file.
    based_on : str
        For a ``jsbsim_models`` copy, the bundled aircraft it was made from (else ``""``).
    root : str
        The search directory it was found in (as given on the aircraft path).
    engine_dir, systems_dir : str
        JSBSim's engine and systems paths for loading it (``""``: the bundled ones).
    shadows : tuple of str
        The XML files of aircraft of the same name later on the search path, which this one
        hides.

    Attributes
    ----------
    pitch_channel : str
        ``"direct"`` when the elevator command reaches the surface through gains and sums only,
        otherwise the reason it does not (``"fly-by-wire"``, ``"rate-limited"``,
        ``"scheduled gain"``, ``"autopilot"``, ``"actuator lag"``, ``"no elevator"``).
    """

    name: str
    source: str
    path: str
    based_on: str = ""
    root: str = ""
    engine_dir: str = ""
    systems_dir: str = ""
    shadows: tuple[str, ...] = ()

    @property
    def pitch_channel(self) -> str:
        # read on demand (cached per file): parsing the FCS files is 50 ms a model, which a
        # session that only flies does not need
        return pitch_channel(self.path, self.based_on, self.systems_dir)

    @property
    def direct(self) -> bool:
        """True when the pitch channel is a direct linkage (good for open-loop comparison)."""
        return self.pitch_channel == "direct"


def _model_dirs() -> Iterator[tuple[str, Path]]:
    for r in search_roots():
        yield r.source, r.aircraft


def _scan(root: SearchRoot) -> Iterator[tuple[str, Path]]:
    if not root.aircraft.is_dir():
        return
    if root.only:
        dirs = [root.aircraft / root.only]
    else:
        dirs = sorted(p for p in root.aircraft.iterdir() if p.is_dir())
    for d in dirs:
        xml = d / f"{d.name}.xml"
        if xml.is_file() and _is_aircraft(xml):
            yield d.name, xml


def _catalogue() -> dict[str, tuple[SearchRoot, Path, list[Path]]]:
    """name -> (root, xml, shadowed xmls), first root first."""
    found: dict[str, tuple[SearchRoot, Path, list[Path]]] = {}
    for root in search_roots():
        for name, xml in _scan(root):
            if name in found:
                found[name][2].append(xml)
            else:
                found[name] = (root, xml, [])
    return found


def _find_models() -> dict[str, tuple[str, Path]]:
    """name -> (source, xml path), first match on the search path; only directories holding
    <name>.xml whose root element is <fdm_config>."""
    return {name: (root.source, xml) for name, (root, xml, _) in _catalogue().items()}


@functools.lru_cache(maxsize=256)
def _is_aircraft(xml: Path) -> bool:
    # Open the file ourselves: iterparse left to itself keeps it open when we stop at the
    # first element (a ResourceWarning, an error under the test suite's filterwarnings).
    try:
        with open(xml, "rb") as f:
            for _event, elem in ET.iterparse(f, events=("start",)):
                return elem.tag == "fdm_config"
    except (ET.ParseError, OSError):
        return False
    return False


def _based_on(model_dir: Path) -> str:
    meta = model_dir / "linval.json"
    if meta.is_file():
        return str(json.loads(meta.read_text()).get("based_on", ""))
    return ""


def _info(name: str, root: SearchRoot, xml: Path, shadows: list[Path]) -> AircraftInfo:
    based = _based_on(xml.parent) if root.source != "bundled" else ""
    if based and not (BUNDLED_ROOT / "aircraft" / based).is_dir():
        based = ""
    bundled = root.source == "bundled"
    return AircraftInfo(
        name,
        root.source,
        str(xml),
        based,
        str(root.path),
        "" if bundled else str(root.engine),
        "" if bundled else str(root.systems),
        tuple(str(p) for p in shadows),
    )


def list_aircraft() -> list[AircraftInfo]:
    """Every aircraft that can be named to :class:`Session`, sorted by name (case-insensitive).

    The pitch-channel class comes from reading the model's flight-control XML (see
    :func:`pitch_channel`), not from a hard-coded list.
    """
    out = [_info(name, root, xml, sh) for name, (root, xml, sh) in _catalogue().items()]
    return sorted(out, key=lambda a: a.name.lower())


def resolve(aircraft: str) -> AircraftInfo:
    """The :class:`AircraftInfo` of ``aircraft``; unknown names raise with the closest names."""
    models = _catalogue()
    if aircraft not in models:
        lower = {k.lower(): k for k in models}
        if aircraft.lower() in lower:
            aircraft = lower[aircraft.lower()]
        else:
            hint = "; run `linval aircraft` for the list"
            if not aircraft_path():
                hint += (
                    f", or add your own aircraft with --aircraft-path DIR (or ${AIRCRAFT_PATH_ENV})"
                )
            raise AircraftError(unknown("aircraft", aircraft, models) + hint)
    root, xml, shadows = models[aircraft]
    return _info(aircraft, root, xml, shadows)


# -- reading the XML: engines and the pitch channel ------------------------------------------------
def _search_dirs(xml: Path, based_on: str, sub: str, generic: str, shared: str = "") -> list[Path]:
    """Where JSBSim finds a file the model names: its folder's ``sub`` (Systems, Engines), the
    folder itself, the bundled original's for a fixed copy, then the root's shared directory
    (``shared``, or JSBSim's bundled ``generic``)."""
    dirs = [xml.parent / sub, xml.parent]
    if based_on:
        dirs += [BUNDLED_ROOT / "aircraft" / based_on / sub, BUNDLED_ROOT / "aircraft" / based_on]
    if shared:
        dirs.append(Path(shared))
    dirs.append(BUNDLED_ROOT / generic)
    return dirs


def _find_file(name: str, dirs: list[Path]) -> Path | None:
    for d in dirs:
        for cand in (d / name, d / f"{name}.xml"):
            if cand.is_file():
                return cand
    return None


def _fcs_components(xml: Path, based_on: str, systems_dir: str = "") -> list[ET.Element]:
    """All FCS components of the model: its <flight_control>, <autopilot> and <system> files."""
    root = ET.parse(xml).getroot()
    dirs = _search_dirs(xml, based_on, "Systems", "systems", systems_dir)
    blocks = []
    for tag in ("flight_control", "autopilot", "system"):
        for el in root.findall(tag):
            f = el.get("file")
            if f:
                path = _find_file(f, dirs)
                if path is None:
                    continue
                try:
                    blocks.append(ET.parse(path).getroot())
                except ET.ParseError:
                    continue
            else:
                blocks.append(el)
    comps = []
    for block in blocks:
        for channel in block.iter("channel"):
            comps.extend(list(channel))
    return comps


def _component_outputs(comp: ET.Element) -> list[str]:
    outs = [o.text.strip() for o in comp.findall("output") if o.text]
    name = comp.get("name", "")
    if name:
        outs.append(name if "/" in name else "fcs/" + name.lower().replace(" ", "-"))
    return outs


def _component_inputs(comp: ET.Element) -> list[str]:
    refs = []
    for tag in ("input", "independentVar", "property", "test", "default", "value"):
        for el in comp.iter(tag):
            for text in (el.text or "", el.get("value", "")):
                for tok in text.replace("(", " ").replace(")", " ").split():
                    tok = tok.lstrip("-")
                    if "/" in tok:
                        refs.append(tok.split("[")[0] if tok.endswith("]") else tok)
    return refs


@functools.lru_cache(maxsize=256)
def _pitch_channel_cached(xml: str, based_on: str, systems_dir: str = "") -> str:
    comps = _fcs_components(Path(xml), based_on, systems_dir)
    producers: dict[str, ET.Element] = {}
    for c in comps:
        for o in _component_outputs(c):
            producers.setdefault(o, c)
    reasons: set[str] = set()
    target = "fcs/elevator-pos-rad"
    if target not in producers:
        if "fcs/elevator-pos-norm" not in producers:
            return "no elevator"
        target = "fcs/elevator-pos-norm"
        reasons.add("no fcs/elevator-pos-rad")
    seen: set[str] = set()
    todo = [target]
    while todo:
        prop = todo.pop()
        if prop in seen:
            continue
        seen.add(prop)
        if prop.startswith(("ap/", "autopilot/")):
            reasons.add("autopilot")
        comp = producers.get(prop)
        if comp is None:
            if prop.startswith(_SCHEDULE_PREFIXES):
                reasons.add("scheduled gain")
            elif prop.startswith(_FEEDBACK_PREFIXES):
                reasons.add("fly-by-wire")
            continue
        kind = comp.tag
        if kind == "kinematic" or comp.find("rate_limit") is not None:
            reasons.add("rate-limited")
        elif kind in (
            "lag_filter",
            "lead_lag_filter",
            "second_order_filter",
            "actuator",
            "integrator",
            "washout_filter",
            "pid",
        ):
            reasons.add("actuator lag")
        elif kind == "scheduled_gain":
            reasons.add("scheduled gain")
        todo.extend(_component_inputs(comp))
    if "autopilot" in reasons:  # an autopilot loop's own feedback is not the airframe's FCS
        reasons.discard("fly-by-wire")
    order = (
        "autopilot",
        "fly-by-wire",
        "rate-limited",
        "scheduled gain",
        "actuator lag",
        "no fcs/elevator-pos-rad",
    )
    found = [r for r in order if r in reasons]
    return ", ".join(found) if found else "direct"


def pitch_channel(xml: str | Path, based_on: str = "", systems_dir: str = "") -> str:
    """Classify the pitch channel from the flight-control XML.

    Walks back from ``fcs/elevator-pos-rad`` through every FCS component that produces it and
    reports every reason it is not a direct linkage, most serious first, comma-separated:
    an ``ap/`` property in the chain (``"autopilot"``), state feedback (``"fly-by-wire"``), a
    rate limit or kinematic (``"rate-limited"``), a Mach / dynamic-pressure / altitude schedule
    (``"scheduled gain"``), a filter or actuator (``"actuator lag"``), a model whose surface is
    only normalised (``"no fcs/elevator-pos-rad"``); otherwise ``"direct"``.
    """
    try:
        return _pitch_channel_cached(str(xml), based_on, systems_dir)
    except (ET.ParseError, OSError):
        return "unreadable FCS"


_ABS_PROPERTY = re.compile(
    r"(?<![\w.\]\-])/(?:[A-Za-z_][\w\-]*(?:\[\d+\])?/)*"
    r"[A-Za-z_][\w\-]*(?:\[\d+\])?"
)


@functools.lru_cache(maxsize=256)
def _missing_external(xml: str, based_on: str, systems_dir: str = "") -> tuple[str, ...]:
    """Absolute (FlightGear) properties the model reads but nothing in it declares.

    JSBSim alone does not provide ``/controls/...`` or ``/sim/...``; reading one that does not
    exist raises inside ``run()`` where the C++ exception cannot be caught, and aborts the
    whole Python process. Such models must be fixed (a copy in ``jsbsim_models/``).
    """
    path = Path(xml)
    roots = [ET.parse(path).getroot()]
    dirs = _search_dirs(path, based_on, "Systems", "systems", systems_dir)
    for tag in ("flight_control", "autopilot", "system"):
        for el in roots[0].findall(tag):
            f = el.get("file")
            found = _find_file(f, dirs) if f else None
            if found is not None:
                roots.append(ET.parse(found).getroot())
    # Declarations: <property> directly under a system block, component <output>s and names.
    blocks = [r for r in roots if r.tag in ("system", "flight_control", "autopilot")]
    for tag in ("flight_control", "autopilot", "system"):
        blocks += [el for el in roots[0].findall(tag) if not el.get("file")]
    declaration_ids = {id(el) for b in blocks for el in b.findall("property")}
    referenced: set[str] = set()
    declared: set[str] = set()
    for root in roots:
        for el in root.iter():
            if el.tag in ("description", "documentation", "author", "license", "note"):
                continue
            text = el.text or ""
            hits = {h for h in _ABS_PROPERTY.findall(text) if not h.startswith("/fdm/jsbsim")}
            if el.tag == "output" or id(el) in declaration_ids:
                declared.update(hits)
            else:
                referenced.update(hits)
            name = el.get("name", "")
            if name.startswith("/"):
                declared.add(name)
    return tuple(sorted(referenced - declared))


@functools.lru_cache(maxsize=256)
def _retractable_gear(xml: str) -> bool:
    """Any retractable BOGEY contact in the model file (parsed once per file and process:
    4 ms on the A4, which every fresh session of a condition used to pay twice)."""
    root = ET.parse(xml).getroot()
    flags = [
        (c.findtext("retractable") or "0").strip()
        for c in root.iter("contact")
        if c.get("type", "BOGEY") == "BOGEY"
    ]
    return any(f not in ("0", "") for f in flags)


@dataclass(frozen=True)
class EngineInfo:
    """One engine and its thruster, from the XML and the live properties.

    Parameters
    ----------
    index : int
        Engine number (``propulsion/engine[index]``).
    kind : str
        ``"turbine"``, ``"piston"``, ``"turboprop"``, ``"rocket"``, ``"electric"`` or
        ``"unknown"``.
    file : str
        The engine file named in the aircraft XML.
    thruster : str
        The thruster file (``"direct"``, a propeller, a nozzle).
    propeller : bool
        True when the thruster is a propeller (torque: trim in full mode).
    location_in : tuple of float
        Thruster location in the structural frame [in] (x aft, y right, z up).
    pitch_rad, yaw_rad : float
        Thruster orientation [rad] (JSBSim ``pitch-angle-rad``, ``yaw-angle-rad``).
    """

    index: int
    kind: str
    file: str
    thruster: str
    propeller: bool
    location_in: tuple[float, float, float]
    pitch_rad: float
    yaw_rad: float


def _xml_engines(
    xml: Path, based_on: str, engine_dir: str = ""
) -> tuple[tuple[str, str, str, bool], ...]:
    # parsed once per file and modification time: every clone() asks again (the engine
    # identification clones a session per record), and the parse is 30 ms on the c172p
    p = Path(xml)
    return _xml_engines_cached(str(p), based_on, p.stat().st_mtime_ns, engine_dir)


@functools.lru_cache(maxsize=256)
def _xml_engines_cached(
    xml_path: str, based_on: str, mtime_ns: int, engine_dir: str = ""
) -> tuple[tuple[str, str, str, bool], ...]:
    xml = Path(xml_path)
    root = ET.parse(xml).getroot()
    prop = root.find("propulsion")
    if prop is None:
        return []
    edirs = [xml.parent / "Engines", xml.parent]
    if based_on:
        edirs += [BUNDLED_ROOT / "aircraft" / based_on / "Engines"]
    if engine_dir:
        edirs.append(Path(engine_dir))
    edirs.append(BUNDLED_ROOT / "engine")
    out = []
    for eng in prop.findall("engine"):
        efile = eng.get("file", "")
        kind = "unknown"
        path = _find_file(efile, edirs)
        if path is not None:
            kind = _ENGINE_KINDS.get(ET.parse(path).getroot().tag, "unknown")
        thr = eng.find("thruster")
        tfile = "" if thr is None else thr.get("file", "")
        tpath = _find_file(tfile, edirs) if tfile else None
        is_prop = tpath is not None and ET.parse(tpath).getroot().tag == "propeller"
        out.append((efile, kind, tfile, is_prop))
    return tuple(out)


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


def load_paths(info: AircraftInfo) -> tuple[str, str, str]:
    """``(aircraft root, engine path, systems path)`` for ``FGFDMExec.load_model_with_paths``.

    The aircraft root is the directory holding ``NAME/NAME.xml``; JSBSim looks in the aircraft's
    own ``Engines/`` and ``Systems/`` folders first and in these paths second. A fixed copy of a
    bundled aircraft (``based_on``) reads the original's ``Systems/``.
    """
    xml = Path(info.path)
    engine = info.engine_dir or str(BUNDLED_ROOT / "engine")
    systems = info.systems_dir or str(BUNDLED_ROOT / "systems")
    if info.based_on:
        own = BUNDLED_ROOT / "aircraft" / info.based_on / "Systems"
        if own.is_dir():
            systems = str(own)
    if info.source == "bundled":
        return str(BUNDLED_ROOT / "aircraft"), engine, systems
    return str(xml.parent.parent), engine, systems


# -- the session ------------------------------------------------------------------------------
class Session:
    """One loaded JSBSim aircraft.

    Parameters
    ----------
    aircraft : str or AircraftInfo
        Aircraft name (see :func:`list_aircraft`), looked up along :func:`search_roots`.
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
        self._xml_engines = _xml_engines(xml, self.info.based_on, self.info.engine_dir)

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
            for q in _missing_external(str(xml), self.info.based_on, self.info.systems_dir)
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

        For hot loops (~0.03 µs a call). Unknown names raise :class:`PropertyError`; a node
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
        return _retractable_gear(self.info.path)

    @property
    def propeller(self) -> bool:
        """True when any thruster is a propeller (its torque needs a full trim)."""
        return any(e.propeller or e.kind in _PROPELLER_KINDS for e in self.engines)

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
        commands and finds the engines' steady state itself (:func:`restore_trim`): the
        full-throttle iteration is then wasted, and on a governed turboprop it is the largest
        part of a flight's start (DHC6: 1.87 of 1.99 ms; the flights are bit-identical
        either way on the A4, 737, c172p and DHC6, tests/test_restore.py).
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

    def fg_linearization(self, condition=None) -> FGLinearizationResult:
        """Run ``jsbsim.FGLinearization`` and return its matrices, leaving this session usable.

        Parameters
        ----------
        condition : FlightCondition, optional
            If given, the linearisation runs in a scratch session of the same aircraft and
            ``dt``, trimmed at ``condition`` (bit-identical to trimming it here), and this
            session is not touched at all. Without it, it runs here, about the current state.

        Notes
        -----
        ``FGLinearization`` leaves ``dt = 0`` (a nested integration suspend that
        ``resume_integration`` does not undo), enables output and overwrites the initial
        conditions with values that no ``ic/`` write fully clears (a 1e-13 ft/s vertical IC
        wind, ψ = 2π). dt and output are restored here; the initial conditions cannot be, so
        after an in-place run :func:`linval.nonlinear.trim.reset_to_trim` refuses to claim a
        bit-identical trim. Pass ``condition`` to avoid all of this (costs one load + trim,
        5-40 ms, against 70-600 ms for ``FGLinearization`` itself).
        """
        if condition is not None:
            from linval.nonlinear.trim import trim  # here: trim imports session

            scratch = self.clone()
            trim(scratch, condition)
            return scratch.fg_linearization()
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


def jsbsim_version() -> str:
    """Version of the jsbsim package in use."""
    return str(jsbsim.__version__)


TrimFailure = jsbsim.TrimFailureError  #: JSBSim's trim failure, for trim.py to catch
JSBSimError = jsbsim.BaseError  #: base of every error the jsbsim package raises
