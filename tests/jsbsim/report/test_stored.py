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
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from linval.campaign.conditions import condition_key
from linval.campaign.store import ResultStore

pypdf = pytest.importorskip("pypdf")

REPO = Path(__file__).resolve().parents[3]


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
    # a case stores the estimates of the modes its test judges (part60's doublet judges none);
    # the report estimates every mode from the stored free responses of the smallest and the
    # largest amplitude per manoeuvre, with no flight
    from linval.report.pdf import load_store
    from linval.report.stored import attach_stored, group_conditions, stored_conditions

    doublets = [r for r in summary if r["manoeuvre.input"] == "eta"]
    assert all(not r.get("estimated_modes") for r in doublets)
    st, rows, records, _m = load_store(out)
    (cond,) = group_conditions(rows, records)
    attach_stored([cond], stored_conditions(st, records, []), st, records)
    sp = [e for _label, e in cond.estimates if e.name == "short period"]
    assert len(sp) == 3  # the 0.5° and the 1° doublet, the 2 % throttle step
    for e in sp:
        assert e.wn_nonlinear == pytest.approx(cm.modes[0].wn, rel=0.05)


def test_a_rerun_gives_the_same_summary_and_conditions_bytes(real_store):
    tmp, out = real_store
    again = _run(tmp, "two")
    for name in ("summary.parquet", "conditions.parquet"):
        assert (out / name).read_bytes() == (again / name).read_bytes(), name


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
