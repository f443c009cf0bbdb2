"""Campaign files: named aircraft, conditions, manoeuvres, amplitudes and tolerances → cases.

A campaign TOML (schema in ``docs/campaigns.md``) is read and checked completely before anything
runs: unknown keys (with the closest valid names), bad values and impossible combinations raise
:class:`linval.errors.ConfigError` naming the file, the dotted key and the reason.

Each expanded case is a canonical, JSON-serialisable dict (units explicit, amplitudes already
converted to the input's unit) whose id is a hash of its canonical JSON: the same case always has
the same id, wherever and in whatever order it appears in the file. Names given to conditions
and manoeuvres are labels only and do not enter the id.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import re
import tomllib
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from linval.errors import ConfigError, unknown
from linval.inputs import MAX_SWEEP_POINTS, amplitude, timing
from linval.manoeuvres import SHAPE_ALIASES, SHAPES, canonical_input
from linval.nonlinear.catalogue import resolve_aircraft

#: The runner used when a campaign does not name one.
DEFAULT_RUNNER = "linval.campaign.cases:run_case"
#: Names linval's own runner had before: campaign files and stores written with them keep
#: working (they are read as :data:`DEFAULT_RUNNER`).
RUNNER_ALIASES = {"linval.validate:run_case": DEFAULT_RUNNER}


def canonical_runner(path: str) -> str:
    """``path``, or the runner it is an older name of (:data:`RUNNER_ALIASES`)."""
    return RUNNER_ALIASES.get(path, path)


#: Case kinds: one comparison at one amplitude, or an amplitude sweep → validity limits.
KINDS = ("validate", "sweep")
#: How the axes of a matrix combine.
COMBINE = ("product", "zip")
#: Length of a case id [hex digits of SHA-256]; 64 bits: collisions need ~4e9 cases.
ID_LENGTH = 16

_TOP_KEYS = ("campaign", "conditions", "manoeuvres", "tolerances", "sweep", "matrix")
_CAMPAIGN_KEYS = (
    "name",
    "description",
    "kind",
    "combine",
    "runner",
    "duration",
    "dt",
    "tolerance",
    "aircraft_path",
    "timeout_s",
)
_CONDITION_KEYS = (
    "altitude_ft",
    "mach",
    "kcas",
    "ktas",
    "gamma_deg",
    "gear",
    "flaps",
    "fuel_freeze",
    "model",
)
_MANOEUVRE_KEYS = ("input", "shape", "start", "width", "duration", "kind", "band")
#: Manoeuvre kinds: a time-domain input, or a frequency-rich one (linval.validation.frequency).
MANOEUVRE_KINDS = ("time", "frequency")
_MATRIX_KEYS = (
    "aircraft",
    "conditions",
    "manoeuvres",
    "amplitudes",
    "tolerances",
    "combine",
    "model",
)
_SWEEP_KEYS = ("amplitudes", "both_signs")
_SPEEDS = ("mach", "kcas", "ktas")
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
#: An aircraft is named, never pathed: the name of its directory and XML file.
_AIRCRAFT_NAME = re.compile(r"^(?!.*\.\.)[A-Za-z0-9][A-Za-z0-9_.+-]*$")


@dataclass(frozen=True)
class Case:
    """One case of a campaign.

    Parameters
    ----------
    case_id : str
        Hash of the canonical JSON of ``content`` (:data:`ID_LENGTH` hex digits).
    content : mapping
        What the runner receives (see ``docs/campaigns.md``): kind, aircraft, condition,
        manoeuvre (amplitude in rad for ``eta``, normalised for ``epsilon``), duration [s],
        dt [s] or ``None``, tolerance, sweep.
    labels : mapping
        Names from the file (``condition_name``, ``manoeuvre_name``, ``tolerance_name``) for
        tables; not part of the id.
    """

    case_id: str
    content: Mapping[str, Any]
    labels: Mapping[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class Campaign:
    """A checked, expanded campaign.

    Parameters
    ----------
    name : str
        The campaign's name (default output directory ``reports/<name>/``).
    cases : tuple of Case
        Every distinct case, in file order (duplicates removed, see ``duplicates``).
    runner : str
        ``"module:function"`` called for every case.
    kind : str
        ``"validate"`` or ``"sweep"``.
    aircraft : tuple of str
        The aircraft the cases use, sorted.
    source : str or None
        The file it was read from.
    text : str
        The file's text, copied into the results directory.
    description : str
        Free text from the file.
    duplicates : int
        Cases that appeared more than once in the file (run once).
    timeout_s : float or None
        Time limit of each case [s] (``campaign.timeout_s``); ``None``: the default of
        :func:`linval.campaign.run.default_timeout`. Not part of the case ids.
    """

    name: str
    cases: tuple[Case, ...]
    runner: str = DEFAULT_RUNNER
    kind: str = "validate"
    aircraft: tuple[str, ...] = ()
    source: str | None = None
    text: str = ""
    description: str = ""
    duplicates: int = 0
    timeout_s: float | None = None

    def __len__(self) -> int:
        return len(self.cases)

    @property
    def ids(self) -> tuple[str, ...]:
        """The case ids, in file order."""
        return tuple(c.case_id for c in self.cases)


# -- canonical form and ids ------------------------------------------------------------------
def canonical_json(obj: Any) -> str:
    """The canonical JSON text of ``obj``: sorted keys, no spaces, no NaN."""
    return json.dumps(
        obj, sort_keys=True, separators=(",", ":"), allow_nan=False, ensure_ascii=True
    )


def case_id(content: Mapping[str, Any]) -> str:
    """The stable id of a case: the first :data:`ID_LENGTH` hex digits of SHA-256 of its JSON."""
    return hashlib.sha256(canonical_json(content).encode()).hexdigest()[:ID_LENGTH]


# -- loading ---------------------------------------------------------------------------------
def load_campaign(path: str | Path) -> Campaign:
    """Read, check and expand a campaign file.

    Parameters
    ----------
    path : str or Path
        The campaign TOML.

    Raises
    ------
    ConfigError
        File missing or not TOML; unknown key; bad value; nothing to run.
    """
    path = Path(path)
    if not path.is_file():
        raise ConfigError(str(path), None, "campaign file not found")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(
            str(path),
            None,
            f"not UTF-8 text (byte {exc.start}: "
            f"{exc.object[exc.start : exc.start + 1]!r}); save it as UTF-8",
        ) from None
    except OSError as exc:
        raise ConfigError(str(path), None, f"cannot read it: {exc.strerror or exc}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(str(path), None, f"not valid TOML: {exc}") from None
    return campaign_from_mapping(data, file=str(path), text=text, base_dir=path.parent)


def campaign_from_mapping(
    data: Mapping[str, Any],
    *,
    file: str | None = None,
    text: str = "",
    base_dir: Path | None = None,
) -> Campaign:
    """Check and expand a campaign given as a mapping (the parsed TOML)."""
    p = _Parser(file, base_dir or Path.cwd())
    return p.campaign(data, text)


class _Parser:
    """Checks one campaign mapping; every error names ``file`` and the dotted key."""

    def __init__(self, file: str | None, base_dir: Path):
        self.file = file
        self.base_dir = base_dir

    def fail(self, key: str | None, reason: str) -> ConfigError:
        return ConfigError(self.file, key, reason)

    def keys(self, table: Any, allowed: Sequence[str], where: str, what: str) -> Mapping:
        if not isinstance(table, Mapping):
            raise self.fail(where or None, f"must be a table, got {_kind(table)}")
        for key in table:
            if key not in allowed:
                raise self.fail(_join(where, key), unknown(what, key, allowed))
        return table

    # -- scalars ------------------------------------------------------------------------------
    def number(
        self,
        value: Any,
        key: str,
        lo: float | None = None,
        hi: float | None = None,
        *,
        open_lo: bool = False,
    ) -> float:
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            raise self.fail(key, f"must be a number, got {value!r}")
        v = float(value)
        if lo is not None and (v < lo or (open_lo and v == lo)):
            raise self.fail(key, f"must be {'>' if open_lo else '>='} {lo:g}, got {v:g}")
        if hi is not None and v > hi:
            raise self.fail(key, f"must be <= {hi:g}, got {v:g}")
        return v

    def string(self, value: Any, key: str, choices: Sequence[str] | None = None) -> str:
        if not isinstance(value, str) or not value:
            raise self.fail(key, f"must be a non-empty string, got {value!r}")
        if choices is not None and value not in choices:
            raise self.fail(key, unknown("value", value, choices))
        return value

    def names(self, value: Any, key: str) -> list[Any]:
        if isinstance(value, str | Mapping | int | float) and not isinstance(value, bool):
            value = [value]
        if not isinstance(value, list) or not value:
            raise self.fail(key, f"must be a non-empty list, got {value!r}")
        return value

    # -- sections -----------------------------------------------------------------------------
    def campaign(self, data: Mapping[str, Any], text: str) -> Campaign:
        self.keys(data, _TOP_KEYS, "", "section")
        if "campaign" not in data:
            raise self.fail("campaign", "missing [campaign] table (needs at least name = ...)")
        head = self.keys(data["campaign"], _CAMPAIGN_KEYS, "campaign", "key")
        if "name" not in head:
            raise self.fail(
                "campaign.name",
                "missing: give the campaign a name "
                "(letters, digits, _ . -); results go to reports/<name>/",
            )
        name = self.string(head["name"], "campaign.name")
        if not _NAME.match(name):
            raise self.fail(
                "campaign.name",
                f"{name!r} is not a valid name: use letters, "
                "digits, '_', '.', '-' (it becomes a directory name)",
            )
        kind = self.string(head.get("kind", "validate"), "campaign.kind", KINDS)
        combine = self.string(head.get("combine", "product"), "campaign.combine", COMBINE)
        runner = canonical_runner(
            self.string(head.get("runner", DEFAULT_RUNNER), "campaign.runner")
        )
        if not re.match(r"^[\w.]+:\w+$", runner):
            raise self.fail("campaign.runner", f"{runner!r} must look like 'module:function'")
        duration = self.number(
            head.get("duration", 20.0), "campaign.duration", 0.0, 3600.0, open_lo=True
        )
        dt = head.get("dt")
        if dt is not None:
            dt = self.number(dt, "campaign.dt", 0.0, 0.1, open_lo=True)
        timeout_s = head.get("timeout_s")
        if timeout_s is not None:
            timeout_s = self.number(timeout_s, "campaign.timeout_s", 0.0, 7 * 86400.0, open_lo=True)
        description = head.get("description", "")
        if not isinstance(description, str):
            raise self.fail("campaign.description", "must be a string")
        if "aircraft_path" in head:  # the user's aircraft, relative to the file: searched first
            from linval.paths import add_aircraft_path

            add_aircraft_path(head["aircraft_path"], self.base_dir, file=self.file)

        conditions = {
            n: self.condition(t, f"conditions.{n}")
            for n, t in self.table(data, "conditions").items()
        }
        manoeuvres = {
            n: self.manoeuvre(t, f"manoeuvres.{n}", duration)
            for n, t in self.table(data, "manoeuvres").items()
        }
        if not isinstance(data.get("tolerances", {}), Mapping):
            raise self.fail("tolerances", "must be a table of named tolerance tables")
        tolerances = {
            n: self.tolerance_table(t, f"tolerances.{n}")
            for n, t in dict(data.get("tolerances", {})).items()
        }
        default_tol = head.get("tolerance", "part60")
        sweep = self.sweep(data.get("sweep"), kind, manoeuvres)

        matrices = data.get("matrix")
        if matrices is None:
            raise self.fail(
                "matrix",
                "no [[matrix]] block: add at least one, e.g. "
                "[[matrix]] aircraft = [...], conditions = [...], "
                "manoeuvres = [...], amplitudes = [...]",
            )
        if isinstance(matrices, Mapping):
            matrices = [matrices]
        if not isinstance(matrices, list) or not matrices:
            raise self.fail("matrix", "must be one or more [[matrix]] tables")

        known_aircraft: dict[str, str] = {}  # as written -> canonical name
        cases: dict[str, Case] = {}
        duplicates = 0
        for i, block in enumerate(matrices):
            where = f"matrix[{i}]"
            for case in self.matrix(
                block,
                where,
                kind=kind,
                combine=combine,
                conditions=conditions,
                manoeuvres=manoeuvres,
                tolerances=tolerances,
                default_tol=default_tol,
                sweep=sweep,
                dt=dt,
                known_aircraft=known_aircraft,
            ):
                if case.case_id in cases:
                    duplicates += 1
                else:
                    cases[case.case_id] = case
        aircraft = tuple(sorted({c.content["aircraft"] for c in cases.values()}))
        return Campaign(
            name=name,
            cases=tuple(cases.values()),
            runner=runner,
            kind=kind,
            aircraft=aircraft,
            source=self.file,
            text=text,
            description=description,
            duplicates=duplicates,
            timeout_s=timeout_s,
        )

    def table(self, data: Mapping[str, Any], section: str) -> Mapping[str, Any]:
        table = data.get(section)
        if not table:
            raise self.fail(section, f"missing or empty: define at least one [{section}.NAME]")
        if not isinstance(table, Mapping):
            raise self.fail(section, f"must be a table of named tables [{section}.NAME]")
        return table

    def condition(self, t: Any, where: str) -> dict[str, Any]:
        self.keys(t, _CONDITION_KEYS, where, "condition key")
        if "altitude_ft" not in t:
            raise self.fail(f"{where}.altitude_ft", "missing: trim altitude [ft]")
        speeds = [k for k in _SPEEDS if t.get(k) is not None]
        if len(speeds) != 1:
            raise self.fail(
                where, f"give exactly one of mach, kcas, ktas (got {', '.join(speeds) or 'none'})"
            )
        out: dict[str, Any] = {
            "altitude_ft": self.number(t["altitude_ft"], f"{where}.altitude_ft", 0.0, 100000.0),
            "mach": None,
            "kcas": None,
            "ktas": None,
        }
        limits = {"mach": 5.0, "kcas": 2000.0, "ktas": 3000.0}
        out[speeds[0]] = self.number(
            t[speeds[0]], f"{where}.{speeds[0]}", 0.0, limits[speeds[0]], open_lo=True
        )
        out["gamma_deg"] = self.number(t.get("gamma_deg", 0.0), f"{where}.gamma_deg", -30.0, 30.0)
        out["gear"] = self.string(t.get("gear", "up"), f"{where}.gear", ("up", "down"))
        out["flaps"] = self.number(t.get("flaps", 0.0), f"{where}.flaps", 0.0, 1.0)
        ff = t.get("fuel_freeze", True)
        if not isinstance(ff, bool):
            raise self.fail(f"{where}.fuel_freeze", f"must be true or false, got {ff!r}")
        out["fuel_freeze"] = ff
        try:  # the trimmer's own limits, where it is available
            from linval.condition import FlightCondition
        except ImportError:
            FlightCondition = None
        if FlightCondition is not None:
            from linval.errors import ConditionError

            try:
                FlightCondition(aircraft="any", **out)
            except ConditionError as exc:
                raise self.fail(where, str(exc)) from None
        if "model" in t:  # a user's linear model for this condition (the matrix's wins)
            out["model"] = self.model_file(t["model"], f"{where}.model")
        return out

    def manoeuvre(self, t: Any, where: str, duration: float) -> dict[str, Any]:
        self.keys(t, _MANOEUVRE_KEYS, where, "manoeuvre key")
        if self.string(t.get("kind", "time"), f"{where}.kind", MANOEUVRE_KINDS) == "frequency":
            return self.frequency_manoeuvre(t, where)
        if "band" in t:
            raise self.fail(f"{where}.band", 'only a kind = "frequency" manoeuvre has a band')
        for key in ("input", "shape"):
            if key not in t:
                raise self.fail(
                    f"{where}.{key}",
                    "missing"
                    + (
                        ": 'elevator' (eta), 'throttle' (epsilon), 'aileron' (xi)"
                        " or 'rudder' (zeta)"
                        if key == "input"
                        else f": one of {', '.join(SHAPES)}"
                    ),
                )
        try:
            inp = canonical_input(self.string(t["input"], f"{where}.input"))
        except ConfigError as exc:
            raise self.fail(f"{where}.input", exc.reason) from None
        shape = self.string(t["shape"], f"{where}.shape").lower()
        shape = SHAPE_ALIASES.get(shape, shape)
        if shape not in SHAPES:
            raise self.fail(
                f"{where}.shape",
                unknown("manoeuvre shape", shape, list(SHAPES) + list(SHAPE_ALIASES)),
            )
        start = self.number(t.get("start", 1.0), f"{where}.start", 0.0)
        wname, wdefault = SHAPES[shape][1], SHAPES[shape][2]
        if not wname:
            if "width" in t:
                raise self.fail(f"{where}.width", "a step has no width; remove it")
            width = None
        else:
            width = self.number(t.get("width", wdefault), f"{where}.width", 0.0, open_lo=True)
        dur = self.number(
            t.get("duration", duration), f"{where}.duration", 0.0, 3600.0, open_lo=True
        )
        timing(
            shape,
            inp,
            start=start,
            width=width,
            duration=dur,
            file=self.file,  # linval.inputs
            keys={
                "start": f"{where}.start",
                "width": f"{where}.width",
                "end": where,
                "duration": f"{where}.duration",
            },
        )
        return {"input": inp, "shape": shape, "start": start, "width": width, "duration": dur}

    def frequency_manoeuvre(self, t: Any, where: str) -> dict[str, Any]:
        """A ``kind = "frequency"`` manoeuvre: chirp / multisine / sinestream over a band;
        ``duration`` is the excitation's length (default from the band)."""
        from linval.manoeuvres import FREQUENCY_SHAPES
        from linval.validation.frequency import DEFAULT_BAND, default_duration

        try:
            inp = canonical_input(self.string(t.get("input", ""), f"{where}.input"))
        except ConfigError as exc:
            raise self.fail(f"{where}.input", exc.reason) from None
        shape = self.string(t.get("shape", "chirp"), f"{where}.shape", FREQUENCY_SHAPES)
        if "width" in t:
            raise self.fail(f"{where}.width", "a frequency manoeuvre has no width; remove it")
        band = t.get("band", list(DEFAULT_BAND[inp]))
        if (
            not isinstance(band, list)
            or len(band) != 2
            or not all(isinstance(b, int | float) and not isinstance(b, bool) for b in band)
            or not 0 < band[0] < band[1]
        ):
            raise self.fail(
                f"{where}.band", f"must be [low, high] in rad/s with 0 < low < high, got {band!r}"
            )
        start = self.number(t.get("start", 1.0), f"{where}.start", 0.0)
        dur = self.number(
            t.get("duration", default_duration(band)),
            f"{where}.duration",
            0.0,
            20000.0,
            open_lo=True,
        )
        return {
            "kind": "frequency",
            "input": inp,
            "shape": shape,
            "start": start,
            "width": None,
            "duration": dur,
            "band": [float(b) for b in band],
        }

    def amplitude(self, value: Any, inp: str, key: str) -> float:
        return amplitude(value, inp, key=key, file=self.file)  # linval.inputs: units required

    def tolerance_table(self, t: Any, where: str) -> dict[str, Any]:
        if not isinstance(t, Mapping):
            raise self.fail(where, "must be a table (see docs: channels, modes, based_on)")
        try:
            from linval.judge.sets import tolerance_from_mapping
        except ImportError:  # compare not installed: pass it on unchecked
            return dict(t)
        try:
            tolerance_from_mapping(t, file=self.file)
        except ConfigError as exc:
            raise self.fail(f"{where}.{exc.key}" if exc.key else where, exc.reason) from None
        return json.loads(canonical_json(t))

    def tolerance(self, name: Any, key: str, tolerances: Mapping[str, Any]) -> tuple[Any, str]:
        """Return (what the case carries, label) for one tolerance entry."""
        name = self.string(name, key)
        if name in tolerances:
            return tolerances[name], name
        shipped = _shipped_tolerances()
        if shipped is None or name in shipped:
            return name, name
        if name.endswith(".toml"):
            path = Path(name)
            if path.is_absolute() or name.startswith("~") or "\\" in name:
                raise self.fail(
                    key,
                    f"tolerance file {name!r} must be a path relative to the "
                    "campaign file (it is resolved from the campaign's directory)",
                )
            path = self.base_dir / path
            if not path.is_file():
                raise self.fail(key, f"tolerance file {str(path)!r} not found")
            try:
                table = tomllib.loads(path.read_text(encoding="utf-8"))
            except tomllib.TOMLDecodeError as exc:
                raise self.fail(key, f"{path}: not valid TOML: {exc}") from None
            table.setdefault("name", path.stem)
            # Inlined so the case id follows the content, not where the file lives.
            return self.tolerance_table(table, key), path.stem
        raise self.fail(
            key,
            unknown("tolerance", name, [*shipped, *tolerances])
            + "; or define [tolerances.NAME], or give a .toml file",
        )

    def sweep(self, t: Any, kind: str, manoeuvres: Mapping[str, Any]) -> dict[str, Any] | None:
        if kind != "sweep":
            if t is not None:
                raise self.fail("sweep", 'a [sweep] table needs campaign.kind = "sweep"')
            return None
        if t is None:
            raise self.fail(
                "sweep",
                'campaign.kind = "sweep" needs a [sweep] table with '
                "amplitudes = {elevator = {min = ..., max = ..., n = ...}, ...}",
            )
        self.keys(t, _SWEEP_KEYS, "sweep", "sweep key")
        both = t.get("both_signs", True)
        if not isinstance(both, bool):
            raise self.fail("sweep.both_signs", f"must be true or false, got {both!r}")
        if "amplitudes" not in t:
            raise self.fail(
                "sweep.amplitudes",
                "missing: a list, a {min, max, n} table, or a "
                "table of those by input (elevator = ..., throttle = ...)",
            )
        per_input = self.per_input(
            t["amplitudes"],
            "sweep.amplitudes",
            {m["input"] for m in manoeuvres.values()},
            self.sweep_amps,
        )
        return {"by_input": per_input, "both_signs": both}

    def sweep_amps(self, v: Any, inp: str, key: str) -> Any:
        if isinstance(v, Mapping):
            self.keys(v, ("min", "max", "n"), key, "sweep range key")
            for k in ("min", "max", "n"):
                if k not in v:
                    raise self.fail(f"{key}.{k}", "missing (a range needs min, max and n)")
            lo = self.amplitude(v["min"], inp, f"{key}.min")
            hi = self.amplitude(v["max"], inp, f"{key}.max")
            if not 0 < lo < hi:
                raise self.fail(key, "need 0 < min < max")
            n = v["n"]
            if isinstance(n, bool) or not isinstance(n, int) or not 2 <= n <= MAX_SWEEP_POINTS:
                raise self.fail(
                    f"{key}.n", f"must be an integer from 2 to {MAX_SWEEP_POINTS}, got {n!r}"
                )
            return {"min": lo, "max": hi, "n": n}
        vals = [self.amplitude(a, inp, f"{key}[{i}]") for i, a in enumerate(self.names(v, key))]
        if len(set(vals)) != len(vals):
            raise self.fail(key, "amplitudes repeat")
        return sorted(vals)

    def per_input(self, v: Any, key: str, inputs: set[str], parse) -> dict[str, Any]:
        """Amplitude settings either for every input or keyed by input name."""
        if isinstance(v, Mapping) and not {"min", "max", "n"} & set(v):
            out = {}
            for name, sub in v.items():
                try:
                    inp = canonical_input(name)
                except ConfigError as exc:
                    raise self.fail(f"{key}.{name}", exc.reason) from None
                out[inp] = parse(sub, inp, f"{key}.{name}")
            return out
        return {inp: parse(v, inp, key) for inp in sorted(inputs)}

    def matrix(
        self,
        block: Any,
        where: str,
        *,
        kind,
        combine,
        conditions,
        manoeuvres,
        tolerances,
        default_tol,
        sweep,
        dt,
        known_aircraft,
    ) -> Iterator[Case]:
        self.keys(block, _MATRIX_KEYS, where, "matrix key")
        for key in ("aircraft", "conditions", "manoeuvres"):
            if key not in block:
                raise self.fail(f"{where}.{key}", "missing")
        comb = self.string(block.get("combine", combine), f"{where}.combine", COMBINE)
        model = self.model_file(block["model"], f"{where}.model") if "model" in block else None
        aircraft = []
        for i, a in enumerate(self.names(block["aircraft"], f"{where}.aircraft")):
            a = self.string(a, f"{where}.aircraft[{i}]")
            if not _AIRCRAFT_NAME.match(a):
                raise self.fail(
                    f"{where}.aircraft[{i}]",
                    f"{a!r} is not an aircraft name: "
                    "names are letters, digits, '_', '-', '.' (no '/', '\\' or "
                    "'..'); an aircraft in another directory goes in "
                    "jsbsim_models/ or $LINVAL_MODELS",
                )
            if a not in known_aircraft:
                try:
                    known_aircraft[a] = resolve_aircraft(a, self.base_dir)[0]
                except ConfigError as exc:
                    raise self.fail(f"{where}.aircraft[{i}]", exc.reason) from None
            aircraft.append(known_aircraft[a])
        conds = [
            self.ref(n, conditions, f"{where}.conditions[{i}]", "condition")
            for i, n in enumerate(self.names(block["conditions"], f"{where}.conditions"))
        ]
        mans = [
            self.ref(n, manoeuvres, f"{where}.manoeuvres[{i}]", "manoeuvre")
            for i, n in enumerate(self.names(block["manoeuvres"], f"{where}.manoeuvres"))
        ]
        tols = [
            self.tolerance(n, f"{where}.tolerances[{i}]", tolerances)
            for i, n in enumerate(
                self.names(block.get("tolerances", default_tol), f"{where}.tolerances")
            )
        ]
        if kind == "sweep":
            if "amplitudes" in block:
                raise self.fail(
                    f"{where}.amplitudes",
                    "a sweep campaign takes its amplitudes from [sweep]; remove this",
                )
            amps: dict[str, list[Any]] | None = None
            for m in mans:
                if m[1]["input"] not in sweep["by_input"]:
                    raise self.fail(
                        "sweep.amplitudes",
                        f"no amplitudes for input {m[1]['input']!r} used by manoeuvre {m[0]!r}",
                    )
        else:
            if "amplitudes" not in block:
                raise self.fail(
                    f"{where}.amplitudes",
                    "missing: a list such as "
                    "['0.5deg', '1deg'] or {elevator = [...], throttle = [...]}",
                )
            amps = self.per_input(
                block["amplitudes"],
                f"{where}.amplitudes",
                {m[1]["input"] for m in mans},
                lambda v, inp, k: [
                    self.amplitude(a, inp, f"{k}[{i}]") for i, a in enumerate(self.names(v, k))
                ],
            )
            for m in mans:
                if m[1]["input"] not in amps:
                    raise self.fail(
                        f"{where}.amplitudes",
                        f"no amplitudes for input {m[1]['input']!r} used by manoeuvre {m[0]!r}",
                    )

        def case(ac, cond, man, amp, tol) -> Case:
            mname, m = man
            cond_content = dict(cond[1])
            user_model = cond_content.pop("model", None)
            user_model = model or user_model
            if m.get("kind") == "frequency":
                if user_model is not None:
                    raise self.fail(
                        f"manoeuvres.{mname}",
                        'a kind = "frequency" manoeuvre '
                        "is judged against linval's own model; remove model",
                    )
                return self.frequency_case(
                    ac, (cond[0], cond_content), man, amp, tol, kind, dt, sweep
                )
            if kind == "sweep":
                sw = sweep["by_input"][m["input"]]
                amp = sw["max"] if isinstance(sw, Mapping) else max(abs(a) for a in sw)
                sweep_content = {"amplitudes": sw, "both_signs": sweep["both_signs"]}
            else:
                sweep_content = None
            content = {
                "kind": kind,
                "aircraft": ac,
                "condition": cond_content,
                "manoeuvre": {
                    "input": m["input"],
                    "shape": m["shape"],
                    "amplitude": amp,
                    "start": m["start"],
                    "width": m["width"],
                },
                "duration": m["duration"],
                "dt": dt,
                "tolerance": tol[0],
                "sweep": sweep_content,
            }
            if user_model is not None:  # only then: the ids of other cases stay as they were
                content["model"] = user_model
            labels = {"condition_name": cond[0], "manoeuvre_name": mname, "tolerance_name": tol[1]}
            return Case(case_id(content), content, labels)

        if comb == "product":
            for ac, cond, man, tol in itertools.product(aircraft, conds, mans, tols):
                for amp in amps[man[1]["input"]] if amps is not None else [None]:
                    yield case(ac, cond, man, amp, tol)
            return
        # zip: axes of length 1 broadcast; the others must have one common length.
        axes = {"aircraft": aircraft, "conditions": conds, "manoeuvres": mans, "tolerances": tols}
        if amps is not None:
            axes.update({f"amplitudes.{k}": v for k, v in amps.items()})
        lengths = {k: len(v) for k, v in axes.items() if len(v) != 1}
        if len(set(lengths.values())) > 1:
            raise self.fail(
                where,
                'combine = "zip" needs axes of equal length (or length 1): '
                + ", ".join(f"{k} has {n}" for k, n in lengths.items()),
            )
        n = max(lengths.values(), default=1)
        pick = lambda seq, i: seq[0] if len(seq) == 1 else seq[i]  # noqa: E731
        for i in range(n):
            man = pick(mans, i)
            amp = None if amps is None else pick(amps[man[1]["input"]], i)
            yield case(pick(aircraft, i), pick(conds, i), man, amp, pick(tols, i))

    def frequency_case(self, ac, cond, man, amp, tol, kind, dt, sweep=None) -> Case:
        """One frequency-domain case; in a sweep campaign one case flies every magnitude of
        the [sweep] grid (J and band against amplitude, see linval.validation.frequency)."""
        mname, m = man
        sweep_content = None
        if kind == "sweep":
            sw = sweep["by_input"][m["input"]]
            amp = sw["max"] if isinstance(sw, Mapping) else max(abs(a) for a in sw)
            sweep_content = {"amplitudes": sw, "both_signs": False}
        content = {
            "kind": "frequency",
            "aircraft": ac,
            "condition": dict(cond[1]),
            "manoeuvre": {
                "input": m["input"],
                "shape": m["shape"],
                "amplitude": amp,
                "start": m["start"],
                "band": m["band"],
            },
            "duration": m["duration"],
            "dt": dt,
            "tolerance": tol[0],
            "sweep": sweep_content,
        }
        labels = {"condition_name": cond[0], "manoeuvre_name": mname, "tolerance_name": tol[1]}
        return Case(case_id(content), content, labels)

    def model_file(self, value: Any, key: str) -> dict[str, str]:
        """A user's linear model file (relative to the campaign file): path and content hash,
        so that editing the file gives new case ids."""
        import hashlib

        from linval.linear.modelfile import load_model

        path = Path(self.string(value, key))
        if not path.is_absolute():
            path = self.base_dir / path
        try:
            load_model(path)
        except ConfigError as exc:
            raise self.fail(key, str(exc)) from None
        return {"file": str(path), "sha256": hashlib.sha256(path.read_bytes()).hexdigest()}

    def ref(self, name: Any, table: Mapping[str, Any], key: str, what: str) -> tuple[str, Any]:
        name = self.string(name, key)
        if name not in table:
            raise self.fail(key, unknown(what, name, table))
        return name, table[name]


def _shipped_tolerances() -> set[str] | None:
    try:
        from linval.judge.sets import TOLERANCE_SETS
    except ImportError:
        return None
    return set(TOLERANCE_SETS)


def _join(a: str, b: str) -> str:
    return f"{a}.{b}" if a else b


def _kind(v: Any) -> str:
    return type(v).__name__
