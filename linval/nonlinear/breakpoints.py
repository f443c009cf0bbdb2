"""Table breakpoints at a trim: one-sided differences beside the central ones (no jsbsim).

JSBSim's tables interpolate linearly, so a function of a state is piecewise linear and a round
trim (M0.6, 20000 ft) often sits exactly on a breakpoint, where the central difference of the
linearisation is the mean of two different slopes. The linearisations
(:func:`linval.nonlinear.linearize.linearize`, :func:`linval.nonlinear.lateral.linearize_axis`,
:func:`linval.validation.model.atmosphere_coupling`) hand their ``f(x0)``, ``f(x0 ± h)`` here:

* **suspect** — the forward and backward differences ``(f(x0+h) − f0)/h`` and
  ``(f0 − f(x0−h))/h`` differ by more than :data:`SUSPECT_REL` of the entry. The entry is
  measured against ``max(|central|, SCALE_FLOOR · row scale / h)``, the row scale being the
  largest change any column's step makes in that row (``max_k |central_k h_k|``): a
  near-zero entry (a coupling term that is rounding noise) is judged against the row, never
  against itself, and units never mix (each row is compared with itself).
* **kink** — a suspect entry is re-evaluated at ``±h/2`` (:class:`Column` ``half``). For a
  smooth function ``forward − backward ≈ h f''``: it halves with the step (ratio 0.5). At a
  kink it is the slope jump and does not shrink (ratio 1). A ratio above :data:`KINK_RATIO`
  is a breakpoint at the trim. Only suspects cost evaluations.

:func:`scan_tables` reads every ``<table>`` of an aircraft (its own XML, its FCS/system files
and engine files) with its independent variables, breakpoints and owner (function, FCS
component, engine function); :func:`tables_at` picks those breaking at the current value of a
variable, and :func:`clear_offset` suggests a nearby trim off every breakpoint of it.

The record of a breakpoint (:meth:`Kink.to_dict`) is the contract of
``LinearModel.condition["breakpoints"]`` and of the ``--json`` outputs: ``row, column,
central, forward, backward, relative_difference, property`` plus ``ratio, step, variable,
value, breakpoint, tables, clear``. Rows are ``udot, wdot, qdot, vdot, pdot, rdot`` (the
accelerations) and ``thrust`` (total thrust [lbf], :func:`atmosphere_coupling`'s ``T_u, T_w,
T_h``).
"""

from __future__ import annotations

import functools
import math
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

#: Forward and backward differences this far apart (relative) make an entry suspect [1].
#: Smooth but curved entries at linval's steps (1e-4 V0, 5 ft) differ by up to ~0.8 % (the A4's u̇/w,
#: ẇ/θ and its height column), which the half step would clear at two evaluations each;
#: a slope jump below 1 % moves no diagnosis (the F80C's ẇ/u 0.59 % and u̇/w 0.49 % go unlisted).
SUSPECT_REL: float = 1e-2
#: An entry is measured against at least this fraction of its row's scale (the largest change
#: any column's step makes in the row) [1]: rounding noise on a near-zero entry is no kink.
SCALE_FLOOR: float = 1e-3
#: Ratio of (forward − backward) at h/2 to that at h above which the difference did not
#: shrink with the step: a kink (smooth: 0.5; a kink at the trim: 1).
KINK_RATIO: float = 0.75
#: How far a suggested trim moves off the breakpoint: this fraction of the value, at most half
#: the way to the neighbouring breakpoint (so ± the step and a small manoeuvre stay on one side).
CLEAR_FRACTION: float = 0.05

#: Row names: the accelerations of the linearisations, and total thrust.
ACCELERATION_ROWS: dict[str, str] = {
    "accelerations/udot-ft_sec2": "udot",
    "accelerations/vdot-ft_sec2": "vdot",
    "accelerations/wdot-ft_sec2": "wdot",
    "accelerations/pdot-rad_sec2": "pdot",
    "accelerations/qdot-rad_sec2": "qdot",
    "accelerations/rdot-rad_sec2": "rdot",
}
THRUST_ROW = "thrust"

#: One-sided evaluations: (f(x0+h), f(x0−h), achieved +offset, achieved −offset).
Pair = tuple[np.ndarray, np.ndarray, float, float]


# -- the classification ----------------------------------------------------------------------------
def one_sided(
    f0: float, fp: float, fm: float, dxp: float, dxm: float
) -> tuple[float, float, float]:
    """``(central, forward, backward)`` from ``f(x0) = f0``, ``f(x0 + dxp) = fp`` and
    ``f(x0 + dxm) = fm`` (``dxp > 0 > dxm``)."""
    central = (fp - fm) / (dxp - dxm)
    return central, (fp - f0) / dxp, (f0 - fm) / (-dxm)


