"""The report renders stored values only (issue 27 item 4).

* the validity limit is the sweep's, read off the stored margins — where the report's old
  definition differed (a channel failing at the smallest amplitude, one sign flown further);
* a run stores each condition's model (``conditions.parquet``) and each case's mode
  estimates (summary columns), reruns give the same bytes, and ``linval report`` of such a
  store runs with JSBSim blocked and imports nothing of the JSBSim side;
* a store written before (no stored models) still reports, recomputing its conditions and
  saying so once, with the same pages.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from linval.campaign.store import CONDITION_SCHEMA, ConditionModels, ResultStore, condition_key
from linval.judge.compare import compare
from linval.judge.limits import grid_bracket, limit_bound, limit_from_margins, side_limit
from linval.response import CHANNEL_UNITS, Response
from linval.units import DEG

pypdf = pytest.importorskip("pypdf")

REPO = Path(__file__).resolve().parents[1]


# -- the one definition of a validity limit -----------------------------------------------------
def test_grid_limit_is_the_largest_passing_magnitude_below_the_first_failure():
    assert grid_bracket([]) == ("none", -1)
    assert grid_bracket([math.nan, 0.5]) == ("none", -1)  # not judged at the smallest
    assert grid_bracket([0.2, 0.9]) == ("above", 1)
    assert grid_bracket([1.5, 0.2]) == ("below", 0)
    assert grid_bracket([0.2, math.nan, 3.0]) == ("within", 1)  # NaN above the smallest fails
    assert side_limit([0.1, 0.2, 0.4], [0.3, 0.8, 1.2]) == (0.2, "within")
    assert side_limit([0.1, 0.2], [1.1, 0.5]) == (None, "below")
    assert limit_bound(["above", "none"], 0.2) == "above"  # one sign flown: its bound
    assert limit_bound(["below", "none"], None) == "below"
    assert limit_bound(["within", "above"], 0.2) == "within"


#: A synthetic aircraft: q's error grows like Q2 a² (every other channel's is negligible).
SP = complex(-1.2, 3.8)
CHANNELS = ("q", "theta")
BOUNDS = {"name": "part60", "channels": {"q": {"peak_deg": 2.0}, "theta": {"peak_deg": 1.5}}}


def _comparison(a: float, q2: float):
    t = np.arange(0.0, 10.0 + 0.025, 0.05)
    s = np.clip(t - 1.0, 0.0, None)
    base = np.exp(SP.real * s) * np.sin(SP.imag * s) * (t > 1.0)
    drift = (1 - np.exp(-0.3 * s)) * (t > 1.0)
    lin = np.vstack([3.0 * a * base, a * base])
    nl = lin + np.vstack([q2 * a * a * drift, 1e-4 * a * a * drift])
    units = tuple(CHANNEL_UNITS[c] for c in CHANNELS)
    return compare(
        Response(t, nl, CHANNELS, units, "jsbsim"),
        Response(t, lin, CHANNELS, units, "linear"),
        channels=CHANNELS,
        tolerance=BOUNDS,
    )


def _rows(amps, q2):
    """Summary rows as a campaign stores them (ChannelResult.summary_fields)."""
    rows = []
    for k, a in enumerate(amps):
        c = _comparison(a, q2)
        row = {"case_id": f"c{k:03d}", "kind": "validate", "status": "ok"}
        row.update({"manoeuvre.amplitude": a, "manoeuvre.input": "eta"})
        row.update({"manoeuvre_name": "doublet", "tolerance": "part60"})
        for ch in c.channels:
            row[f"{ch.name}.peak_error"] = ch.metrics.peak_error
            row.update(ch.summary_fields())
        rows.append(row)
    return rows


@pytest.mark.parametrize(
    "amps_deg, q2, expect",
    [
        # q fails even at the smallest amplitude: the report used to say "< 0.5°" with the
        # smallest amplitude as its value; the sweep has no value
        ((0.5, -0.5, 1.0, -1.0, 2.0, -2.0), 2000.0, (None, "below")),
        # the negative side flown only to 1°: the report pooled the signs (≥ 2°)
        ((0.5, 1.0, -1.0, 2.0), 1.0, (1.0 * DEG, "above")),
        # a crossing between 1° and 2°: the report interpolated it (1.38°), the sweep reads
        # the largest amplitude that passes
        ((0.5, -0.5, 1.0, -1.0, 2.0, -2.0), 60.0, (1.0 * DEG, "within")),
    ],
)
def test_the_report_limit_is_the_sweeps_from_the_stored_margins(amps_deg, q2, expect):
    from linval.report.amplitude import channel_limits, limit_entries
    from linval.report.stored import ConditionGroup
    from linval.validation.sweep import sweep

    amps = [a * DEG for a in amps_deg]
    res = sweep(
        lambda a: _comparison(a, q2), amps, channels=CHANNELS, tolerance=BOUNDS, refine=False
    )
    rows = _rows(amps, q2)
    limits = channel_limits(rows, CHANNELS)
    for ch in CHANNELS:
        lim = res.limits[ch]
        bound = limit_bound((lim.bound_positive, lim.bound_negative), lim.limit)
        assert limits[ch] == (lim.limit, bound), ch
    assert limits["q"][1] == expect[1]
    if expect[0] is None:
        assert limits["q"][0] is None
    else:
        np.testing.assert_allclose(limits["q"][0], expect[0], rtol=1e-12)
    cond = ConditionGroup("k", "A4", "cruise", {"altitude_ft": 15000.0, "mach": 0.7})
    cond.rows = rows
    (entry,) = limit_entries([cond])
    assert (entry.bound, entry.channel) == (expect[1], None if expect[1] == "above" else "q")
    if expect[0] is None:
        assert entry.limit is None and entry.note == "< 0.5°, the smallest amplitude flown"


def test_a_flight_that_left_the_envelope_fails_at_its_amplitude():
    from linval.report.amplitude import channel_limits

    rows = _rows([0.5 * DEG, 1.0 * DEG], 1.0)
    rows[1]["status"] = "out-of-envelope"
    assert channel_limits(rows, ["q"])["q"] == (0.5 * DEG, "within")
    assert limit_from_margins([0.5 * DEG, 1.0 * DEG], [0.2, math.inf]) == (0.5 * DEG, "within")


def test_the_largest_model_of_a_condition_is_stored_once():
    def rec(cid, states, aircraft="A4"):
        payload = {"states": states, "inputs": ["eta"], "outputs": states, "modes": []}
        return {
            "case_id": cid,
            "case": {"aircraft": aircraft, "condition": {"mach": 0.7}},
            "labels": {"condition_name": "cruise"},
            "condition_model": json.dumps(payload, sort_keys=True),
        }

    models = ConditionModels()
    for r in (rec("a", ["u", "w"]), rec("b", ["u", "w", "v"]), rec("c", ["u", "w", "p"])):
        models.add(r)
    models.add(rec("d", ["u"], aircraft="B747"))
    models.add({"case_id": "e", "case": {"aircraft": "x", "condition": {}}})  # no model
    rows = models.rows()
    assert {r["case_id"] for r in rows} == {"b", "d"}  # the most states, the first of a tie
    assert [r["condition_key"] for r in rows] == sorted(r["condition_key"] for r in rows)
    a4 = next(r for r in rows if r["aircraft"] == "A4")
    assert a4["condition_key"] == condition_key("A4", {"mach": 0.7})
    assert a4["states"] == ["u", "w", "v"] and a4["condition"] == '{"mach": 0.7}'
    assert models.table().schema == CONDITION_SCHEMA


# -- a real campaign ------------------------------------------------------------------------------
CAMPAIGN = """
[campaign]
name = "stored"
duration = 8.0
tolerance = "part60"

