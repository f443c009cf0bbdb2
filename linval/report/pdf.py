"""The validation report: ``report.pdf`` (and the PNGs) from a results store.

Pages, in order:

1. title: campaign, description, date, versions, aircraft file hashes;
2. summary table: every case, its status, verdict and worst channel (margin = measured over
   allowed, ≤ 1 passes);
3. failed cases with their reasons: cases that did not run or left the envelope, and cases
   whose channels failed their tolerance — none is silently dropped;
4. the campaign's validity limits (bar chart, or a map over altitude × Mach);
5. per flight condition: the trim, the augmented model (A, B with state and input names,
   ``k_τ``, ``T_τ``), the linear modes and those estimated from JSBSim's free responses; the
   pole map; error against amplitude per input shape (where the condition was flown at two
   or more amplitudes); the worst time histories.

The store is read with :mod:`linval.campaign.store`'s own readers. The augmented A and B are
not stored per case: they are rebuilt at report time by trimming and linearising the condition
again (``models=True``, a fraction of a second per condition; JSBSim's trims are
bit-identical), and the rebuilt ``k_τ``, ``T_τ`` and modes are checked against the stored ones.

Same results, same PDF: the date is that of the results (``SOURCE_DATE_EPOCH`` if set, else
the newest case record), the PDF carries no creation date, and figures use a fixed style.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import time
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure

from linval.errors import LinvalError
from linval.report import figures as F
from linval.report.style import (
    A4_PORTRAIT,
    FAIL,
    INPUT_WORDS,
    PASS,
    condition_text,
    fmt_amplitude,
    style,
)
from linval.values import plain

#: Monospace text pages: lines per A4 portrait page at :data:`TEXT_SIZE` points.
LINES_PER_PAGE = 88
TEXT_SIZE = 7.0
MONO = "DejaVu Sans Mono"
#: Reasons are wrapped to this many characters in the failures list.
WRAP = 118
#: Relative agreement required between the stored and the rebuilt k_τ, T_τ and mode frequencies
#: (both come from bit-identical trims; a difference means the aircraft or linval changed).
REBUILD_RTOL = 1e-6


@dataclass(frozen=True)
class Report:
    """What :func:`write_report` wrote.

    Parameters
    ----------
    pdf : Path or None
        The PDF.
    pngs : tuple of Path
        Figures written as PNG.
    pages : int
        Pages in the PDF.
    cases : int
        Cases in the store.
    conditions : int
        Flight conditions (aircraft × condition) reported.
    elapsed_s : float
        Wall-clock time [s].
    notes : tuple of str
        Problems met while reporting (a model that could not be rebuilt, ...).
    """

    pdf: Path | None
    pngs: tuple[Path, ...]
    pages: int
    cases: int
    conditions: int
    elapsed_s: float
    notes: tuple[str, ...] = ()


@dataclass
class _Condition:
    """The cases of one aircraft and flight condition."""

    key: str
    aircraft: str
    name: str
    condition: dict[str, Any]
    rows: list[dict[str, Any]] = field(default_factory=list)
    model: Any = None
    model_note: str = ""

    @property
    def label(self) -> str:
        return f"{self.aircraft} {self.name}"

    @property
    def slug(self) -> str:
        return _slug(f"{self.aircraft}_{self.name}")


# -- reading the store ------------------------------------------------------------------------
def load_store(directory: str | Path, with_notes: bool = False):
    """The store's summary rows (one dict per case, sorted by case id), records and manifest
    (and, with ``with_notes``, the damaged files met, in words).

    Only the cases ``summary.parquet`` lists are read (a directory may hold records of another
    campaign resumed into it). Without a readable summary (a campaign still running, killed,
    or a damaged file), the cases of the store's copy of its campaign file are built from
    their records. A damaged record or manifest is skipped and named, never a traceback.
    """
    from linval.campaign.durable import DamagedStoreError
    from linval.campaign.store import ResultStore, rows_to_table, summary_row

    store = ResultStore(directory)
    if not store.root.is_dir() or not store.is_store():
        raise LinvalError(
            f"{directory} is not a linval results directory (no manifest.json or "
            "cases/); give the --out directory of a linval run"
        )
    damaged: list = []
    notes: list[str] = []
    try:
        manifest = store.read_manifest() or {}
    except DamagedStoreError as exc:
        damaged.append(exc.damage)
        manifest = {}
    ids = store.summary_ids()
    df = None
    if ids is not None:
        try:
            df = store.read_summary()
        except Exception as exc:  # ArrowInvalid on a file damaged past its footer
            damaged.append(DamagedStoreError(store.summary_path, str(exc)[:120]).damage)
            ids = None
    elif store.summary_path.exists():
        damaged.extend(d for d in store.check_files() if d.path == store.summary_path)
    if ids is None:
        ids = _campaign_ids(store, manifest)
    records = {r["case_id"]: r for r in store.iter_records(ids, damaged)}
    if df is None:
        if not records:
            raise LinvalError(
                f"{directory} holds no readable results (no case records"
                + (f"; damaged: {'; '.join(str(d) for d in damaged)}" if damaged else "")
                + "); run 'linval run CAMPAIGN.toml' first"
            )
        df = rows_to_table([summary_row(r) for r in records.values()]).to_pandas()
    for d in damaged:
        notes.append(f"damaged file, left out of this report: {d}")
    rows = [{k: plain(v) for k, v in r.items()} for r in df.to_dict("records")]
    rows.sort(key=lambda r: r["case_id"])
    if with_notes:
        return store, rows, records, manifest, notes
    return store, rows, records, manifest


def _campaign_ids(store, manifest: Mapping[str, Any]) -> list[str] | None:
    """Case ids of the store's copy of its campaign file (``None``: every record)."""
    from linval.campaign import campaign_from_mapping

    spec = store.root / "campaign.toml"
    if not spec.exists():
        return None
    try:
        camp = campaign_from_mapping(
            tomllib.loads(spec.read_text(encoding="utf-8")),
            file=str(spec),
            base_dir=Path(manifest.get("source_dir") or "."),
        )
    except Exception:  # its tolerance files moved, or the copy is damaged: every record
        return None
    return list(camp.ids)