@dataclass
class Column:
    """The evaluations of one perturbed column.

    ``plus``/``minus`` are the rows at ``x0 ± h`` and ``dx_plus``/``dx_minus`` the offsets
    achieved (``±h`` for a state; the surface deflection for a control). ``half()`` evaluates
    the same at ``±h/2`` (called only for a suspect column, once) and ``context`` is what the
    caller wants kept with it (the variables it read, for naming the table).
    """

    name: str
    plus: np.ndarray
    minus: np.ndarray
    dx_plus: float
    dx_minus: float
    half: Callable[[], Pair]
    context: dict[str, Any] = field(default_factory=dict)
    _half: Pair | None = field(default=None, repr=False)

    def halved(self) -> Pair:
        if self._half is None:
            self._half = self.half()
        return self._half

    @property
    def step(self) -> float:
        return 0.5 * (self.dx_plus - self.dx_minus)


@dataclass
class Kink:
    """A breakpoint found at the trim in one entry (row, column)."""

    row: str
    column: str
    central: float
    forward: float
    backward: float
    relative_difference: float
    ratio: float
    step: float
    property: str | None = None
    variable: str | None = None
    value: float | None = None
    breakpoint: float | None = None
    tables: list[dict[str, Any]] = field(default_factory=list)
    clear: dict[str, float] | None = None

    def to_dict(self) -> dict[str, Any]:
        return {
            "row": self.row,
            "column": self.column,
            "central": float(self.central),
            "forward": float(self.forward),
            "backward": float(self.backward),
            "relative_difference": float(self.relative_difference),
            "property": self.property,
            "ratio": float(self.ratio),
            "step": float(self.step),
            "variable": self.variable,
            "value": self.value,
            "breakpoint": self.breakpoint,
            "tables": list(self.tables),
            "clear": self.clear,
        }


def row_scales(f0: np.ndarray, columns: Sequence[Column]) -> np.ndarray:
    """Per row, the largest change any column's step makes: ``max_k |f(x0+h_k) − f(x0−h_k)|/2``."""
    scale = np.zeros(len(f0))
    for c in columns:
        scale = np.maximum(scale, 0.5 * np.abs(np.asarray(c.plus) - np.asarray(c.minus)))
    return scale


def relative_difference(
    central: float, forward: float, backward: float, step: float, row_scale: float
) -> float:
    """``|forward − backward|`` relative to ``max(|central|, SCALE_FLOOR · row_scale / step)``
    (0 where the row does not move at all)."""
    denom = max(abs(central), SCALE_FLOOR * row_scale / abs(step))
    return abs(forward - backward) / denom if denom > 0 else 0.0


def find_kinks(
    rows: Sequence[str],
    f0: np.ndarray,
    columns: Sequence[Column],
    *,
    suspect_rel: float = SUSPECT_REL,
    kink_ratio: float = KINK_RATIO,
    half_check: bool = True,
    only: Callable[[str, str], bool] | None = None,
) -> list[tuple[Kink, Column]]:
    """The entries of ``columns`` (rows named ``rows``, trim values ``f0``) where the trim sits
    on a kink (rule in the module docstring). ``half_check=False`` skips the ±h/2 test (every
    suspect is then called a kink: for showing what the test is for); ``only(row, column)``
    limits the entries judged (the row scales still come from every entry)."""
    f0 = np.asarray(f0, dtype=float)
    scales = row_scales(f0, columns)
    out: list[tuple[Kink, Column]] = []
    for col in columns:
        plus, minus = np.asarray(col.plus, float), np.asarray(col.minus, float)
        for i, row in enumerate(rows):
            if only is not None and not only(row, col.name):
                continue
            c, fw, bw = one_sided(f0[i], plus[i], minus[i], col.dx_plus, col.dx_minus)
            rel = relative_difference(c, fw, bw, col.step, scales[i])
            if not rel > suspect_rel:
                continue
            ratio = 1.0
            if half_check:
                hp, hm, hdp, hdm = col.halved()
                _, fw2, bw2 = one_sided(f0[i], float(hp[i]), float(hm[i]), hdp, hdm)
                ratio = abs(fw2 - bw2) / abs(fw - bw)
                if not ratio > kink_ratio:
                    continue
            out.append((Kink(row, col.name, c, fw, bw, rel, ratio, col.step), col))
    return out


