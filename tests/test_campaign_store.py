"""The results store: atomic writes, histories round trip, deterministic tables, manifests."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from importlib import metadata
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
from numpy.testing import assert_array_equal

import linval
from linval.campaign import ResultStore, read_histories
from linval.campaign import histories as hist_mod
from linval.campaign import manifest as manifest_mod
from linval.campaign import store as store_mod
from linval.campaign.spec import campaign_from_mapping
from linval.errors import LinvalError
from linval.response import Response


def test_histories_round_trip_keeps_values_units_and_meta(tmp_path):
    t = np.linspace(0.0, 2.0, 9)
    r = Response(
        t,
        np.vstack([np.sin(t), np.cos(t)]),
        ("nonlinear.q", "input.eta"),
        ("rad/s", "rad"),
        "jsbsim",
        {"aircraft": "A4", "dt": np.float64(0.25)},
    )
    path = tmp_path / "h.parquet"
    hist_mod.write_histories(path, hist_mod.histories_payload(r))
    back = read_histories(path)
    assert_array_equal(back.time, r.time)
    assert_array_equal(back.values, r.values)  # float64 all the way: bit-exact
    assert back.names == r.names and back.units == r.units
    assert back.source == "jsbsim" and back.meta == {"aircraft": "A4", "dt": 0.25}
    # an analyst reading with pandas sees time and the signals as columns
    import pandas as pd

    assert list(pd.read_parquet(path).columns) == ["time", "nonlinear.q", "input.eta"]


def test_histories_columns_are_required_and_nan_stays_a_value(tmp_path):
    """Every column is declared non-nullable (Parquet "required": no definition levels), and
    a NaN sample, a value and not a null, is read back as NaN; a file of the earlier,
    nullable columns still reads."""
    import pyarrow.parquet as pq

    t = np.arange(5) * 0.5
    vals = np.vstack([[0.0, np.nan, 1.0, -np.inf, 2.0], t])
    r = Response(t, vals, ("nonlinear.q", "input.eta"), ("rad/s", "rad"), "jsbsim", {})
    path = tmp_path / "h.parquet"
    hist_mod.write_histories(path, hist_mod.histories_payload(r))
    pf = pq.ParquetFile(path)
    assert [f.nullable for f in pf.schema_arrow] == [False, False, False]
    assert [pf.schema.column(i).max_definition_level for i in range(3)] == [0, 0, 0]
    back = read_histories(path)
    assert_array_equal(back.values, vals)  # NaN and -inf where they were
    table = pq.read_table(path)
    old = tmp_path / "old.parquet"
    pq.write_table(
        table.cast(
            pa.schema([f.with_nullable(True) for f in table.schema], metadata=table.schema.metadata)
        ),
        old,
    )
    assert pq.ParquetFile(old).schema_arrow.field("time").nullable
    again = read_histories(old)
    assert_array_equal(again.values, vals)
    assert again.units == ("rad/s", "rad")


def test_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "summary.parquet"
    one = pa.table({"a": [1]})
    store_mod.atomic_write_batches(path, one.schema, [one])
    before = path.read_bytes()

    def broken():
        yield pa.table({"a": [2]})  # a first row group written, then the "kill"
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        store_mod.atomic_write_batches(path, one.schema, broken())
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["summary.parquet"]


def test_column_types_follow_values_not_order():
    rows = [
        {"case_id": "b", "x": None, "ok": None, "n": 1},
        {"case_id": "a", "x": 1, "ok": True, "n": 2, "extra": "s"},
        {"case_id": "c", "x": 2.5, "ok": False, "n": 3},
    ]
    table = store_mod.rows_to_table(rows)
    types = {f.name: f.type for f in table.schema}
    assert types == {
        "case_id": pa.string(),
        "x": pa.float64(),
        "ok": pa.bool_(),
        "n": pa.int64(),
        "extra": pa.string(),
    }
    assert table.column("x").to_pylist() == [None, 1.0, 2.5]


def test_rows_with_the_same_keys_make_the_table_rows_in_any_key_order_make():
    # rows with the schema's keys in its order are transposed at once; any other row makes
    # the table be built column by column: both give the same table, and the types follow
    # the values (ints in a float column become floats, 2**60 included; a numpy float too)
    rows = [
        {"case_id": "a", "x": 1, "y": np.float64(0.25), "ok": True, "s": "p"},
        {"case_id": "b", "x": 2.5, "y": None, "ok": False, "s": None},
        {"case_id": "c", "x": 2**60, "y": 1.5, "ok": None, "s": "q"},
    ]
    fast = store_mod.rows_to_table(rows)
    shuffled = [rows[0], dict(reversed(list(rows[1].items()))), rows[2]]
    slow = store_mod.rows_to_table(shuffled, fast.schema)
    assert fast.equals(slow)
    assert {f.name: f.type for f in fast.schema} == {
        "case_id": pa.string(),
        "x": pa.float64(),
        "y": pa.float64(),
        "ok": pa.bool_(),
        "s": pa.string(),
    }
    assert fast.column("x").to_pylist() == [1.0, 2.5, float(2**60)]
    assert fast.column("y").to_pylist() == [0.25, None, 1.5]
    assert fast.column("ok").to_pylist() == [True, False, None]


def test_directory_hash_sees_content_and_names(tmp_path):
    d = tmp_path / "plane"
    (d / "Engines").mkdir(parents=True)
    (d / "plane.xml").write_text("<fdm_config/>")
    (d / "Engines" / "e.xml").write_text("<engine/>")
    h1 = manifest_mod.hash_directory(d)
    # independent reference: the same recipe written out by hand
    ref = hashlib.sha256()
    for rel in ("Engines/e.xml", "plane.xml"):
        ref.update(rel.encode() + b"\0")
        ref.update(hashlib.sha256((d / rel).read_bytes()).digest())
    assert h1 == {"sha256": ref.hexdigest(), "files": 2}
    (d / "plane.xml").write_text("<fdm_config />")
    h2 = manifest_mod.hash_directory(d)["sha256"]
    assert h2 != h1["sha256"]
    shutil.move(d / "Engines" / "e.xml", d / "Engines" / "f.xml")  # same bytes, new name
    assert manifest_mod.hash_directory(d)["sha256"] != h2


def _campaign():
    return campaign_from_mapping(
        {
            "campaign": {"name": "m", "runner": "test_campaign_fakes:run_case"},
            "conditions": {"c": {"altitude_ft": 1000, "mach": 0.3}},
            "manoeuvres": {"m": {"input": "eta", "shape": "pulse"}},
            "matrix": [
                {
                    "aircraft": ["A4", "c172p"],
                    "conditions": "c",
                    "manoeuvres": "m",
                    "amplitudes": ["1deg"],
                }
            ],
        }
    )


def test_manifest_records_versions_and_aircraft_hashes():
    man = manifest_mod.build_manifest(_campaign())
    assert man["linval"] == linval.__version__
    assert man["jsbsim"] == metadata.version("jsbsim")
    assert set(man["aircraft"]) == {"A4", "c172p"}
    for info in man["aircraft"].values():
        assert info["files"] >= 1 and len(info["sha256"]) == 64
    assert man["campaign"]["cases"] == 2
    json.dumps(man)  # plain JSON


def test_manifest_conflicts_name_what_changed():
    old = manifest_mod.build_manifest(_campaign())
    new = json.loads(json.dumps(old))
    assert manifest_mod.manifest_conflicts(old, new) == []
    new["aircraft"]["A4"]["sha256"] = "0" * 64
    new["jsbsim"] = "9.9.9"
    found = manifest_mod.manifest_conflicts(old, new)
    assert any("jsbsim" in f for f in found) and any("aircraft A4" in f for f in found)


def test_clear_refuses_a_directory_that_is_not_a_store(tmp_path):
    (tmp_path / "thesis.tex").write_text("precious")
    with pytest.raises(LinvalError, match="not a linval results directory"):
        ResultStore(tmp_path).clear()
    assert (tmp_path / "thesis.tex").exists()


def test_prepare_removes_temporaries_of_a_killed_run(tmp_path):
    s = ResultStore(tmp_path)
    s.prepare()
    leftover = s.cases_dir / ".abc.json.x1.tmp"
    leftover.write_text("{")
    s.prepare()
    assert not leftover.exists()
    assert s.done_ids() == set()


def test_compaction_in_row_groups_gives_the_same_table(tmp_path, monkeypatch):
    """Types are fixed over all records first, so a column empty in the first row group and
    numeric later is float64 in every group, and chunking does not change the content."""
    import pandas as pd
    import pyarrow.parquet as pq

    s = ResultStore(tmp_path)
    s.prepare()
    camp = _campaign()
    case = dict(camp.cases[0].content)
    ids = []
    for i in range(12):
        cid = f"{i:016x}"
        ids.append(cid)
        summary = {"pass": i % 2 == 0, "n": i}
        if i >= 7:  # appears only in the last row groups
            summary["k_tau"] = 0.5 * i
        s.write_record(
            {
                "case_id": cid,
                "case": case,
                "labels": {},
                "status": "ok",
                "summary": summary,
                "error": None,
                "histories": None,
            }
        )
    monkeypatch.setattr(store_mod, "ROWS_PER_GROUP", 5)
    s.compact(ids)
    chunked = pd.read_parquet(s.summary_path)
    assert pq.ParquetFile(s.summary_path).num_row_groups == 3
    monkeypatch.setattr(store_mod, "ROWS_PER_GROUP", 1000)  # kept in memory, written at once
    recs: list = []
    s.compact(ids, records=recs)
    assert [r["case_id"] for r in recs] == sorted(ids)  # the checked records, for the counts
    whole = pd.read_parquet(s.summary_path)
    pd.testing.assert_frame_equal(chunked, whole)
    assert whole["k_tau"].dtype == np.float64 and whole["k_tau"].isna().sum() == 7
    assert whole["n"].tolist() == list(range(12)) and whole["pass"].dtype == bool


def _record(cid, payload=None):
    rec = {"case_id": cid, "status": "ok", "case": {"a": 1}, "summary": {"x": np.float64(2.5)}}
    if payload is not None:
        rec["histories_payload"] = payload
    return rec


def _payload():
    t = np.linspace(0.0, 1.0, 5)
    return hist_mod.histories_payload(
        Response(t, np.vstack([t, t * t]), ("a", "b"), ("rad", "rad"), "case")
    )


@pytest.mark.parametrize("syncfs", [True, False], ids=["syncfs", "fsync"])
def test_committer_makes_each_file_durable_before_it_appears_histories_first(
    tmp_path, monkeypatch, syncfs
):
    import os
    import stat

    store = ResultStore(tmp_path / "out")
    store.prepare()
    events = []
    real_fsync, real_replace, real_syncfs = os.fsync, os.replace, store_mod._syncfs

    def fsync(fd):
        if not stat.S_ISDIR(os.fstat(fd).st_mode):
            events.append(("fsync", os.readlink(f"/proc/self/fd/{fd}")))
        real_fsync(fd)

    def replace(a, b):
        events.append(("replace", str(a), str(b)))
        real_replace(a, b)

    def fake_syncfs(path):
        if not syncfs:  # a system without syncfs: each file is fsynced
            return False
        events.append(("syncfs", None))
        return real_syncfs(path)

    monkeypatch.setattr(os, "fsync", fsync)
    monkeypatch.setattr(os, "replace", replace)
    monkeypatch.setattr(store_mod, "_syncfs", fake_syncfs)
    with store.committer() as c:
        for k in range(3):
            c.put(_record(f"c{k}", _payload()))
        c.put(_record("c3"))
    moves = [e for e in events if e[0] == "replace"]
    # every case's files moved into place, its histories before its record, cases in order
    assert [Path(b).relative_to(tmp_path / "out").as_posix() for _, _, b in moves] == [
        "histories/c0.parquet",
        "cases/c0.json",
        "histories/c1.parquet",
        "cases/c1.json",
        "histories/c2.parquet",
        "cases/c2.json",
        "cases/c3.json",
    ]
    # and none before its bytes were on the disk: its own fsync or a syncfs after its write
    for k, e in enumerate(events):
        if e[0] == "replace":
            before = events[:k]
            assert ("fsync", e[1]) in before or ("syncfs", None) in before, e
    assert syncfs == any(e[0] == "syncfs" for e in events)
    rec = store.read_record("c1")  # checksum verified
    assert rec["summary"]["x"] == 2.5 and store.check_histories(rec) is None
    assert_array_equal(
        read_histories(tmp_path / "out" / rec["histories"]).values[1], np.linspace(0.0, 1.0, 5) ** 2
    )
    leftovers = [
        p.name
        for d in (store.cases_dir, store.histories_dir)
        for p in d.iterdir()
        if p.name.endswith(".tmp")
    ]
    assert leftovers == []


def test_committer_stores_what_was_put_when_the_run_is_interrupted(tmp_path):
    store = ResultStore(tmp_path / "out")
    store.prepare()
    with pytest.raises(KeyboardInterrupt), store.committer() as c:
        for k in range(20):
            c.put(_record(f"c{k:02d}", _payload()))
        raise KeyboardInterrupt  # the results already in hand are not lost
    assert store.done_ids() == {f"c{k:02d}" for k in range(20)}
    assert store.verify() == []


@pytest.mark.parametrize("where", ["syncfs", "fsync"])
def test_committer_raises_a_failure_to_commit_and_leaves_no_temporary(tmp_path, monkeypatch, where):
    import os

    store = ResultStore(tmp_path / "out")
    store.prepare()

    def full(fd):
        raise OSError(28, "No space left on device")

    if where == "fsync":
        monkeypatch.setattr(store_mod, "_syncfs", lambda path: False)
        monkeypatch.setattr(os, "fsync", full)
    else:
        monkeypatch.setattr(store_mod, "_syncfs", full)
    with pytest.raises(OSError, match="No space left"), store.committer() as c:
        c.put(_record("c1", _payload()))
        c.put(_record("c2"))
    assert store.done_ids() == set()
    assert [p for d in (store.cases_dir, store.histories_dir) for p in d.iterdir()] == []


def test_a_worker_staged_histories_file_is_committed_by_the_parent(tmp_path):
    from linval.campaign.worker import execute_case

    store = ResultStore(tmp_path / "out")
    store.prepare()
    rec = execute_case(
        "c1", {"kind": "x"}, "test_campaign_store:_histories_runner", str(store.histories_dir)
    )
    assert rec["status"] == "ok", rec["error"]
    tmp = store.histories_dir / rec["histories_tmp"]
    assert tmp.is_file() and not store.histories_path("c1").exists()  # staged, not in place
    store.write_record({**rec, "case": {"kind": "x"}})
    assert not tmp.exists() and store.check_histories(store.read_record("c1")) is None
    assert "histories_tmp" not in store.read_record("c1")


def test_a_runners_summary_keeps_plain_values_converts_numpy_scalars_refuses_the_rest():
    from linval.campaign.worker import execute_case

    rec = execute_case("c1", {"summary": "numpy"}, "test_campaign_store:_summary_runner")
    assert rec["status"] == "ok", rec["error"]
    got = rec["summary"]
    assert got == {
        "x": 2.5,
        "n": 3,
        "ok": True,
        "s": "a",
        "none": None,
        "f64": 0.25,
        "i64": 7,
        "b": False,
    }
    assert [type(got[k]) for k in ("f64", "i64", "b")] == [float, int, bool]
    rec = execute_case("c2", {"summary": "list"}, "test_campaign_store:_summary_runner")
    assert rec["status"] == "failed"
    assert "runner summary 'peaks' is not a scalar (list)" in rec["error"]


def _summary_runner(case, cache):
    summary = {
        "x": 2.5,
        "n": 3,
        "ok": True,
        "s": "a",
        "none": None,
        "f64": np.float64(0.25),
        "i64": np.int64(7),
        "b": np.bool_(False),
    }
    if case["summary"] == "list":
        summary["peaks"] = [1.0, 2.0]
    return {"status": "ok", "summary": summary, "error": None, "histories": None}


def _histories_runner(case, cache):
    t = np.linspace(0.0, 1.0, 5)
    return {
        "status": "ok",
        "summary": {},
        "error": None,
        "histories": Response(t, np.vstack([t]), ("a",), ("rad",), "case"),
    }


def test_a_record_kept_for_the_compaction_is_the_text_it_wrote_read_back(tmp_path):
    """What a run keeps of each record it stores (for its compaction) equals, keys in order
    included, what reading the record file back gives: NaN, infinities, -0.0, the last digit
    of a float, numpy scalars, tuples and non-string keys as the file holds them."""
    store = ResultStore(tmp_path / "out")
    store.prepare()
    rec = {
        "case_id": "c1",
        "status": "ok",
        "error": None,
        "histories": None,
        "elapsed_s": 0.1 + 0.2,
        "cpu_s": np.float64(1 / 3),
        "worker": "h:1",
        "case": {"z": 1, "a": (1.5, -0.0), 3: "three"},
        "summary": {
            "q.peak_error": float("nan"),
            "u.tic": float("inf"),
            "b": np.bool_(1),
            "n": np.int64(7),
            "a.fit": -1e-300,
            "worst": "q",
            "m": 2.2250738585e-308,
        },
    }
    kept: dict = {}
    for t, final in store.stage_record(rec, kept):
        os.replace(t, final)
    text = store.record_path("c1").read_text()
    back = json.loads(text)
    got = kept["c1"]
    assert list(got) == list(back) and list(got["summary"]) == list(back["summary"])
    assert list(got["case"]) == list(back["case"])
    assert json.dumps(got) == json.dumps(back)  # every value, NaN and -0.0 included
    assert [type(got["summary"][k]) for k in ("b", "n")] == [bool, int]
    assert json.dumps(store.read_record("c1")) == json.dumps(got)  # read_record's view too
    assert store_mod.record_checksum(got, parsed=True) == got["checksum"]