def _read_histories(
    store,
    row: Mapping[str, Any],
    notes: list[str] | None = None,
    records: Mapping[str, Any] | None = None,
):
    """A case's histories, or ``None`` (with a note) when the file is missing or damaged
    (checked against the SHA-256 its record carries)."""
    from linval.campaign.histories import read_histories

    rec = {
        "histories": row.get("histories"),
        "histories_sha256": ((records or {}).get(row["case_id"]) or {}).get("histories_sha256"),
    }
    why = store.check_histories(rec)
    if why is None:
        try:
            return read_histories(store.root / row["histories"])
        except Exception as exc:  # pyarrow's errors on a damaged file
            why = str(exc)[:120]
    if notes is not None:
        notes.append(
            f"damaged file, left out of this report: {store.root / str(row['histories'])}: {why}"
        )
    return None


def _campaign_info(store, manifest: Mapping[str, Any]) -> dict[str, Any]:
    info = {"name": manifest.get("campaign", {}).get("name") or store.root.name, "description": ""}
    spec = store.root / "campaign.toml"
    if spec.exists():
        try:
            data = tomllib.loads(spec.read_text(encoding="utf-8"))
            info["name"] = data.get("campaign", {}).get("name", info["name"])
            info["description"] = str(data.get("campaign", {}).get("description", ""))
        except tomllib.TOMLDecodeError:
            pass
    return info


def results_date(store) -> str:
    """The date of the results [UTC, ISO]: ``SOURCE_DATE_EPOCH`` if set, else the newest record."""
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    if epoch:
        ts = float(epoch)
    else:
        stamps = [p.stat().st_mtime for p in store.iter_record_paths()]
        ts = max(stamps) if stamps else store.root.stat().st_mtime
    return _dt.datetime.fromtimestamp(ts, _dt.UTC).strftime("%Y-%m-%d")


# -- grouping and derived numbers ---------------------------------------------------------------
def _group(rows: Sequence[dict], records: Mapping[str, dict]) -> list[_Condition]:
    groups: dict[str, _Condition] = {}
    for row in rows:
        rec = records.get(row["case_id"], {})
        case = rec.get("case") or {}
        cond = dict(
            case.get("condition")
            or {k.split(".", 1)[1]: v for k, v in row.items() if k.startswith("condition.")}
        )
        key = json.dumps([row.get("aircraft"), cond], sort_keys=True, default=str)
        if key not in groups:
            name = row.get("condition_name") or condition_text(cond)
            groups[key] = _Condition(key, str(row.get("aircraft")), str(name), cond)
        groups[key].rows.append(row)
    return sorted(groups.values(), key=lambda g: (g.aircraft, g.name, g.key))


def _manoeuvre_key(row: Mapping[str, Any]) -> tuple:
    return (
        row.get("kind"),
        row.get("manoeuvre_name") or "",
        row.get("manoeuvre.input"),
        row.get("manoeuvre.shape"),
        row.get("manoeuvre.width"),
        row.get("manoeuvre.start"),
        row.get("tolerance"),
    )


def _manoeuvre_label(row: Mapping[str, Any], short: bool = False) -> str:
    name = row.get("manoeuvre_name")
    inp = row.get("manoeuvre.input")
    words = f"{INPUT_WORDS.get(inp, inp)} {row.get('manoeuvre.shape')}"
    if name and (short or name.replace("_", " ") == words):
        return name
    return f"{name} ({words})" if name else words