def is_kinked(f0: float, plus: float, minus: float, dxp: float, dxm: float) -> bool:
    """One value's own one-sided slopes differ by more than :data:`SUSPECT_REL` of the larger
    (for checking that a candidate table's output itself kinks)."""
    _, fw, bw = one_sided(f0, plus, minus, dxp, dxm)
    big = max(abs(fw), abs(bw))
    return big > 0 and abs(fw - bw) > SUSPECT_REL * big


# -- the tables of an aircraft ---------------------------------------------------------------------
@dataclass(frozen=True)
class Table:
    """One ``<table>``: its owner and, per independent variable, its breakpoints.

    ``owner`` is the JSBSim property holding the owner's value where one exists (a
    ``<function name>``, an FCS component's output, ``propulsion/engine[i]/NAME`` for an engine
    function), ``label`` a description (``"propulsion J33-A-35 MilThrust table"``),
    ``kind`` ``"engine"``, ``"aerodynamics"``, ``"fcs"`` or ``"other"``.
    """

    owner: str | None
    label: str
    kind: str
    file: str
    variables: tuple[tuple[str, tuple[float, ...]], ...]

    def breakpoints(self, variable: str) -> tuple[float, ...]:
        out: list[float] = []
        for v, bps in self.variables:
            if v == variable:
                out.extend(bps)
        return tuple(sorted(set(out)))


def _numbers(text: str | None) -> list[list[float]]:
    rows = []
    for line in (text or "").splitlines():
        try:
            vals = [float(t) for t in line.split()]
        except ValueError:
            return []
        if vals:
            rows.append(vals)
    return rows


def parse_table(el: ET.Element) -> tuple[tuple[str, tuple[float, ...]], ...]:
    """``((variable, breakpoints), …)`` of one ``<table>`` element: the ``row`` variable's
    breakpoints are the first column of its data, ``column``'s the first line of a 2-D table,
    ``table``'s the ``breakPoint`` attributes of a 3-D table's ``<tableData>``."""
    lookups: dict[str, str] = {}
    for iv in el.findall("independentVar"):
        name = (iv.text or "").strip().lstrip("-")
        if name:
            lookups[iv.get("lookup", "row")] = name
    datas = el.findall("tableData")
    if not datas or "row" not in lookups:
        return ()
    rowbp: set[float] = set()
    colbp: set[float] = set()
    for d in datas:
        rows = _numbers(d.text)
        if not rows:
            continue
        if "column" in lookups:
            colbp.update(rows[0])
            rowbp.update(r[0] for r in rows[1:])
        else:
            rowbp.update(r[0] for r in rows)
    out = [(lookups["row"], tuple(sorted(rowbp)))]
    if "column" in lookups:
        out.append((lookups["column"], tuple(sorted(colbp))))
    if "table" in lookups:
        tb = []
        for d in datas:
            try:
                tb.append(float(d.get("breakPoint", "nan")))
            except ValueError:
                continue
        out.append((lookups["table"], tuple(sorted(b for b in tb if math.isfinite(b)))))
    return tuple(out)


def _property_name(name: str) -> str:
    """JSBSim's property for an FCS component named ``name`` without an ``<output>``."""
    return "fcs/" + name.strip().lower().replace(" ", "-")


def tables_in(root: ET.Element, file: str, *, engine: tuple[int, str] | None = None) -> list[Table]:
    """The tables under ``root`` (one parsed file); ``engine`` = (index, name) for an engine
    file, whose functions are ``propulsion/engine[index]/NAME``."""
    parents = {c: p for p in root.iter() for c in p}
    out = []
    for el in root.iter("table"):
        variables = parse_table(el)
        if not variables:
            continue
        owner, label, kind = None, "", "other"
        node: ET.Element | None = el
        path = []
        while node is not None:
            path.append(node)
            node = parents.get(node)
        tags = {n.tag for n in path}
        if engine is not None:
            kind = "engine"
        elif "aerodynamics" in tags:
            kind = "aerodynamics"
        elif tags & {"flight_control", "autopilot", "system", "channel"}:
            kind = "fcs"
        elif "propulsion" in tags:
            kind = "engine"
        if el.get("name"):
            owner, label = el.get("name"), f"table {el.get('name')}"
        for n in path[1:]:
            if owner is not None:
                break
            name = n.get("name")
            if not name:
                continue
            if n.tag == "function":
                if engine is not None and "/" not in name:
                    owner = f"propulsion/engine[{engine[0]}]/{name}"
                    label = f"propulsion {engine[1]} {name} table"
                else:
                    owner, label = name, f"{name} table"
            elif parents.get(n) is not None and parents[n].tag == "channel":
                out_el = n.find("output")
                owner = (out_el.text or "").strip() if out_el is not None else _property_name(name)
                label = f"FCS {n.tag} {name!r}"
        if not label:
            label = f"table in {Path(file).name}"
        out.append(Table(owner, label, kind, file, variables))
    return out