[conditions.cruise]
altitude_ft = 15000
mach = 0.7

[manoeuvres.doublet]
input = "elevator"
shape = "doublet"
start = 1.0
width = 1.0

[manoeuvres.step]
input = "throttle"
shape = "step"
start = 1.0

[[matrix]]
aircraft = ["A4"]
conditions = ["cruise"]
manoeuvres = ["doublet"]
amplitudes = { elevator = ["0.5deg", "1deg"] }

[[matrix]]
aircraft = ["A4"]
conditions = ["cruise"]
manoeuvres = ["step"]
amplitudes = { throttle = ["2%"] }
tolerances = ["linval"]
"""


def _run(tmp: Path, name: str) -> Path:
    from linval.campaign import load_campaign, run_campaign

    path = tmp / "stored.toml"
    path.write_text(textwrap.dedent(CAMPAIGN))
    res = run_campaign(load_campaign(path), tmp / name, workers=1, progress=False)
    assert set(res.counts) == {"ok"}, res.counts
    return res.out_dir


@pytest.fixture(scope="module")
def real_store(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("stored")
    return tmp, _run(tmp, "one")


def _text(pdf: Path) -> list[str]:
    return [p.extract_text() for p in pypdf.PdfReader(pdf).pages]


@pytest.mark.jsbsim
def test_a_run_stores_its_condition_models_and_mode_estimates(real_store):
    from linval.axes import axis_of
    from linval.campaign.cases import condition_from_case, condition_payload
    from linval.validation.validator import Validator

    _tmp, out = real_store
    store = ResultStore(out)
    summary = pq.read_table(store.summary_path).to_pylist()
    (row,) = pq.read_table(store.conditions_path).to_pylist()
    assert {r["condition_key"] for r in summary} == {row["condition_key"]}
    rec = store.read_record(summary[0]["case_id"])
    assert row["condition_key"] == condition_key("A4", rec["case"]["condition"])
    # the model the run validated with, bit for bit
    v = Validator()
    cm = v.prepare(condition_from_case(rec["case"]))
    want = condition_payload(cm, v.dt, axis_of({"eta"}))
    assert row["A"] == want["A"] and row["B"] == want["B"] and row["C"] == want["C"]
    assert row["states"] == ["u", "w", "q", "theta", "h", "tau"]
    assert [m["name"] for m in row["modes"]] == [m.name for m in cm.modes]
    assert row["engine.description"] == want["engine.description"]
    assert json.loads(row["units"])["tau"] == "lbf"
    # every mode estimate the cases made, judged or reported only
    doublets = [r for r in summary if r["manoeuvre.input"] == "eta"]
    for r in doublets:
        assert "short period" in r["estimated_modes"].split(",")
        assert r["estimate.short_period.wn"] == pytest.approx(cm.modes[0].wn, rel=0.05)


@pytest.mark.jsbsim
def test_a_rerun_gives_the_same_summary_and_conditions_bytes(real_store):
    tmp, out = real_store
    again = _run(tmp, "two")
    for name in ("summary.parquet", "conditions.parquet"):
        assert (out / name).read_bytes() == (again / name).read_bytes(), name


@pytest.mark.jsbsim
def test_the_report_of_a_new_store_needs_no_jsbsim(real_store, tmp_path):
    """``linval report`` in a process where ``import jsbsim`` fails: the PDF is written from
    the store, and nothing of the JSBSim side (nor the Validator) was imported."""
    _tmp, out = real_store
    pdf = tmp_path / "r.pdf"
    code = textwrap.dedent(
        f"""
        import json, sys
        sys.modules["jsbsim"] = None  # any import of jsbsim raises ImportError
        from linval.cli import main
        status = main(["report", {str(out)!r}, "--pdf", {str(pdf)!r}, "--no-png"])
        bad = sorted(m for m in sys.modules if m.startswith(("linval.nonlinear", "jsbsim.",
                     "linval.validation.validator")) or (m == "jsbsim" and sys.modules[m]))
        print(json.dumps({{"status": status, "imported": bad}}))
        """
    )
    env = {**os.environ, "PYTHONPATH": str(REPO), "MPLBACKEND": "Agg"}
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=tmp_path
    )
    assert proc.returncode == 0, proc.stderr
    got = json.loads(proc.stdout.strip().splitlines()[-1])
    assert got == {"status": 0, "imported": []}
    text = "\n".join(_text(pdf))
    assert "as the run built it" in text and "recomputed" not in text
    assert "Modes estimated from JSBSim" in text and "short period" in text


def _strip_models(src: Path, dst: Path, keep_records: bool = False) -> ResultStore:
    """A copy of a store as linval 0.2 wrote it: no conditions.parquet, no condition models
    in the records, no mode estimates in the summary (``keep_records``: the records as
    they are, only conditions.parquet gone)."""
    import shutil

    shutil.copytree(src, dst)
    store = ResultStore(dst)
    ids = sorted(store.done_ids())
    if not keep_records:
        for cid in ids:
            rec = store.read_record(cid)
            rec.pop("condition_model", None)
            rec.pop("checksum", None)
            rec["summary"] = {
                k: v
                for k, v in rec["summary"].items()
                if not k.startswith("estimate") and k != "estimated_modes"
            }
            store.write_record(rec)
        store.compact(ids)
    store.conditions_path.unlink()
    return store


@pytest.mark.jsbsim
def test_an_old_store_is_recomputed_and_says_so_once(real_store, tmp_path):
    from linval.report.pdf import write_report

    _tmp, out = real_store
    date = "2026-01-02"
    new = write_report(out, tmp_path / "new.pdf", models=True, worst=1, date=date)
    assert new.notes == ()
    # only conditions.parquet gone: the models come from the records, nothing recomputed
    kept = _strip_models(out, tmp_path / "kept", keep_records=True)
    again = write_report(kept.root, tmp_path / "kept.pdf", worst=1, date=date)
    assert again.notes == () and _text(again.pdf) == _text(new.pdf)
    # a store that predates stored models
    old = _strip_models(out, tmp_path / "old")
    assert "estimated_modes" not in pq.read_schema(old.summary_path).names
    rep = write_report(old.root, tmp_path / "old.pdf", worst=1, date=date)
    assert [n for n in rep.notes if "recomputed" in n] == [
        "1 condition recomputed: the store predates stored models"
    ]
    assert len(rep.notes) == 1, rep.notes  # rebuilt bit-identically: nothing differs
    old_pages, new_pages = _text(rep.pdf), _text(new.pdf)
    assert "Notes" in old_pages[-1] and len(old_pages) == len(new_pages) + 1
    # the same pages, the rebuilt model and estimates included, but for where A and B came from
    rebuilt = (
        "(rebuilt at report time by trimming and linearising this condition again: "
        "the store predates stored models)"
    )
    stored = "(as the run built it: the store's conditions.parquet)"
    assert sum(rebuilt in p for p in old_pages) == 1
    assert [p.replace(rebuilt, "A, B") for p in old_pages[:-1]] == [
        p.replace(stored, "A, B") for p in new_pages
    ]
    # without models=True the old store is reported from its summary alone, no JSBSim
    bare = write_report(old.root, tmp_path / "bare.pdf", models=False, worst=1, date=date)
    assert bare.notes == ()
    assert "not rebuilt (the store keeps no matrices" in "\n".join(_text(bare.pdf))


@pytest.mark.jsbsim
def test_a_damaged_conditions_file_is_named_and_the_records_stand_in(real_store, tmp_path):
    import shutil

    from linval.report.pdf import write_report

    _tmp, out = real_store
    shutil.copytree(out, tmp_path / "s")
    store = ResultStore(tmp_path / "s")
    data = store.conditions_path.read_bytes()
    store.conditions_path.write_bytes(data[: len(data) // 2])
    assert [d.path for d in store.check_files()] == [store.conditions_path]
    rep = write_report(store.root, tmp_path / "r.pdf", worst=0, date="2026-01-02")
    assert len(rep.notes) == 1 and "conditions.parquet" in rep.notes[0], rep.notes
    assert "as the run built it" in "\n".join(_text(rep.pdf))  # from the records' models
    store.clear()
    assert not store.conditions_path.exists()