def _channels_of(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    return [
        c
        for c in F.CASE_CHANNELS
        if any(f"{c}.peak_error" in r or f"{c}.validity_limit" in r for r in rows)
    ]


def _series(cond: _Condition, rows: Sequence[dict]) -> F.AmplitudeSeries:
    """Error against amplitude of the validate cases of one manoeuvre at one condition."""
    from linval.judge.sets import get_tolerance

    rows = [r for r in rows if r.get("status") == "ok" and r.get("manoeuvre.amplitude")]
    chans = _channels_of(rows)
    amps = np.array([float(r["manoeuvre.amplitude"]) for r in rows])
    errors = {c: np.array([_num(r.get(f"{c}.peak_error")) for r in rows]) for c in chans}
    try:
        tol = get_tolerance(_tol_spec(rows[0].get("tolerance")))
    except Exception:
        tol = None
    bands = {c: (tol.channels[c].peak if tol and c in tol.channels else None) for c in chans}
    for c in chans:  # the allowed figure the run recorded, where it is one number for all cases
        recorded = {
            _num(r.get(f"{c}.allowed_value"), None) for r in rows if plain(r.get(f"{c}.rule"))
        }
        if recorded:
            bands[c] = recorded.pop() if len(recorded) == 1 else None
    limits = {
        c: F.limit_from_margins(amps, [_num(r.get(f"{c}.margin"), None) for r in rows])
        for c in chans
    }
    slopes = {c: F.fit_slope(amps, errors[c]) for c in chans}
    units = {c: _unit(c) for c in chans}
    title = (
        f"{cond.aircraft} {cond.name} ({condition_text(cond.condition)}), "
        f"{_manoeuvre_label(rows[0])}"
    )
    return F.AmplitudeSeries(
        title, rows[0].get("manoeuvre.input") or "eta", amps, errors, units, bands, limits, slopes
    )


def _unit(channel: str) -> str:
    from linval.response import CHANNEL_UNITS

    return CHANNEL_UNITS.get(channel, "")


def _tol_spec(spec: Any) -> Any:
    if isinstance(spec, str) and spec.startswith("{"):
        return json.loads(spec)
    return spec


def _num(v: Any, default: float | None = math.nan) -> float | None:
    v = plain(v)
    if v is None or isinstance(v, str | bool):
        return default
    return float(v)


def limit_entries(conditions: Sequence[_Condition]) -> list[F.LimitEntry]:
    """One validity limit per condition and manoeuvre: the smallest over judged channels.

    Sweep cases carry it; for validate cases at several amplitudes it is interpolated between
    the largest passing and the smallest failing amplitude (:func:`limit_from_margins`).
    """
    out = []
    for cond in conditions:
        by_man: dict[tuple, list[dict]] = {}
        for r in cond.rows:
            by_man.setdefault(_manoeuvre_key(r), []).append(r)
        for _key, rows in sorted(by_man.items(), key=lambda kv: str(kv[0])):
            first = rows[0]
            inp = first.get("manoeuvre.input") or "eta"
            best: tuple[float | None, str, str | None] = (None, "none", None)
            cands = []
            if first.get("kind") == "sweep":
                for r in rows:
                    for c in _channels_of([r]):
                        lim = _num(r.get(f"{c}.validity_limit"), None)
                        bound = str(r.get(f"{c}.limit_bound") or "")
                        if lim is not None:
                            b = "above" if set(bound.split("/")) == {"above"} else "within"
                            cands.append((lim, b, c))
            else:
                s = _series(cond, rows) if any(r.get("status") == "ok" for r in rows) else None
                for c in s.channels if s else ():
                    lim, bound = s.limits[c]
                    if lim is not None and bound != "none":
                        cands.append((lim, bound, c))
            if cands:
                # "below the smallest" beats any measured limit; then the smallest value.
                best = min(cands, key=lambda t: (t[1] != "below", t[0]))
                if best[1] == "above":  # every channel held: no channel sets the limit
                    best = (best[0], "above", None)
            alt = _num(cond.condition.get("altitude_ft"), None)
            mach = _num(cond.condition.get("mach"), None)
            note = ""
            if not any(r.get("status") == "ok" for r in rows):
                note = "no result: " + ", ".join(sorted({str(r.get("status")) for r in rows}))
            out.append(
                F.LimitEntry(
                    cond.aircraft,
                    cond.name,
                    _manoeuvre_label(first, True),
                    inp,
                    best[0],
                    best[1],
                    best[2],
                    alt,
                    mach,
                    note,
                )
            )
    return out


# -- rebuilding the models ----------------------------------------------------------------------
def rebuild_models(
    conditions: Sequence[_Condition], records: Mapping[str, dict], manifest: Mapping[str, Any]
) -> list[str]:
    """Trim and linearise each condition again for its A and B (see the module docstring).

    Returns notes about conditions that could not be rebuilt or disagree with the stored run.
    """
    os.environ.setdefault("JSBSIM_DEBUG", "0")
    from linval.campaign.cases import condition_from_case
    from linval.validation.validator import Validator

    notes = []
    validators: dict[Any, Any] = {}
    changed = _changed_aircraft(manifest)
    for cond in conditions:
        row = cond.rows[0]
        case = records.get(row["case_id"], {}).get("case") or {
            "aircraft": cond.aircraft,
            "condition": cond.condition,
        }
        dt = case.get("dt")
        v = validators.setdefault(dt, Validator(dt=dt))
        from linval.axes import axis_of

        inputs = {r.get("manoeuvre.input") for r in cond.rows} - {None}
        try:  # the axis as data: a condition flown with aileron or rudder has a lateral block
            cond.model = v.prepare(condition_from_case(case), axis=axis_of(inputs))
        except Exception as exc:  # a missing aircraft, a failed trim: say so, keep going
            cond.model_note = f"model not rebuilt: {type(exc).__name__}: {exc}"
            notes.append(f"{cond.label}: {cond.model_note}")
            continue
        why = _compare_rebuilt(cond)
        if cond.aircraft in changed:
            why.insert(
                0, f"the {cond.aircraft} files changed since the run ({changed[cond.aircraft]})"
            )
        if why:
            cond.model_note = "rebuilt model differs from the run: " + "; ".join(why)
            notes.append(f"{cond.label}: {cond.model_note}")
    return notes


def _compare_rebuilt(cond: _Condition) -> list[str]:
    stored = next((r for r in cond.rows if r.get("k_tau") is not None), None)
    if stored is None:
        return []
    cm = cond.model
    why = []
    pairs = [("k_tau", cm.engine.k_tau), ("T_tau", cm.engine.T_tau)]
    pairs += [(f"mode.{m.name.replace(' ', '_')}.wn", m.wn) for m in cm.modes]
    for key, value in pairs:
        s = _num(stored.get(key), None)
        if s is None or value is None:
            continue
        if not math.isclose(s, value, rel_tol=REBUILD_RTOL, abs_tol=1e-12):
            why.append(f"{key} {value:.6g} now, {s:.6g} in the run")
    return why


def _changed_aircraft(manifest: Mapping[str, Any]) -> dict[str, str]:
    from linval.campaign.manifest import hash_directory
    from linval.nonlinear.catalogue import find_aircraft

    out = {}
    for name, info in (manifest.get("aircraft") or {}).items():
        dirs = find_aircraft(name)
        if not dirs or not info.get("sha256"):
            continue
        import hashlib

        h = hashlib.sha256()
        for d in dirs:
            h.update(hash_directory(d)["sha256"].encode())
        if h.hexdigest() != info["sha256"]:
            out[name] = f"sha256 {info['sha256'][:12]} → {h.hexdigest()[:12]}"
    return out


# -- estimated modes ----------------------------------------------------------------------------
def estimated_modes(cond: _Condition, store, records: Mapping[str, dict]) -> list[tuple[str, Any]]:
    """Oscillatory modes estimated from each stored case's free response (after the input).

    Returns ``(case label, ModeEstimate)`` pairs.
    """
    from linval.judge.modes import estimate_modes
    from linval.judge.sets import get_tolerance
    from linval.validation.validator import JUDGED_MODES, effective_tolerance, manoeuvre_from_spec

    poles = _linear_poles(cond)
    out = []
    if not poles:
        return out
    for row in _estimate_rows(cond.rows):
        case = records.get(row["case_id"], {}).get("case")
        if not case:
            continue
        try:
            man = manoeuvre_from_spec(case["manoeuvre"], case.get("duration"))
            t_free = max(s.end for s in man.inputs.values())
            # the set as the run applied it: its test and the modes that test judges
            tol = effective_tolerance(
                get_tolerance(_tol_spec(case.get("tolerance"))), set(man.inputs), man
            )
        except Exception:
            continue
        if not math.isfinite(t_free):
            continue
        judge = set().union(*(JUDGED_MODES.get(i, set()) for i in man.inputs))
        if tol.judged_modes is not None:
            judge &= set(tol.judged_modes)
        ref = _nonlinear(store, row, records)
        if ref is None:
            continue
        from linval.axes import mode_channels, poles_for

        lin_modes = cond.model.modes if cond.model is not None else ()
        for m in estimate_modes(
            ref,
            poles_for(poles, man.inputs, lin_modes),
            t_free,
            tol,
            judge=judge,
            channels=mode_channels(man.inputs),
        ):
            out.append((_case_label(row), m))
    return out


def _estimate_rows(rows: Sequence[dict]) -> list[dict]:
    """Per manoeuvre, the smallest and the largest amplitude flown: the linear regime and the
    furthest from it (every case would cost a matrix pencil each and crowd the table)."""
    by_man: dict[tuple, list[dict]] = {}
    for r in rows:
        if r.get("status") == "ok" and r.get("histories") and r.get("kind") != "sweep":
            by_man.setdefault(_manoeuvre_key(r), []).append(r)
    out = []
    for _key, rs in sorted(by_man.items(), key=lambda kv: str(kv[0])):
        rs = sorted(
            rs,
            key=lambda r: (
                abs(_num(r.get("manoeuvre.amplitude"), 0.0) or 0.0),
                -(_num(r.get("manoeuvre.amplitude"), 0.0) or 0.0),
            ),
        )
        out += [rs[0]] + ([rs[-1]] if len(rs) > 1 else [])
    return out


def _linear_poles(cond: _Condition) -> list[tuple[str, complex]]:
    if cond.model is not None:
        return cond.model.oscillatory_poles()
    row = next((r for r in cond.rows if any(k.startswith("mode.") for k in r)), None)
    if row is None:
        return []
    out = []
    for key in sorted(k for k in row if k.startswith("mode.") and k.endswith(".wn")):
        name = key[5:-3]
        wn, zeta = _num(row[key], None), _num(row.get(f"mode.{name}.zeta"), None)
        if wn and zeta is not None and zeta < 1:
            out.append((name.replace("_", " "), F.pole(wn, zeta)))
    return out


def _nonlinear(store, row: Mapping[str, Any], records: Mapping[str, Any] | None = None):
    from linval.response import Response

    h = _read_histories(store, row, None, records)
    if h is None:
        return None
    names = [n for n in h.names if n.startswith("nonlinear.")]
    return Response(
        h.time,
        np.array([h[n] for n in names]),
        tuple(n[10:] for n in names),
        tuple(h.unit(n) for n in names),
        "jsbsim",
    )


def _case_label(row: Mapping[str, Any]) -> str:
    amp = row.get("manoeuvre.amplitude")
    inp = row.get("manoeuvre.input")
    man = row.get("manoeuvre_name") or f"{INPUT_WORDS.get(inp, inp)} {row.get('manoeuvre.shape')}"
    return f"{man} {fmt_amplitude(amp, inp) if amp is not None else ''}".strip()


# -- text pages ---------------------------------------------------------------------------------
class _Pages:
    """PdfPages with page numbers and the PNG side output."""

    def __init__(self, pdf: PdfPages | None, png_dir: Path | None, campaign: str):
        self.pdf = pdf
        self.png_dir = png_dir
        self.campaign = campaign
        self.count = 0
        self.pngs: list[Path] = []

    def add(self, fig: Figure, png: str | None = None) -> None:
        self.count += 1
        if png and self.png_dir is not None:  # before the page footer: PNGs stand alone
            path = self.png_dir / png
            fig.savefig(path)
            self.pngs.append(path)
        if self.pdf is not None:
            fig.text(
                0.5,
                0.006,
                f"linval report — {self.campaign} — page {self.count}",
                ha="center",
                va="bottom",
                fontsize=6,
                color="#777777",
            )
            self.pdf.savefig(fig)


def _text_figures(
    title: str,
    lines: Sequence[str | tuple[str, str]],
    subtitle: str = "",
    size: float = TEXT_SIZE,
    header: Sequence[str] = (),
) -> list[Figure]:
    """Monospace pages of ``lines`` (a line may be ``(text, colour)``), paginated; ``header``
    (a table's column names) starts every page."""
    per_page = int(LINES_PER_PAGE * TEXT_SIZE / size) - (3 if subtitle else 2) - len(header)
    chunks = [
        list(header) + list(lines[i : i + per_page]) for i in range(0, max(len(lines), 1), per_page)
    ] or [list(header)]
    per_page += len(header)
    figs = []
    for k, chunk in enumerate(chunks):
        fig = Figure(figsize=A4_PORTRAIT)
        head = title if len(chunks) == 1 else f"{title} ({k + 1}/{len(chunks)})"
        fig.text(0.06, 0.975, head, fontsize=12, fontweight="bold", va="top")
        if subtitle:
            fig.text(0.06, 0.953, subtitle, fontsize=8, va="top", color="#444444")
        top = 0.935 if subtitle else 0.95
        step = (top - 0.03) / per_page
        for i, line in enumerate(chunk):
            text, colour = (line, "black") if isinstance(line, str) else line
            fig.text(0.06, top - i * step, text, family=MONO, fontsize=size, va="top", color=colour)
        figs.append(fig)
    return figs


def _title_lines(info, manifest, date, n_cases, counts) -> list[str | tuple[str, str]]:
    lines: list[str | tuple[str, str]] = []
    if info["description"]:
        lines += [*_wrap(info["description"], 100), ""]
    lines += [
        f"results date     {date}",
        f"cases            {n_cases}  ("
        + ", ".join(f"{n} {s}" for s, n in sorted(counts.items()))
        + ")",
        "",
    ]
    lines.append("versions")
    for key in ("linval", "jsbsim", "python", "numpy", "control", "pyarrow"):
        if manifest.get(key):
            lines.append(f"  {key:<14} {manifest[key]}")
    lines += ["", "aircraft files (SHA-256 over every file the aircraft loads)"]
    for name, a in sorted((manifest.get("aircraft") or {}).items()):
        lines.append(f"  {name:<14} {a.get('sha256') or 'not found'}  ({a.get('files', 0)} files)")
        for p in a.get("paths") or []:
            lines.append(f"  {'':<14} {p}")
    for name, a in sorted((manifest.get("shared_files") or {}).items()):
        lines.append(f"  {name:<14} {a.get('sha256')}  ({a.get('files', 0)} files)")
    camp = manifest.get("campaign") or {}
    if camp:
        lines += [
            "",
            f"runner           {camp.get('runner')}",
            f"case ids sha256  {camp.get('case_ids_sha256')}",
        ]
    lines += [
        "",
        "How to read this report",
        "  margin = measured error / allowed error per channel (≤ 1 passes); the worst",
        "  channel is the one with the largest margin. Angles in degrees, throttle in %.",
        "  Time histories: JSBSim (blue) against the linear model (red dashed); the error",
        "  is linear − JSBSim, the green band the tolerance.",
    ]
    return lines


def _summary_order(r: Mapping[str, Any]) -> tuple:
    return (
        str(r.get("aircraft")),
        str(r.get("condition_name")),
        str(r.get("manoeuvre_name")),
        str(r.get("manoeuvre.input")),
        abs(_num(r.get("manoeuvre.amplitude"), 0.0) or 0.0),
        _num(r.get("manoeuvre.amplitude"), 0.0) or 0.0,
        r["case_id"],
    )


SUMMARY_HEAD = (
    f"{'#':>3}  {'case id':<16}  {'aircraft':<9} {'condition':<16} "
    f"{'manoeuvre':<18} {'amplitude':>9}  {'status':<15} {'verdict':<7} "
    f"{'worst channel':<14}"
)


def _summary_lines(rows: Sequence[Mapping[str, Any]]) -> list[str | tuple[str, str]]:
    rows = sorted(rows, key=_summary_order)
    lines: list[str | tuple[str, str]] = []
    for i, r in enumerate(rows, 1):
        verdict, colour = _row_verdict(r)
        worst = r.get("worst_channel")
        margin = _num(r.get("worst_margin"), None)
        wtxt = "-" if not worst else f"{worst} ({margin:.3g})" if margin is not None else worst
        if r.get("kind") == "sweep":
            lim = _num(r.get("validity_limit"), None)
            wtxt = f"limit {fmt_amplitude(lim, r.get('manoeuvre.input'))}"
        amp = r.get("manoeuvre.amplitude")
        amp_txt = (
            "sweep"
            if r.get("kind") == "sweep"
            else fmt_amplitude(_num(amp, None), r.get("manoeuvre.input"))
        )
        lines.append(
            (
                f"{i:>3}  {r['case_id']:<16}  {_cut(r.get('aircraft'), 9):<9} "
                f"{_cut(r.get('condition_name'), 16):<16} "
                f"{_cut(r.get('manoeuvre_name') or r.get('manoeuvre.shape'), 18):<18} "
                f"{amp_txt:>9}  {r.get('status', '?'):<15} {verdict:<7} {wtxt:<14}",
                colour,
            )
        )
    return lines


def _summary_counts(rows: Sequence[Mapping[str, Any]]) -> str:
    from linval.campaign.verdict import count_verdicts, verdict_line

    return (
        f"{len(rows)} cases: {verdict_line(count_verdicts(rows))}; "
        "margin = measured / allowed, ≤ 1 passes"
    )


def _row_verdict(r: Mapping[str, Any]) -> tuple[str, str]:
    from linval.campaign.verdict import case_verdict

    if r.get("status") != "ok":
        return "-", FAIL
    verdict = case_verdict(r)[0]
    if verdict == "not judged":
        return ("done", "black") if r.get("kind") == "sweep" else ("n/j", "black")
    return ("pass", PASS) if verdict == "pass" else ("FAIL", FAIL)


def _failure_lines(rows: Sequence[Mapping[str, Any]]) -> list[str | tuple[str, str]]:
    """Every case that failed its tolerance or did not complete (or left the envelope), each
    with its verdict and the reason in words (:func:`linval.campaign.verdict.case_verdict`),
    then its failing channels against their tolerances."""
    from linval.campaign.verdict import case_verdict
    from linval.judge.sets import get_tolerance

    lines: list[str | tuple[str, str]] = []
    for r in sorted(rows, key=_summary_order):
        status = r.get("status")
        verdict, reason = case_verdict(r)
        failing = [c for c in (*F.CASE_CHANNELS, "w") if r.get(f"{c}.pass") is False]
        if verdict == "pass" or (verdict == "not judged" and status == "ok"):
            continue
        head = (
            f"{r['case_id']}  {r.get('aircraft')} {r.get('condition_name') or ''}  "
            f"{_case_label(r)}: {verdict.upper()}"
        )
        lines.append((head, FAIL))
        for line in _wrap(f"why: {reason}", WRAP - 4):
            lines.append("    " + line)
        try:
            tol = get_tolerance(_tol_spec(r.get("tolerance")))
        except Exception:
            tol = None
        for c in failing if verdict == "fail" else ():
            ct = tol.channels.get(c) if tol else None
            m = _num(r.get(f"{c}.margin"), None)
            desc = r.get(f"{c}.rule") or (ct.describe(_unit(c)) if ct else None)
            rule = f" ({desc})" if desc else ""
            lines.append(
                f"    {c}: error {m:.3g} times what its tolerance allows{rule}"
                if m is not None
                else f"    {c}: failed its tolerance{rule}"
            )
        lines.append("")
    return lines


def _matrix_lines(
    name: str, M: np.ndarray, rows: Sequence[str], cols: Sequence[str], units: Mapping[str, str]
) -> list[str]:
    width = 11
    head = " " * 10 + "".join(f"{c:>{width}}" for c in cols)
    out = [f"{name}  (rows: d/dt of the states; columns: {', '.join(cols)})", head]
    for i, r in enumerate(rows):
        out.append(f"{r:>8}  " + "".join(f"{_g(M[i, j]):>{width}}" for j in range(len(cols))))
    return out


def _g(x: float) -> str:
    return "0" if x == 0 else f"{x:.4g}"


def _condition_lines(
    cond: _Condition, estimates: Sequence[tuple[str, Any]]
) -> list[str | tuple[str, str]]:
    lines: list[str | tuple[str, str]] = []
    stored = next((r for r in cond.rows if r.get("V0") is not None), {})
    cm = cond.model
    if cm is None and not stored:
        lines.append("No case of this condition produced a trim or a model:")
        for r in cond.rows:
            lines.append((f"  {r['case_id']}  {_case_label(r)}  [{r.get('status')}]", FAIL))
            lines += [
                "      " + ln for ln in _wrap(str(r.get("error") or "no reason recorded"), WRAP - 6)
            ]
        if cond.model_note:
            lines += [(ln, FAIL) for ln in _wrap("  " + cond.model_note, WRAP)]
        return lines
    lines.append("Trim")
    if cm is not None:
        op = cm.op
        lines += [
            f"  V0 {op.V0:.2f} ft/s   alpha_e {math.degrees(op.alpha_e):.3f} deg   "
            f"theta_e {math.degrees(op.theta_e):.3f} deg   "
            f"gamma_e {math.degrees(op.gamma_e):.3f} deg",
            f"  elevator {math.degrees(op.controls['elevator_rad']):.3f} deg   throttle "
            + ", ".join(f"{t:.4f}" for t in op.controls["throttle"])
            + "   thrust "
            + ", ".join(f"{t:.1f}" for t in op.controls["thrust_lbf"])
            + " lbf",
            f"  mass {op.mass_slug:.2f} slug   Iyy {op.iyy_slugft2:.0f} slug ft²   "
            f"Mach {op.states.get('mach', math.nan):.3f}   "
            f"qbar {op.states.get('qbar', math.nan):.1f} lbf/ft²",
        ]
    elif stored:
        lines.append(
            f"  V0 {stored['V0']:.2f} ft/s   alpha_e {stored.get('alpha_e_deg'):.3f} "
            f"deg   theta_e {stored.get('theta_e_deg'):.3f} deg   elevator "
            f"{stored.get('elevator_e_deg'):.3f} deg   throttle "
            f"{stored.get('throttle_e'):.4f}"
        )
    else:
        lines.append("  no trim recorded (no case of this condition ran)")
    lines.append("")
    lines.append("Engine lag  τ(s)/ε(s) = k_τ / (1 + s T_τ)")
    if cm is not None:
        from linval.judge.compare import engine_facts

        lines += ["  " + ln for ln in _wrap(engine_facts(cm.engine)["description"], WRAP - 2)]
    elif stored.get("k_tau") is not None:
        from linval.judge.compare import describe_engine

        text = describe_engine(
            stored["k_tau"],
            stored["T_tau"],
            _num(stored.get("engine_dt"), None),
            _num(stored.get("engine_fit_percent"), None),
            _num(stored.get("engine_step"), None),
        )
        lines += ["  " + ln for ln in _wrap(text, WRAP - 2)]
    lines.append("")
    lines += _verdict_lines(cond.rows)
    if cm is not None:
        m = cm.model
        units = m.units
        lines.append("Augmented model  dx/dt = A x + B u")
        if m.condition.get("axes_coupled"):
            lines.append("  6-DoF with the engine states: the propeller's torque couples the axes")
        elif m.condition.get("axes_note"):
            lines.append(f"  WARNING: {m.condition['axes_note']}")
        lines.append("  states " + ", ".join(f"{s} [{units.get(s, '')}]" for s in m.states))
        lines.append("  inputs " + ", ".join(f"{s} [{units.get(s, '')}]" for s in m.inputs))
        lines.append("")
        lines += _matrix_lines("A", m.A, m.states, m.states, units)
        lines.append("")
        lines += _matrix_lines("B", m.B, m.states, m.inputs, units)
        lines.append("  (rebuilt at report time by trimming and linearising this condition again)")
    else:
        lines.append(
            "Augmented model: not rebuilt (the store keeps no matrices; run "
            "'linval report' without --no-models to re-linearise)"
        )
    if cond.model_note:
        lines += [(ln, FAIL) for ln in _wrap("  " + cond.model_note, WRAP)]
    lines.append("")
    lines.append("Modes of the linear model")
    lines.append(
        f"  {'mode':<16}{'eigenvalue [1/s]':>26}{'ωn [rad/s]':>12}{'ζ':>8}"
        f"{'period [s]':>12}{'t½ [s]':>10}"
    )
    if cm is not None:
        for mo in cm.modes:
            p = complex(mo.eigenvalues[0])
            eig = f"{p.real:.4g} ± {abs(p.imag):.4g}j" if p.imag else f"{p.real:.4g}"
            lines.append(
                f"  {mo.name:<16}{eig:>26}{mo.wn:>12.4g}"
                f"{_opt(mo.zeta, 8, '.3f')}{_opt(mo.period, 12, '.3g')}"
                f"{_opt(mo.t_half or mo.t_double, 10, '.3g')}"
            )
    else:
        for key in sorted(k for k in stored if k.startswith("mode.") and k.endswith(".wn")):
            nm = key[5:-3]
            zeta = _num(stored.get(f"mode.{nm}.zeta"), None)
            p = F.pole(stored[key], zeta)
            eig = f"{p.real:.4g} ± {abs(p.imag):.4g}j" if p.imag else f"±{abs(p.real):.4g}"
            lines.append(
                f"  {nm.replace('_', ' '):<16}{eig:>26}{stored[key]:>12.4g}"
                f"{_opt(_num(stored.get(f'mode.{nm}.zeta'), None), 8, '.3f')}"
            )
    lines.append("")
    lines.append("Modes estimated from JSBSim's free response (matrix pencil, after the input)")
    if estimates:
        lines.append(
            f"  {'case':<34}{'mode':<14}{'ωn lin':>9}{'ωn JSBSim':>11}{'ζ lin':>8}"
            f"{'ζ JSBSim':>10}{'period':>9}  verdict"
        )
        for label, e in estimates:
            v = {True: "pass", False: "FAIL", None: "-"}[e.passed]
            lines.append(
                (
                    f"  {_cut(label, 33):<34}{e.name:<14}{e.wn_linear:>9.4f}"
                    f"{e.wn_nonlinear:>11.4f}{e.zeta_linear:>8.3f}{e.zeta_nonlinear:>10.3f}"
                    f"{e.period_nonlinear:>8.2f}s  {v}",
                    FAIL if e.passed is False else "black",
                )
            )
    else:
        lines.append("  none (no free response long enough to hold a period)")
    sweeps = [r for r in cond.rows if r.get("kind") == "sweep"]
    if sweeps:
        lines += [
            "",
            "Amplitude sweeps (validity limit per channel: where the nonlinear part "
            "breaks the tolerance; small-amplitude slope; model error at the smallest "
            "amplitude, integration removed)",
        ]
        for r in sweeps:
            lines.append(f"  {_case_label(r)}  [{r.get('status')}]")
            for c in _channels_of([r]):
                lim = _num(r.get(f"{c}.validity_limit"), None)
                me = _num(r.get(f"{c}.model_error_percent"), None)
                flag = (
                    "   MODEL ERROR: the linear model itself is off"
                    if r.get(f"{c}.model_error")
                    else ""
                )
                lines.append(
                    f"    {c:<6} limit {fmt_amplitude(lim, r.get('manoeuvre.input')):>9}"
                    f"  ({r.get(f'{c}.limit_bound')})   slope "
                    f"{_num(r.get(f'{c}.slope')):.2f}"
                    + ("" if me is None else f"   model error {me:.2g} %")
                    + flag
                )
    return lines


def _verdict_lines(rows: Sequence[Mapping[str, Any]]) -> list[str | tuple[str, str]]:
    """Each case's verdict as the run recorded it: the test, per channel the rule applied, the
    measured and allowed figures, and the reasons in words (nothing recomputed here)."""
    cases = [r for r in sorted(rows, key=_summary_order) if r.get("kind") != "sweep"]
    if not cases:
        return []
    lines: list[str | tuple[str, str]] = [
        "Verdicts (per channel: the rule applied, measured against allowed, and why)"
    ]
    for r in cases:
        status = r.get("status")
        label = f"  {r['case_id']}  {_case_label(r)}"
        if status != "ok":
            lines.append((f"{label}: did not complete ({status})", FAIL))
            lines += [
                "      " + ln for ln in _wrap(str(r.get("error") or "no reason recorded"), WRAP - 6)
            ]
            continue
        verdict = plain(r.get("verdict")) or {True: "pass", False: "fail"}.get(
            plain(r.get("pass")), "not judged"
        )
        test = plain(r.get("test")) or plain(r.get("tolerance_name")) or ""
        lines.append(
            (
                f"{label}: {verdict.upper() if verdict == 'fail' else verdict} — {test}",
                FAIL if verdict == "fail" else PASS if verdict == "pass" else "black",
            )
        )
        unjudged = []
        for c in (*F.CASE_CHANNELS, "w"):
            rule, measured, allowed, reason = (
                plain(r.get(f"{c}.{k}")) for k in ("rule", "measured", "allowed", "reason")
            )
            passed = plain(r.get(f"{c}.pass"))
            if passed is None:
                if rule or f"{c}.peak_error" in r:
                    unjudged.append(c)
                continue
            word = "pass" if passed else "FAIL"
            text = f"{c}: {word} — {rule or 'rule not recorded'}"
            if measured:
                text += f"; measured {measured}"
            if allowed:
                text += f"; allowed {allowed}"
            colour = FAIL if passed is False else "black"
            lines += [
                (("    " if i == 0 else "        ") + ln, colour)
                for i, ln in enumerate(_wrap(text, WRAP - 8))
            ]
            if reason:
                lines += [
                    (("      why: " if i == 0 else "        ") + ln, colour)
                    for i, ln in enumerate(_wrap(str(reason), WRAP - 12))
                ]
        if unjudged:
            lines.append(f"    not judged by this test: {', '.join(unjudged)}")
    lines.append("")
    return lines


def _opt(v, width: int, spec: str) -> str:
    return f"{'-':>{width}}" if v is None else f"{v:>{width}{spec}}"


def _cut(s: Any, n: int) -> str:
    s = "" if s is None else str(s)
    return s if len(s) <= n else s[: n - 1] + "…"


def _wrap(text: str, width: int) -> list[str]:
    import textwrap

    out = []
    for para in str(text).splitlines() or [""]:
        out += textwrap.wrap(para, width, subsequent_indent="  ") or [""]
    return out


def _slug(s: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in s).strip("_")


# -- the report ---------------------------------------------------------------------------------
def write_report(
    directory: str | Path,
    pdf: str | Path | None = None,
    png_dir: str | Path | None = None,
    *,
    models: bool = True,
    worst: int = 2,
    date: str | None = None,
) -> Report:
    """Write the validation report of a results store.

    Parameters
    ----------
    directory : str or Path
        A results directory written by ``linval run``.
    pdf : str or Path, optional
        The PDF to write (default ``DIR/report.pdf``); ``False``-y with ``png_dir`` given
        writes PNGs only.
    png_dir : str or Path, optional
        Also write every figure as PNG there (created if needed).
    models : bool
        Rebuild each condition's augmented model for its A and B (needs JSBSim and the
        aircraft); without it the condition pages show the stored trim, k_τ, T_τ and modes.
    worst : int
        Time-history figures per condition: its cases with the largest worst-channel margin.
    date : str, optional
        Date printed on the title page (default: :func:`results_date`).

    Returns
    -------
    Report
    """
    t0 = time.perf_counter()
    store, rows, records, manifest, notes = load_store(directory, with_notes=True)
    info = _campaign_info(store, manifest)
    pdf_path = (
        Path(pdf) if pdf else (None if png_dir and pdf is False else store.root / "report.pdf")
    )
    png_path = None
    if png_dir is not None:
        png_path = Path(png_dir)
        png_path.mkdir(parents=True, exist_ok=True)
    conditions = _group(rows, records)
    if models:
        notes += rebuild_models(conditions, records, manifest)
    counts: dict[str, int] = {}
    for r in rows:
        counts[str(r.get("status"))] = counts.get(str(r.get("status")), 0) + 1
    date = date or results_date(store)
    meta = {
        "Title": f"linval validation report: {info['name']}",
        "Author": "linval",
        "Subject": f"{len(rows)} cases, {len(conditions)} conditions",
        "Creator": f"linval {manifest.get('linval', '')}".strip(),
        "CreationDate": None,
    }
    with style():
        ctx = PdfPages(pdf_path, metadata=meta) if pdf_path else _NullPdf()
        with ctx as pdfpages:
            pages = _Pages(pdfpages if pdf_path else None, png_path, info["name"])
            for fig in _text_figures(
                f"linval validation report: {info['name']}",
                _title_lines(info, manifest, date, len(rows), counts),
                size=8.5,
            ):
                pages.add(fig)
            for fig in _text_figures(
                "Summary: every case",
                _summary_lines(rows),
                _summary_counts(rows),
                header=(SUMMARY_HEAD, "-" * len(SUMMARY_HEAD)),
            ):
                pages.add(fig)
            fails = _failure_lines(rows)
            for fig in _text_figures(
                "Failed cases and their reasons", fails or ["none: every case ran and passed"]
            ):
                pages.add(fig)
            entries = limit_entries(conditions)
            pages.add(F.campaign_figure(entries, title=info["name"]), "campaign_limits.png")
            for cond in conditions:
                _condition_pages(pages, cond, store, records, worst, notes)
            if notes:
                for fig in _text_figures("Notes", [ln for n in notes for ln in _wrap(n, WRAP)]):
                    pages.add(fig)
    return Report(
        pdf_path,
        tuple(pages.pngs),
        pages.count,
        len(rows),
        len(conditions),
        time.perf_counter() - t0,
        tuple(notes),
    )


class _NullPdf:
    def __enter__(self):
        return None

    def __exit__(self, *exc):
        return False


def _condition_pages(
    pages: _Pages, cond: _Condition, store, records, worst: int, notes: list[str] | None = None
) -> None:
    estimates = estimated_modes(cond, store, records)
    title = f"{cond.aircraft} — {cond.name} ({condition_text(cond.condition)})"
    for fig in _text_figures(
        title,
        _condition_lines(cond, estimates),
        f"{len(cond.rows)} case(s); trim, augmented model and modes",
    ):
        pages.add(fig)
    if cond.model is not None:
        ps = F.pole_set(
            cond.model,
            [(lbl, F.pole(e.wn_nonlinear, e.zeta_nonlinear)) for lbl, e in estimates],
            title,
        )
    else:
        ps = F.PoleSet(
            title,
            tuple((n, p) for n, q in _linear_poles(cond) for p in (q, q.conjugate())),
            tuple((lbl, F.pole(e.wn_nonlinear, e.zeta_nonlinear)) for lbl, e in estimates),
        )
    if ps.linear:
        pages.add(F.pole_map_figure(ps), f"{cond.slug}_poles.png")
    _frequency_pages(pages, cond, store, records)
    by_man: dict[tuple, list[dict]] = {}
    for r in cond.rows:
        if r.get("kind") not in ("sweep", "frequency"):
            by_man.setdefault(_manoeuvre_key(r), []).append(r)
    for _key, rows in sorted(by_man.items(), key=lambda kv: str(kv[0])):
        ok = [r for r in rows if r.get("status") == "ok" and r.get("manoeuvre.amplitude")]
        if len({abs(float(r["manoeuvre.amplitude"])) for r in ok}) >= 2:
            s = _series(cond, ok)
            pages.add(
                F.amplitude_figure(s), f"{cond.slug}_{_slug(_manoeuvre_label(ok[0]))}_amplitude.png"
            )
    ranked = sorted(
        (r for r in cond.rows if r.get("histories") and r.get("kind") != "frequency"),
        key=lambda r: (-(_num(r.get("worst_margin"), -1.0) or -1.0), r["case_id"]),
    )
    for r in ranked[:worst]:
        h = _read_histories(store, r, notes, records)
        if h is None:
            continue
        view = F.case_view_from_store(h, r, records.get(r["case_id"], {}).get("case"))
        pages.add(F.case_figure(view), f"case_{r['case_id']}.png")


def _frequency_pages(pages: _Pages, cond: _Condition, store, records) -> None:
    """Frequency-domain cases of a condition: the J table, a Bode overlay per case (with
    coherence), and per manoeuvre flown at two or more amplitudes the amplitude overlay and
    J and band against amplitude."""
    rows = [
        r
        for r in cond.rows
        if r.get("kind") == "frequency" and _num(r.get("amplitudes_flown"), None) is None
    ]  # sweeps: no histories
    if not rows:
        return
    from linval.campaign.histories import read_histories
    from linval.validation.frequency import result_from_histories

    results: list[tuple[dict, Any]] = []
    for r in sorted(
        rows,
        key=lambda r: (
            _manoeuvre_label(r),
            abs(_num(r.get("manoeuvre.amplitude"), 0.0) or 0.0),
            r["case_id"],
        ),
    ):
        case = records.get(r["case_id"], {}).get("case")
        if r.get("status") != "ok" or not r.get("histories") or not case:
            results.append((r, None))
            continue
        h = read_histories(store.root / r["histories"])
        model = cond.model.model if cond.model is not None else None
        from linval.nonlinear.session import DEFAULT_DT

        dt = case.get("dt") or DEFAULT_DT
        results.append((r, result_from_histories(h, case, model=model, dt=dt)))
    head = (
        "manoeuvre                      amplitude  output   cost J  (estim.)  "
        "validity band [rad/s]   pass"
    )
    lines: list[str | tuple[str, str]] = []
    for r, res in results:
        label = _cut(_manoeuvre_label(r, short=True), 30)
        amp = fmt_amplitude(_num(r.get("manoeuvre.amplitude")), str(r.get("manoeuvre.input")))
        if res is None:
            lines.append(
                (f"{label:<30} {amp:>9}  {r.get('status')}: {_cut(r.get('error') or '', 60)}", FAIL)
            )
            continue
        for x in res.responses:
            band = "none" if x.band is None else f"{x.band[0]:.3g} - {x.band[1]:.3g}"
            est = _num(r.get(f"{x.output}.estimator_cost"), None)
            lines.append(
                (
                    f"{label:<30} {amp:>9}  {x.output:<6} {x.cost:8.2f}  "
                    f"({_opt(est, 6, '.2f')})  {band:<22}  "
                    f"{'yes' if x.passed else 'NO'}",
                    PASS if x.passed else FAIL,
                )
            )
    for fig in _text_figures(
        f"{cond.label}: frequency responses, cost J (Tischler & Remple)",
        lines,
        "J against the linear model's frequency response; "
        "(estim.): the estimator's share, from the linear model's own "
        "flight",
        header=(head, "-" * len(head)),
    ):
        pages.add(fig)
    by_man: dict[str, list] = {}
    for r, res in results:
        if res is None:
            continue
        pages.add(F.bode_figure(res), f"freq_{r['case_id']}.png")
        by_man.setdefault(_manoeuvre_label(r), []).append(res)
    for label, group in by_man.items():
        if len({g.amplitude for g in group}) >= 2:
            slug = f"{cond.slug}_{_slug(label)}"
            pages.add(F.amplitude_bode_figure(group), f"{slug}_bode_amplitudes.png")
            pages.add(F.amplitude_cost_figure(group), f"{slug}_cost_amplitudes.png")


__all__ = [
    "Report",
    "limit_entries",
    "load_store",
    "rebuild_models",
    "results_date",
    "write_report",
]