def _parse(path: Path) -> ET.Element | None:
    try:
        return ET.parse(path).getroot()
    except (ET.ParseError, OSError):
        return None


def scan_tables(
    xml: str | Path, based_on: str = "", engine_dir: str = "", systems_dir: str = ""
) -> tuple[Table, ...]:
    """Every table of the aircraft ``xml``: its own, its system/FCS files' and its engines'
    (one entry per engine for an engine file, the owner property naming the engine index).
    Cached per file and modification time."""
    p = Path(xml)
    mtime = p.stat().st_mtime_ns if p.exists() else 0
    return _scan_cached(str(p), based_on, engine_dir, systems_dir, mtime)


@functools.lru_cache(maxsize=64)
def _scan_cached(
    xml: str, based_on: str, engine_dir: str, systems_dir: str, mtime: int
) -> tuple[Table, ...]:
    from linval.nonlinear.catalogue import BUNDLED_ROOT, find_file, search_dirs

    path = Path(xml)
    root = _parse(path)
    if root is None:
        return ()
    tables = tables_in(root, str(path))
    sdirs = search_dirs(path, based_on, "Systems", "systems", systems_dir)
    for tag in ("flight_control", "autopilot", "system", "aerodynamics"):
        for el in root.iter(tag):
            f = el.get("file")
            found = find_file(f, sdirs) if f else None
            sub = _parse(found) if found is not None else None
            if sub is not None:
                tables += tables_in(sub, str(found))
    edirs = [path.parent / "Engines", path.parent]
    if based_on:
        edirs.append(BUNDLED_ROOT / "aircraft" / based_on / "Engines")
    if engine_dir:
        edirs.append(Path(engine_dir))
    edirs.append(BUNDLED_ROOT / "engine")
    prop = root.find("propulsion")
    for i, eng in enumerate(prop.findall("engine") if prop is not None else []):
        thruster = eng.find("thruster")
        for f in (eng.get("file", ""), "" if thruster is None else thruster.get("file", "")):
            found = find_file(f, edirs) if f else None
            sub = _parse(found) if found is not None else None
            if sub is not None:
                tables += tables_in(sub, str(found), engine=(i, Path(f).stem))
    return tuple(tables)


def variables(tables: Iterable[Table]) -> tuple[str, ...]:
    """Every independent variable of ``tables``, once, in order."""
    seen: dict[str, None] = {}
    for t in tables:
        for v, _ in t.variables:
            seen.setdefault(v, None)
    return tuple(seen)


def tables_at(
    tables: Iterable[Table], values: Mapping[str, float], moved: Mapping[str, float]
) -> list[tuple[Table, str, float]]:
    """``(table, variable, breakpoint)`` for each table with a breakpoint at the current value
    of a variable that moved under the perturbation: ``|value − breakpoint|`` within a quarter
    of its change ``moved[variable]`` (a kink further off does not survive the ±h/2 test) or
    1e-9 relative."""
    out = []
    for t in tables:
        for v, bps in t.variables:
            dv = abs(moved.get(v, 0.0))
            if v not in values or not dv > 0:
                continue
            x = values[v]
            for b in bps:
                if abs(x - b) <= max(0.25 * dv, 1e-9 * max(1.0, abs(b))):
                    out.append((t, v, b))
                    break
    return out


#: The trim knob a table variable maps to, and the exponent of that variable in Mach (a speed
#: in proportion to M, dynamic pressure to M²), or an altitude.
_SPEED_VARS = {
    "velocities/mach": 1.0,
    "velocities/vt-fps": 1.0,
    "velocities/vc-kts": 1.0,
    "velocities/vc-fps": 1.0,
    "velocities/ve-kts": 1.0,
    "velocities/vtrue-kts": 1.0,
    "aero/qbar-psf": 2.0,
}
_ALTITUDE_VARS = (
    "position/h-sl-ft",
    "atmosphere/density-altitude",
    "atmosphere/pressure-altitude",
    "position/h-agl-ft",
)


