"""Running campaigns: local pool, Dask, resume, isolation of failures and crashes, kill -9.

These use the fake runners of ``test_campaign_fakes`` (python-control models, no JSBSim), so
they test the batch machinery itself; ``test_campaign_e2e.py`` runs the real runner.
"""

from __future__ import annotations

import io
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose
from test_campaign_fakes import campaign_file

from linval import cli
from linval.campaign import ResultStore, load_campaign, read_histories, run_campaign
from linval.campaign.local import STEAL_MIN
from linval.campaign.progress import Progress
from linval.errors import LinvalError

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent


@pytest.fixture(scope="module", autouse=True)
def fakes_on_pythonpath():
    """Let every process see ``tests/``: the kill -9 subprocess, and the fork server (which on
    Python 3.11 ignores the parent's ``sys.path`` when it preloads the runner's module, so
    that without this every restarted worker would import python-control again)."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(
            "PYTHONPATH",
            os.pathsep.join(p for p in (str(TESTS), os.environ.get("PYTHONPATH")) if p),
        )
        yield


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """One clean run of the fake campaign on the local pool (2 workers)."""
    tmp = tmp_path_factory.mktemp("ref")
    camp = load_campaign(campaign_file(tmp))
    result = run_campaign(camp, tmp / "out", workers=2, progress=False, allow_runner=True)
    return camp, result


def test_local_pool_stores_one_row_per_case(reference):
    camp, result = reference
    assert (result.total, result.ran, result.skipped) == (12, 12, 0)
    assert result.counts == {"ok": 12}
    df = pd.read_parquet(result.summary_path)
    assert list(df.columns[:2]) == ["case_id", "kind"]
    assert sorted(df["case_id"]) == sorted(camp.ids) == list(df["case_id"])  # sorted, unique
    assert set(df["status"]) == {"ok"} and df["error"].isna().all()
    for col in (
        "aircraft",
        "condition.altitude_ft",
        "condition.mach",
        "manoeuvre.input",
        "manoeuvre.amplitude",
        "condition_name",
        "q.peak_error",
        "pass",
    ):
        assert col in df.columns
    assert df["pass"].dtype == bool


def test_summary_metrics_agree_with_the_stored_histories(reference):
    """The peak error in the table is recomputed independently from each histories file."""
    _camp, result = reference
    df = pd.read_parquet(result.summary_path)
    for _, row in df.iterrows():
        h = read_histories(result.out_dir / row["histories"])
        assert h.unit("nonlinear.q") == "rad/s"
        peak = np.max(np.abs(h["nonlinear.q"] - h["linear.q"]))
        assert_allclose(row["q.peak_error"], peak, rtol=1e-12)
        inp = "input." + row["manoeuvre.input"]
        assert_allclose(np.max(np.abs(h[inp])), row["manoeuvre.amplitude"], rtol=1e-12)


def test_results_directory_holds_spec_and_manifest(reference):
    camp, result = reference
    out = result.out_dir
    assert (out / "campaign.toml").read_text() == camp.text
    man = json.loads((out / "manifest.json").read_text())
    assert man["campaign"]["cases"] == 12 and set(man["aircraft"]) == {"A4", "c172p"}
    assert sorted(p.stem for p in (out / "histories").iterdir()) == sorted(camp.ids)


def test_rerun_refuses_resume_skips_force_restarts_bit_identical(reference, tmp_path):
    camp, result = reference
    out = tmp_path / "out"
    run_campaign(camp, out, workers=1, progress=False, allow_runner=True)
    first = (out / "summary.parquet").read_bytes()
    # one worker or two: the same bytes
    assert first == result.summary_path.read_bytes()
    with pytest.raises(LinvalError, match="--resume"):
        run_campaign(camp, out, workers=1, progress=False, allow_runner=True)
    again = run_campaign(camp, out, workers=1, resume=True, progress=False, allow_runner=True)
    assert (again.ran, again.skipped) == (0, 12)
    assert (out / "summary.parquet").read_bytes() == first
    forced = run_campaign(camp, out, workers=2, force=True, progress=False, allow_runner=True)
    assert forced.ran == 12
    assert (out / "summary.parquet").read_bytes() == first


def test_a_runs_summary_is_what_compacting_its_stored_records_writes(reference, tmp_path):
    # A run compacts from the records it holds (those it checked when it started and those
    # it stored), not from the files: the same bytes as compacting what is on the disk. A
    # resumed run, with two cases lost, holds ten old records and two new ones.
    camp, result = reference
    out = tmp_path / "out"
    shutil.copytree(result.out_dir, out)
    for cid in sorted(camp.ids)[3:5]:
        (out / "cases" / f"{cid}.json").unlink()
    again = run_campaign(camp, out, workers=1, resume=True, progress=False, allow_runner=True)
    assert (again.ran, again.skipped) == (2, 10)
    names = ("summary.parquet", "timing.parquet")
    by_run = {n: (out / n).read_bytes() for n in names}
    assert by_run["summary.parquet"] == result.summary_path.read_bytes()
    ResultStore(out).compact(camp.ids)
    assert {n: (out / n).read_bytes() for n in names} == by_run


def test_resume_refuses_results_from_other_aircraft_files(reference, tmp_path):
    camp, _ = reference
    out = tmp_path / "out"
    run_campaign(camp, out, workers=1, progress=False, allow_runner=True)
    man = json.loads((out / "manifest.json").read_text())
    man["aircraft"]["A4"]["sha256"] = "f" * 64  # as if A4's files had changed since
    (out / "manifest.json").write_text(json.dumps(man))
    with pytest.raises(LinvalError, match="aircraft A4 files changed"):
        run_campaign(camp, out, workers=1, resume=True, progress=False, allow_runner=True)


def test_two_runs_cannot_share_a_directory(reference, tmp_path):
    camp, _ = reference
    out = tmp_path / "out"
    with ResultStore(out).lock():  # as if another linval run held it
        with pytest.raises(LinvalError, match="in use by another linval run"):
            run_campaign(camp, out, workers=1, progress=False, allow_runner=True)
    assert not ResultStore(out).has_results()
    # released
    assert run_campaign(camp, out, workers=1, progress=False, allow_runner=True).ran == 12


@pytest.mark.parametrize("workers", [1, 2])
def test_failures_and_crashes_are_recorded_and_do_not_stop_the_rest(tmp_path, workers):
    # on one worker the case sent behind a crashing one is always waiting in its pipe: it
    # goes back to the queue and runs on the new worker (it is not blamed for the crash)
    camp = load_campaign(
        campaign_file(
            tmp_path, "crashy", aircraft=("A4",), throttle=("2%", "3%", "4%", "6%", "7%", "8%")
        )
    )
    result = run_campaign(
        camp, tmp_path / "out", workers=workers, progress=False, allow_runner=True
    )
    df = pd.read_parquet(result.summary_path).set_index("case_id")
    assert len(df) == result.total == 2 * (2 + 6)
    amp = df["manoeuvre.amplitude"].round(6)
    thr = df["manoeuvre.input"] == "epsilon"
    by = {a: df[thr & (amp == a)] for a in (0.02, 0.03, 0.04, 0.06, 0.07, 0.08)}
    assert (df.loc[~thr, "status"] == "ok").all() and (by[0.02]["status"] == "ok").all()
    assert (by[0.03]["status"] == "failed").all()
    assert by[0.03]["error"].str.contains("exited with status 3").all()
    assert by[0.04]["error"].str.startswith("TrimError: cannot trim").all()
    assert by[0.06]["error"].str.contains("ZeroDivisionError").all()
    assert (by[0.07]["status"] == "out-of-envelope").all()
    assert by[0.07]["error"].str.contains("stall at t = 4.25 s").all()
    assert (by[0.08]["error"] == "diverged").all() and by[0.08]["histories"].isna().all()
    assert result.crashes == 2  # one per condition: exactly the 3 % cases
    # a rerun gives the same table, crashes included
    again = run_campaign(camp, tmp_path / "again", workers=2, progress=False, allow_runner=True)
    assert again.summary_path.read_bytes() == result.summary_path.read_bytes()
    assert pd.read_parquet(result.summary_path)["case_id"].is_unique


def test_workers_keep_their_cache_and_get_cases_they_are_warm_for(tmp_path):
    # 4 (aircraft, condition) groups of 3 cases on 2 workers. A first-come pool would have both
    # workers prepare nearly every group (~8); affinity prepares each group once (groups of
    # fewer than STEAL_MIN pending cases are not shared at the end).
    camp = load_campaign(campaign_file(tmp_path, "counting"))
    result = run_campaign(camp, tmp_path / "out", workers=2, progress=False, allow_runner=True)
    df = pd.read_parquet(result.summary_path)
    assert len(df) == 12 and df["pid"].nunique() <= 2
    total_builds = df.groupby("pid")["builds"].max().sum()
    assert STEAL_MIN > 3
    assert total_builds == 4


def test_dask_local_cluster_gives_the_same_summary(reference, tmp_path):
    pytest.importorskip("distributed")
    camp, result = reference
    out = tmp_path / "dask"
    dres = run_campaign(
        camp,
        out,
        scheduler="local",
        workers=1,
        progress=False,
        allow_runner=True,
        dask_kwargs={"processes": False, "threads_per_worker": 2},
    )
    assert dres.counts == {"ok": 12}
    assert (out / "summary.parquet").read_bytes() == result.summary_path.read_bytes()
    cid = camp.ids[0]
    a = read_histories(out / "histories" / f"{cid}.parquet")
    b = read_histories(result.out_dir / "histories" / f"{cid}.parquet")
    assert np.array_equal(a.values, b.values) and a.names == b.names


def test_kill_minus_9_then_resume_has_every_case_exactly_once(reference, tmp_path):
    """SIGKILL the whole run (parent and workers) part-way, resume, compare with a clean run."""
    camp_ref, result = reference
    path = campaign_file(tmp_path, "slow")
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "linval.cli",
            "run",
            "--allow-runner",
            str(path),
            "--out",
            str(out),
            "--workers",
            "2",
            "--quiet",
        ],
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        done = len(list((out / "cases").glob("*.json"))) if (out / "cases").is_dir() else 0
        if done >= 3 or proc.poll() is not None:
            break
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, proc.stderr.read().decode()
    proc.stderr.close()
    store = ResultStore(out)
    partial = store.done_ids()
    assert 3 <= len(partial) < 12, "the kill must land mid-run"
    assert not store.summary_path.exists()
    for rec in store.iter_records():  # every record on disk is complete and readable
        assert rec["status"] == "ok"

    camp = load_campaign(path)
    res = run_campaign(camp, out, workers=2, resume=True, progress=False, allow_runner=True)
    assert res.skipped == len(partial) and res.ran == 12 - len(partial)
    df = pd.read_parquet(res.summary_path)
    assert sorted(df["case_id"]) == sorted(camp.ids) and df["case_id"].is_unique
    assert not [p for p in out.rglob("*.tmp")]
    # 'slow' only sleeps before computing what 'run_case' does: same numbers as the clean run
    ref = pd.read_parquet(result.summary_path)
    pd.testing.assert_frame_equal(df, ref)
    assert camp.ids == camp_ref.ids


def test_cli_run_and_status(tmp_path, capsys):
    path = campaign_file(tmp_path, "crashy", throttle=("2%", "4%"), elevator=("1deg",))
    out = tmp_path / "out"
    code = cli.main(
        ["run", "--allow-runner", str(path), "--out", str(out), "--workers", "2", "--quiet"]
    )
    printed = capsys.readouterr().out
    assert code == 1  # some cases failed
    assert "12 cases (4 failed, 8 ok); ran 12, skipped 0" in printed
    assert cli.main(["run", "--allow-runner", str(path), "--out", str(out)]) == 2
    assert "--resume" in capsys.readouterr().err
    assert (
        cli.main(
            [
                "run",
                "--allow-runner",
                str(path),
                "--out",
                str(out),
                "--resume",
                "--retry-failed",
                "--quiet",
            ]
        )
        == 1
    )
    assert "ran 4, skipped 8 already done" in capsys.readouterr().out  # the 4 TrimErrors again
    assert cli.main(["status", str(out)]) == 0
    status = capsys.readouterr().out
    counts = dict(re.findall(r"^  (ok|failed|out-of-envelope|not run)\s+(\d+)$", status, re.M))
    assert counts == {"ok": "8", "failed": "4", "out-of-envelope": "0", "not run": "0"}
    assert status.count("TrimError: cannot trim") == 4


def test_cli_default_out_dir_is_reports_name(tmp_path, monkeypatch, capsys):
    path = campaign_file(tmp_path, name="dflt", throttle=("2%",), elevator=("1deg",))
    monkeypatch.chdir(tmp_path)
    assert cli.main(["run", "--allow-runner", str(path), "--workers", "1", "--quiet"]) == 0
    assert (tmp_path / "reports" / "dflt" / "summary.parquet").is_file()


def test_bad_campaign_fails_before_anything_runs(tmp_path, capsys):
    path = campaign_file(tmp_path)
    path.write_text(path.read_text().replace("altitude_ft = 5000", "altitude_ft = -5"))
    out = tmp_path / "out"
    assert cli.main(["run", "--allow-runner", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "conditions.low.altitude_ft" in err and str(path) in err
    assert not out.exists()


def test_unimportable_runner_fails_before_anything_runs(tmp_path, capsys):
    path = campaign_file(tmp_path, "run_cas")
    out = tmp_path / "out"
    assert cli.main(["run", "--allow-runner", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "campaign.runner" in err and "did you mean 'run_case'" in err and str(path) in err
    assert not out.exists()


def test_scheduler_without_dask_says_how_to_get_it(reference, tmp_path, monkeypatch):
    camp, _ = reference
    monkeypatch.setitem(sys.modules, "distributed", None)  # as if not installed
    with pytest.raises(LinvalError, match=r"pip install 'linval\[dask\]'"):
        run_campaign(camp, tmp_path / "out", scheduler="local", progress=False, allow_runner=True)
    assert not (tmp_path / "out").exists()  # refused before touching the directory


class _Tty(io.StringIO):
    def isatty(self):
        return True


def test_progress_lines_off_a_terminal_and_a_bar_on_one():
    s = io.StringIO()
    p = Progress(4, already=1, stream=s, interval=0.0)
    p.update("a", "ok")
    p.update("b", "failed", "TrimError: no")
    p.update("c", "out-of-envelope")
    p.close()
    text = s.getvalue()
    assert "4 cases, 1 already done, 3 to run" in text
    assert "failed b: TrimError: no" in text
    assert "4/4 done (1 failed, 0 remaining)" in text and "ETA" in text
    t = _Tty()
    bar = Progress(3, stream=t)
    bar.update("a", "failed", "x")
    bar.close()
    assert "failed=1 remaining=2" in t.getvalue() and "1/3" in t.getvalue()


def test_a_worker_gets_its_next_case_before_the_parent_has_stored_the_last(tmp_path):
    # The parent stores each record (and fsyncs it) after handing the worker its next case:
    # with a store that takes 0.3 s a record, every case after the first starts before the
    # parent is done with the one before it (before: only after, so the worker waited).
    camp = load_campaign(campaign_file(tmp_path, "stamped", aircraft=("A4",)))
    done_at: dict[str, float] = {}
    real = ResultStore.stage_record

    def slow_stage(self, record, stored=None):
        time.sleep(0.3)
        out = real(self, record, stored)
        done_at[record["case_id"]] = time.time()
        return out

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(ResultStore, "stage_record", slow_stage)
        res = run_campaign(camp, tmp_path / "out", workers=1, progress=False, allow_runner=True)
    df = pd.read_parquet(res.summary_path).sort_values("started")
    assert len(df) == 6 and df["pid"].nunique() == 1
    ids, started = list(df["case_id"]), list(df["started"])
    for prev, nxt in zip(ids, started[1:], strict=False):
        assert nxt < done_at[prev], (prev, nxt - done_at[prev])