def clear_offset(value: float, breakpoints: Sequence[float]) -> float | None:
    """The offset from ``value`` (on a breakpoint) to a nearby point off every breakpoint:
    :data:`CLEAR_FRACTION` of ``|value|`` (or of the neighbouring interval at 0), at most half
    the way to the neighbouring breakpoint; upward unless the interval below allows more."""
    bps = sorted(set(float(b) for b in breakpoints))
    above = [b for b in bps if b > value + 1e-12 * max(1.0, abs(value))]
    below = [b for b in bps if b < value - 1e-12 * max(1.0, abs(value))]
    gap_up = above[0] - value if above else math.inf
    gap_dn = value - below[-1] if below else math.inf
    want = CLEAR_FRACTION * abs(value)
    if want == 0.0:
        finite = [g for g in (gap_up, gap_dn) if math.isfinite(g)]
        if not finite:
            return None
        want = CLEAR_FRACTION * min(finite)
    up = min(want, 0.5 * gap_up)
    dn = min(want, 0.5 * gap_dn)
    return up if up >= dn else -dn


def suggest_clear(
    variable: str, value: float, breakpoints: Sequence[float], mach: float
) -> dict[str, float] | None:
    """A nearby trim off the breakpoint, as a flight-condition change: ``{"mach": M}`` for a
    speed-like variable (scaled from its own offset), ``{"altitude_offset_ft": dh}`` for an
    altitude; None for a variable no trim knob sets directly (α, a surface)."""
    off = clear_offset(value, breakpoints)
    if off is None or (value == 0 and variable in _SPEED_VARS):
        return None
    if variable in _SPEED_VARS and math.isfinite(mach):
        new = mach * (1.0 + off / value) ** (1.0 / _SPEED_VARS[variable])
        return {"mach": round(new, 3)}
    if variable in _ALTITUDE_VARS:
        return {"altitude_offset_ft": round(off, -1) or math.copysign(10.0, off)}
    return None


_KIND_ORDER = {"engine": 0, "aerodynamics": 1, "fcs": 2, "other": 3}


def attribute(
    kink: Kink,
    tables: Sequence[Table],
    v0: Mapping[str, float],
    vp: Mapping[str, float],
    vm: Mapping[str, float],
    dx: tuple[float, float],
    *,
    mach: float = math.nan,
) -> Kink:
    """Name the tables behind ``kink``: those with a breakpoint at the trim value ``v0`` of a
    variable that moved between ``vm`` and ``vp`` (the values read at ``x0 ± h/2``, offsets
    ``dx``), less those whose owner's value is readable and smooth there (``kinks`` False: not
    the cause); those whose owner kinks itself first, then engine, aerodynamic, FCS tables;
    only engine tables for the ``thrust`` row. Fills ``property`` (the first),
    ``variable, value, breakpoint`` (its), ``tables`` (all: ``property, label, variable,
    breakpoint, kinks``) and ``clear`` (:func:`suggest_clear` per variable involved)."""
    moved = {v: max(abs(vp.get(v, x) - x), abs(vm.get(v, x) - x)) for v, x in v0.items()}
    found = []
    for t, var, b in tables_at(tables, v0, moved):
        kinks = None
        if t.owner is not None and t.owner in v0 and t.owner in vp and t.owner in vm:
            kinks = is_kinked(v0[t.owner], vp[t.owner], vm[t.owner], *dx)
        found.append((t, var, b, kinks))
    found = [f for f in found if f[3] is not False]  # its own value is smooth: not the cause
    if kink.row == THRUST_ROW and any(t.kind == "engine" for t, *_ in found):
        found = [f for f in found if f[0].kind == "engine"]
    found.sort(key=lambda f: (f[3] is None, _KIND_ORDER.get(f[0].kind, 9)))
    seen = set()
    kink.tables = []
    for t, var, b, kinks in found:
        key = (t.owner, t.label, var)
        if key in seen:
            continue
        seen.add(key)
        kink.tables.append(
            {
                "property": t.owner,
                "label": t.label,
                "variable": var,
                "breakpoint": b,
                "kinks": kinks,
            }
        )
    if not kink.tables:
        return kink
    first = kink.tables[0]
    kink.property = first["property"] or first["label"]
    kink.variable, kink.breakpoint = first["variable"], float(first["breakpoint"])
    kink.value = float(v0[kink.variable])
    clear: dict[str, float] = {}
    for entry in kink.tables:
        var = entry["variable"]
        bps = [b for t in tables for b in t.breakpoints(var)]
        for k, v in (suggest_clear(var, float(v0[var]), bps, mach) or {}).items():
            clear.setdefault(k, v)
    kink.clear = clear or None
    return kink
