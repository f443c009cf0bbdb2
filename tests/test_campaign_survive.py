"""Campaigns that survive: hung cases, killed workers, damaged stores, hostile campaign files,
lost Dask schedulers; and failures that are visible (verdicts in run, status and the report).

Each test reproduces a problem found by trying linval as a new user would (issue 18) and
checks the fix. The fake runners of ``test_campaign_fakes`` are used (no JSBSim) except where
the problem is JSBSim's own (a malformed aircraft XML).
"""

from __future__ import annotations

import json
import os
import re
import signal
import socket
import stat
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pandas as pd
import pytest
from test_campaign_fakes import campaign_file

from linval import cli
from linval.campaign import ResultStore, load_campaign, run_campaign
from linval.campaign import dask as dask_mod
from linval.campaign import run as ex_mod
from linval.campaign import store as store_mod
from linval.campaign.dask import DaskExecutor
from linval.campaign.run import default_timeout
from linval.campaign.verdict import case_verdict, count_verdicts
from linval.campaign.worker import InfrastructureError
from linval.errors import ConfigError, LinvalError

TESTS = Path(__file__).resolve().parent


@pytest.fixture(scope="module", autouse=True)
def fakes_on_pythonpath():
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(
            "PYTHONPATH",
            os.pathsep.join(p for p in (str(TESTS), os.environ.get("PYTHONPATH")) if p),
        )
        yield


def run(camp, out, **kw):
    kw.setdefault("workers", 2)
    kw.setdefault("progress", False)
    kw.setdefault("allow_runner", True)
    return run_campaign(camp, out, **kw)


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    """A clean run of the 12-case fake campaign (the reference of the damage tests)."""
    tmp = tmp_path_factory.mktemp("clean")
    camp = load_campaign(campaign_file(tmp))
    return camp, run(camp, tmp / "out")


# -- per-case timeout --------------------------------------------------------------------------
def test_a_stuck_case_is_stopped_recorded_as_timeout_and_the_rest_run(tmp_path):
    # before: no time limit, the 5 % case blocked the campaign forever
    camp = load_campaign(
        campaign_file(
            tmp_path, "hang", throttle=("2%", "5%"), aircraft=("A4",), extra="timeout_s = 5"
        )
    )
    t0 = time.monotonic()
    res = run(camp, tmp_path / "out")
    elapsed = time.monotonic() - t0
    assert res.counts == {"ok": 6, "timeout": 2}
    assert elapsed < 30
    df = pd.read_parquet(res.summary_path)
    hung = df[df["status"] == "timeout"]
    assert (hung["manoeuvre.amplitude"].round(6) == 0.05).all()
    assert hung["error"].str.contains(r"limit 5 s").all()
    # a timeout is a result: a plain --resume skips it, --retry-failed runs it again
    again = run(camp, tmp_path / "out", resume=True, case_timeout=1.0)
    assert again.ran == 0
    retried = run(camp, tmp_path / "out", resume=True, retry_failed=True, case_timeout=1.0)
    assert retried.ran == 2 and retried.counts == {"ok": 6, "timeout": 2}
    assert (
        pd.read_parquet(retried.summary_path)["error"].str.contains(r"limit 1 s").sum() == 2
    )  # --case-timeout overrides campaign.timeout_s


def test_default_timeout_is_generous_and_follows_the_flight():
    case = {"duration": 20.0, "sweep": None}
    assert default_timeout(case) == 400.0  # 20 s per simulated second
    assert default_timeout({"duration": 1.0}) == 60.0  # at least a minute
    sweep = {
        "duration": 10.0,
        "sweep": {"amplitudes": {"min": 0.01, "max": 0.1, "n": 8}, "both_signs": True},
    }
    assert default_timeout(sweep) == 20.0 * 10.0 * 16  # 16 flights


def test_case_timeout_must_be_positive(tmp_path, capsys):
    path = campaign_file(tmp_path)
    for bad in ("0", "-1", "nan", "inf"):
        assert (
            cli.main(
                [
                    "run",
                    "--allow-runner",
                    str(path),
                    "--out",
                    str(tmp_path / "o"),
                    "--case-timeout",
                    bad,
                ]
            )
            == 2
        )
        assert "--case-timeout must be a positive" in capsys.readouterr().err
    with pytest.raises(ConfigError, match=r"campaign\.timeout_s"):
        load_campaign(campaign_file(tmp_path, extra="timeout_s = 0"))
    assert not (tmp_path / "o").exists()


# -- infrastructure failures are not results ----------------------------------------------------
def test_a_sigkilled_worker_is_interrupted_and_a_plain_resume_runs_it(tmp_path):
    from test_campaign_fakes import sigkill_mark

    camp = load_campaign(
        campaign_file(tmp_path, "sigkill_once", throttle=("2%", "9%"), aircraft=("A4",))
    )
    marks = [sigkill_mark(dict(c.content)) for c in camp.cases]
    for m in marks:
        Path(m).unlink(missing_ok=True)
    res = run(camp, tmp_path / "out")
    assert res.counts == {"ok": 6, "interrupted": 2}  # the 9 % case of each condition
    assert res.verdicts["not completed"] == 2
    df = pd.read_parquet(res.summary_path)
    assert df.loc[df.status == "interrupted", "error"].str.contains("SIGKILL").all()
    again = run(camp, tmp_path / "out", resume=True)  # no --retry-failed needed
    assert again.ran == 2 and again.counts == {"ok": 8}
    for m in marks:
        Path(m).unlink(missing_ok=True)


# -- a store that checks itself ------------------------------------------------------------------
def _damage(out: Path, ids: list[str]) -> dict[str, Path]:
    """Truncate one record, empty another to {}, edit a third, truncate a histories file."""
    rec = {
        k: out / "cases" / f"{i}.json"
        for k, i in zip(("cut", "empty", "edited"), ids[:3], strict=True)
    }
    rec["cut"].write_bytes(rec["cut"].read_bytes()[:40])
    rec["empty"].write_text("{}")
    data = json.loads(rec["edited"].read_text())
    data["summary"]["q.peak_error"] = 0.0  # a result changed by hand: the checksum says so
    rec["edited"].write_text(json.dumps(data))
    hist = out / "histories" / f"{ids[3]}.parquet"
    hist.write_bytes(hist.read_bytes()[:-100])
    rec["hist"] = hist
    return rec


def test_damaged_records_and_histories_are_named_and_resume_runs_them_again(
    clean, tmp_path, capsys
):
    camp, ref = clean
    out = tmp_path / "out"
    run(camp, out)
    ids = sorted(camp.ids)
    files = _damage(out, ids[:4])
    # status: no traceback, the damaged files named; --verify exits 1
    assert cli.main(["status", str(out)]) == 0
    text = capsys.readouterr().out
    for key in ("cut", "empty", "edited"):
        assert str(files[key]) in text
    assert "not readable JSON" in text and "incomplete record" in text
    assert "checksum mismatch" in text
    assert cli.main(["status", str(out), "--verify"]) == 1
    text = capsys.readouterr().out
    assert str(files["hist"]) in text and "damaged files (4;" in text
    # --resume: the four cases again, said how many; then the same bytes as a clean run
    res = run(camp, out, resume=True)
    assert (res.ran, res.damaged) == (4, 4)
    assert any("4 damaged case(s) will run again" in n for n in res.notes)
    assert (out / "summary.parquet").read_bytes() == ref.summary_path.read_bytes()
    assert cli.main(["status", str(out), "--verify"]) == 0
    assert "matches its checksum" in capsys.readouterr().out


def test_damaged_manifest_and_summary_do_not_traceback(clean, tmp_path, capsys):
    camp, _ = clean
    out = tmp_path / "out"
    run(camp, out)
    man = out / "manifest.json"
    man.write_bytes(man.read_bytes()[:30])
    summ = out / "summary.parquet"
    summ.write_bytes(summ.read_bytes()[:200])
    assert cli.main(["status", str(out), "--verify"]) == 1
    text = capsys.readouterr().out
    assert f"{man}: not readable JSON" in text and f"{summ}: not a readable Parquet" in text
    assert "ok                   12" in text  # read from cases/
    assert cli.main(["status", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["counts"]["ok"] == 12 and {d["path"] for d in data["damaged"]} == {str(man)}
    # a resume cannot check which versions produced the results: one line, exit 2
    assert (
        cli.main(
            ["run", "--allow-runner", str(campaign_file(tmp_path)), "--out", str(out), "--resume"]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "manifest.json" in err and "--force" in err


def test_report_reads_only_the_cases_the_summary_lists(clean, tmp_path):
    """Before: report read every record in cases/ (22 after resuming another campaign)."""
    from linval.report.pdf import load_store

    camp, _ = clean
    out = tmp_path / "out"
    run(camp, out)
    other = load_campaign(
        campaign_file(
            tmp_path, name="other", aircraft=("A4",), elevator=("1deg",), throttle=("3%",)
        )
    )
    res = run(other, out, resume=True)
    assert res.total == 4 and len(list((out / "cases").glob("*.json"))) == 12 + 2
    _store, rows, records, _man = load_store(out)
    assert sorted(r["case_id"] for r in rows) == sorted(other.ids)
    assert set(records) == set(other.ids)


def test_report_on_a_damaged_store_names_the_files_and_does_not_traceback(clean, tmp_path):
    from linval.report.pdf import load_store

    camp, _ = clean
    out = tmp_path / "out"
    run(camp, out)
    ids = sorted(camp.ids)
    summ = out / "summary.parquet"
    summ.write_bytes(summ.read_bytes()[:100])  # before: ArrowInvalid
    (out / "cases" / f"{ids[0]}.json").write_text("{")
    _store, rows, _records, _man, notes = load_store(out, with_notes=True)
    assert len(rows) == 11
    assert any(str(summ) in n for n in notes)
    assert any(f"{ids[0]}.json" in n for n in notes)


def test_a_killed_resume_leaves_no_stale_summary(clean, tmp_path):
    out = tmp_path / "out"
    run(load_campaign(campaign_file(tmp_path, "slow")), out)
    bigger = campaign_file(tmp_path, "slow", elevator=("0.5deg", "1deg", "1.5deg"), name="bigger")
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "linval.cli",
            "run",
            "--allow-runner",
            str(bigger),
            "--out",
            str(out),
            "--workers",
            "1",
            "--resume",
            "--quiet",
        ],
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and len(list((out / "cases").glob("*.json"))) < 14:
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (out / "summary.parquet").exists()  # before: the 12-case summary stayed
    store = ResultStore(out)
    assert 14 <= len(store.done_ids()) < 16


# -- files -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("mask", [0o022, 0o077, 0o002])
def test_files_follow_the_umask(tmp_path, mask):
    old = os.umask(mask)
    try:
        camp = load_campaign(campaign_file(tmp_path, aircraft=("A4",), elevator=("1deg",)))
        res = run(camp, tmp_path / "out", workers=1)
    finally:
        os.umask(old)
    files = [
        res.summary_path,
        res.out_dir / "manifest.json",
        *(res.out_dir / "cases").iterdir(),
        *(res.out_dir / "histories").iterdir(),
    ]
    modes = {stat.S_IMODE(p.stat().st_mode) for p in files}
    assert modes == {0o666 & ~mask}  # before: 0600 whatever the umask


def test_atomic_writes_fsync_the_file_before_the_rename_and_the_directory_after(
    tmp_path, monkeypatch
):
    calls = []
    real_fsync, real_replace = os.fsync, os.replace

    def fsync(fd):
        calls.append(("fsync", stat.S_ISDIR(os.fstat(fd).st_mode)))
        real_fsync(fd)

    def replace(a, b):
        calls.append(("replace", None))
        real_replace(a, b)

    monkeypatch.setattr(os, "fsync", fsync)
    monkeypatch.setattr(os, "replace", replace)
    store_mod.atomic_write_bytes(tmp_path / "x.json", b"{}")
    assert calls == [("fsync", False), ("replace", None), ("fsync", True)]


def test_lock_is_removed_on_a_clean_exit_and_a_dead_runs_lock_is_taken_over(tmp_path):
    camp = load_campaign(campaign_file(tmp_path, aircraft=("A4",), elevator=("1deg",)))
    out = tmp_path / "out"
    run(camp, out)
    assert not (out / ".lock").exists()  # before: a stale .lock after every run
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    (out / ".lock").write_text(f"pid {dead} on elsewhere\n")  # as a kill -9 leaves it
    res = run(camp, out, force=True)
    assert any(f"pid {dead}" in n and "not running" in n for n in res.notes)
    assert not (out / ".lock").exists()
    with pytest.raises(LinvalError, match="--resume"):  # a refused run leaves no lock either
        run(camp, out)
    assert not (out / ".lock").exists()


# -- hostile campaign files ------------------------------------------------------------------
def test_runner_needs_an_entry_point_or_allow_runner(tmp_path, capsys):
    # before: a file evil.py in the working directory ran, with python -m linval.cli
    (tmp_path / "evil.py").write_text(
        "open('ran', 'w').close()\ndef run(case, cache):\n    return None\n"
    )
    path = campaign_file(tmp_path)
    path.write_text(path.read_text().replace("test_campaign_fakes:run_case", "evil:run"))
    proc = subprocess.run(
        [sys.executable, "-m", "linval.cli", "run", str(path), "--out", "out"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2, proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and "--allow-runner" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "ran").exists() and not (tmp_path / "out").exists()


def test_runner_declared_by_an_installed_distribution_is_accepted(tmp_path, monkeypatch):
    dist = tmp_path / "site" / "fakerunner-1.0.dist-info"
    dist.mkdir(parents=True)
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: fakerunner\nVersion: 1.0\n")
    (dist / "entry_points.txt").write_text(
        "[linval.runners]\nfake = test_campaign_fakes:run_case\n"
    )
    camp = load_campaign(campaign_file(tmp_path, aircraft=("A4",), elevator=("1deg",)))
    with pytest.raises(ConfigError, match="allow-runner"):
        run(camp, tmp_path / "out", allow_runner=False)
    monkeypatch.syspath_prepend(str(tmp_path / "site"))
    assert run(camp, tmp_path / "out", allow_runner=False).counts == {"ok": 4}


@pytest.mark.parametrize(
    "name", ["../A4", "A4/../c172p", "..", "a/b", "a\\b", "/etc", "./A4", "~/A4"]
)
def test_aircraft_names_are_names_not_paths(tmp_path, name):
    path = campaign_file(tmp_path)
    path.write_text(
        path.read_text().replace('aircraft = ["A4", "c172p"]', f"aircraft = [{json.dumps(name)}]")
    )
    with pytest.raises(ConfigError, match="is not an aircraft name"):
        load_campaign(path)


def test_tolerance_files_resolve_from_the_campaign_file_never_absolute(tmp_path, monkeypatch):
    (tmp_path / "tight.toml").write_text('based_on = "part60"\n[channels.q]\npeak_deg = 1.0\n')
    path = campaign_file(tmp_path, tolerances='tolerances = ["tight.toml"]')
    monkeypatch.chdir(tmp_path.parent)  # elsewhere: still found beside the campaign
    camp = load_campaign(path)
    assert {c.labels["tolerance_name"] for c in camp.cases} == {"tight"}
    path.write_text(
        path.read_text().replace('"tight.toml"', json.dumps(str(tmp_path / "tight.toml")))
    )
    with pytest.raises(ConfigError, match="relative to the campaign file"):
        load_campaign(path)


# -- size guard ----------------------------------------------------------------------------------
def test_more_than_10000_cases_is_refused_without_yes(tmp_path, capsys):
    amps = [f"{0.0005 * (i + 1):.4f}deg" for i in range(5001)]
    path = campaign_file(tmp_path, elevator=amps, aircraft=("A4",), throttle=("2%",))
    text = path.read_text().replace('conditions = ["low", "high"]', 'conditions = ["low", "high"]')
    path.write_text(text)
    out = tmp_path / "out"
    assert cli.main(["run", "--allow-runner", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "10004 cases is more than 10000" in err and "--yes" in err
    assert len(err.strip().splitlines()) == 1 and not out.exists()


def test_estimate_is_said_and_too_little_disk_is_refused(tmp_path, monkeypatch, capsys):
    camp = load_campaign(campaign_file(tmp_path))
    res = run(camp, tmp_path / "a", progress=True)
    assert any(
        re.match(
            r"12 cases to run, estimated time unknown \(custom runner\), disk "
            r"about [\d.]+ MB of .* free",
            n,
        )
        for n in res.notes
    )
    est = ex_mod.estimate(camp, (c.content for c in camp.cases), tmp_path, 2)
    assert est.line().startswith(
        "12 cases to run, estimated time unknown (custom runner), disk about 1.51 MB of "
    )  # as docs/campaigns.md shows
    # 10 s at 120 Hz: 1201 samples of 102 bytes and a 3 kB record per case
    assert est.disk_bytes == pytest.approx(12 * (1201 * 102 + 3000))

    class Tiny:
        free = 1000

    monkeypatch.setattr(ex_mod.shutil, "disk_usage", lambda p: Tiny)
    with pytest.raises(LinvalError, match="not enough free disk"):
        run(camp, tmp_path / "b")
    assert not (tmp_path / "b").exists()
    assert run(camp, tmp_path / "b", yes=True).ran == 12


def test_default_runner_estimate_counts_conditions_and_flight_time(tmp_path):
    camp = load_campaign(campaign_file(tmp_path))
    camp = type(camp)(**{**camp.__dict__, "runner": "linval.campaign.cases:run_case"})
    est = ex_mod.estimate(camp, (c.content for c in camp.cases), tmp_path, 2)
    # 4 (aircraft, condition) preparations of 1 s and 12 flights of 10 s at 0.3 s per 20 s
    assert est.seconds == pytest.approx((4 * 1.0 + 12 * 0.15) / 2)


# -- verdicts --------------------------------------------------------------------------------------
def test_verdict_uses_the_new_keys_and_falls_back_to_pass_and_worst_channel():
    new = {
        "status": "ok",
        "summary": {
            "verdict": "fail",
            "pass": False,
            "verdict_reason": "q peak error 2.4 deg/s > 2 deg/s",
        },
    }
    assert case_verdict(new) == ("fail", "q peak error 2.4 deg/s > 2 deg/s")
    old = {
        "status": "ok",
        "summary": {"pass": False, "worst_channel": "tau", "worst_margin": 17.1},
        "labels": {"tolerance_name": "part60"},
    }
    verdict, reason = case_verdict(old)
    assert verdict == "fail" and "tau is outside the part60 tolerance" in reason
    assert "17.1 times" in reason
    assert case_verdict(
        {"status": "ok", "summary": {"verdict": "not judged", "verdict_reason": "no Part 60 row"}}
    ) == ("not judged", "no Part 60 row")
    assert case_verdict({"status": "timeout", "error": "timeout: x"})[0] == "not completed"
    assert case_verdict({"status": "out-of-envelope", "error": "stall"})[0] == "not judged"
    worded = {
        "status": "ok",
        "summary": {
            "verdict": "fail",
            "pass": False,
            "worst_channel": "q",
            "q.pass": False,
            "q.margin": 1.2,
            "q.rule": "part60 2.c.10: pitch rate ±2 deg/s",
            "q.measured": "2.4 deg/s",
            "q.allowed": "2 deg/s",
            "q.reason": None,
        },
    }
    assert case_verdict(worded) == (
        "fail",
        "q (part60 2.c.10: pitch rate ±2 deg/s): measured 2.4 deg/s, allowed 2 deg/s",
    )
    flat_row = {"status": "ok", "pass": True, "worst_channel": "q", "worst_margin": 0.4}
    assert case_verdict(flat_row)[0] == "pass"
    assert count_verdicts([new, old, flat_row], total=5) == {
        "pass": 1,
        "fail": 2,
        "not judged": 0,
        "not completed": 2,
    }


def test_counting_verdicts_gives_each_cases_own_verdict_without_wording_it():
    """count_verdicts takes verdict_of, which skips the reason: the same verdict as
    case_verdict on every branch (new keys, old keys, flat rows, each status)."""
    from linval.campaign.verdict import verdict_of

    cases = [
        {"status": "ok", "summary": {"verdict": "fail", "verdict_reason": "q 2.4 > 2"}},
        {"status": "ok", "summary": {"verdict": "pass"}},
        {"status": "ok", "summary": {"verdict": "not judged"}},
        {"status": "ok", "summary": {"pass": False, "worst_channel": "tau", "worst_margin": 2}},
        {"status": "ok", "summary": {"pass": True}},
        {"status": "ok", "summary": {}},
        {"status": "ok", "pass": True, "worst_channel": "q", "worst_margin": 0.4},
        {"status": "ok", "kind": "sweep", "pass": None},
        {"status": "timeout", "error": "timeout: x"},
        {"status": "failed"},
        {"status": "interrupted"},
        {"status": "out-of-envelope", "error": "stall"},
        {"status": "weird"},
    ]
    want = [case_verdict(c)[0] for c in cases]
    assert (
        [verdict_of(c) for c in cases]
        == want
        == [
            "fail",
            "pass",
            "not judged",
            "fail",
            "pass",
            "not judged",
            "pass",
            "not judged",
            "not completed",
            "not completed",
            "not completed",
            "not judged",
            "not completed",
        ]
    )
    assert count_verdicts(cases, total=15) == {
        "pass": want.count("pass"),
        "fail": want.count("fail"),
        "not judged": want.count("not judged"),
        "not completed": want.count("not completed") + 2,
    }


def _failing_campaign(tmp_path):
    # the fake check passes when q's peak error is under 0.002 rad/s: 1 deg fails, 0.1 deg passes
    return campaign_file(
        tmp_path, "crashy", elevator=("0.1deg", "1deg"), throttle=("4%",), aircraft=("A4",)
    )


def test_run_and_status_show_verdicts_and_check_exits_1(tmp_path, capsys):
    path = _failing_campaign(tmp_path)
    out = tmp_path / "out"
    code = cli.main(["run", "--allow-runner", str(path), "--out", str(out), "--quiet", "--check"])
    text = first = capsys.readouterr().out
    assert code == 1
    df = pd.read_parquet(out / "summary.parquet")
    n_pass = int((df["pass"] == True).sum())  # noqa: E712
    n_fail = int((df["pass"] == False).sum())  # noqa: E712
    n_bad = int((df["status"] == "failed").sum())
    assert (n_pass, n_fail, n_bad) == (3, 1, 2)  # the figures docs/campaigns.md shows
    line = f"{n_pass} pass, {n_fail} fail, 0 not judged, {n_bad} not completed"
    assert f"verdicts: {line}" in text
    assert cli.main(["status", str(out), "--check"]) == 1
    text = capsys.readouterr().out
    assert f"verdicts: {line}" in text
    assert text.count("q: q outside the part60 tolerance") == n_fail
    assert text.count("failed: TrimError: cannot trim") == 2
    assert (
        "  6af14cd095d567aa  A4 high doublet 0.01745 rad part60\n"
        "      q: q outside the part60 tolerance\n" in text
    )
    assert "fake: 6 cases (2 failed, 4 ok); ran 6, skipped 0 already done" in first
    assert cli.main(["status", str(out)]) == 0  # without --check: a report, not a gate
    capsys.readouterr()
    assert cli.main(["status", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["counts"]["ok"] == n_pass + n_fail and data["counts"]["failed"] == 2
    assert data["counts"]["out-of-envelope"] == 0
    assert data["verdicts"] == {"pass": n_pass, "fail": n_fail, "not judged": 0}
    fails = [f for f in data["failures"] if f["verdict"] == "fail"]
    assert len(data["failures"]) == n_fail + 2 and {f["worst_channel"] for f in fails} == {"q"}
    assert all(set(f) >= {"case_id", "reason", "worst_channel"} for f in data["failures"])


def test_check_passes_a_campaign_that_passes(tmp_path, capsys):
    path = campaign_file(tmp_path, elevator=("0.1deg",), throttle=("0.1%",), aircraft=("A4",))
    out = tmp_path / "out"
    assert (
        cli.main(["run", "--allow-runner", str(path), "--out", str(out), "--quiet", "--check"]) == 0
    )
    assert "4 pass, 0 fail, 0 not judged, 0 not completed" in capsys.readouterr().out
    assert cli.main(["status", str(out), "--check"]) == 0


# -- Dask ------------------------------------------------------------------------------------
def _listening_sockets(pid: int) -> list[str]:
    """Local addresses of the TCP sockets process ``pid`` listens on (Linux /proc)."""
    inodes = set()
    for fd in os.listdir(f"/proc/{pid}/fd"):
        try:
            link = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if link.startswith("socket:["):
            inodes.add(link[8:-1])
    out = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        with open(table) as fh:
            for line in fh.readlines()[1:]:
                p = line.split()
                if p[3] == "0A" and p[9] in inodes:  # 0A: LISTEN
                    out.append(p[1].split(":")[0])
    return out


@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="needs Linux /proc")
def test_local_dask_cluster_listens_on_loopback_only(clean):
    pytest.importorskip("distributed")
    camp, _ = clean
    ex = DaskExecutor(camp.runner, "local", 1, {"processes": False})
    records = ex.run([(c.case_id, c.content) for c in camp.cases[:3]])
    first = next(records)
    addrs = _listening_sockets(os.getpid())
    rest = list(records)
    assert first["status"] == "ok" and len(rest) == 2
    # before: 0.0.0.0:8787 (the dashboard, even "off") and a worker HTTP port on every interface
    assert addrs and set(addrs) <= {"0100007F", "00000000000000000000000001000000"}


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_dask_cluster_without_workers_is_said_once_then_ends(clean, tmp_path, monkeypatch):
    pytest.importorskip("distributed")
    import threading

    from distributed import LocalCluster

    monkeypatch.setattr(dask_mod, "DASK_NO_WORKERS_S", 3.0)
    said = []
    with LocalCluster(
        n_workers=1,
        threads_per_worker=1,
        processes=False,
        protocol="tcp://",
        host="127.0.0.1",
        dashboard_address="127.0.0.1:0",
        worker_dashboard_address="127.0.0.1:0",
    ) as cluster:
        slow = load_campaign(campaign_file(tmp_path, "slow"))
        ex = DaskExecutor(slow.runner, cluster.scheduler_address, say=said.append)
        got = []
        t0 = time.monotonic()
        with pytest.raises(InfrastructureError, match="no workers for 3 s"):
            for rec in ex.run([(c.case_id, c.content) for c in slow.cases]):
                got.append(rec)
                if len(got) == 1:
                    threading.Thread(target=cluster.scale, args=(0,)).start()
        assert time.monotonic() - t0 < 45
    assert said == ["the Dask cluster has no workers; waiting up to 3 s for one"]
    assert got[0]["status"] == "ok"
    assert {r["status"] for r in got[1:]} <= {"ok", "interrupted"}


@pytest.mark.slow
def test_lost_dask_scheduler_ends_the_run_with_exit_3_and_resume_completes(clean, tmp_path):
    pytest.importorskip("distributed")
    _camp, ref = clean
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join(p for p in (str(TESTS), os.environ.get("PYTHONPATH")) if p),
    }
    sched = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "distributed.cli.dask_scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            str(port),
            "--dashboard-address",
            "127.0.0.1:0",
        ],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    worker = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "distributed.cli.dask_worker",
            addr,
            "--nthreads",
            "1",
            "--host",
            "127.0.0.1",
            "--dashboard-address",
            "127.0.0.1:0",
            "--no-nanny",
            "--death-timeout",
            "30",
        ],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        path = campaign_file(tmp_path, "slower")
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
                "--scheduler",
                addr,
                "--quiet",
            ],
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            start_new_session=True,
        )
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            if (out / "cases").is_dir() and len(list((out / "cases").glob("*.json"))) >= 2:
                break
            time.sleep(0.05)
        assert proc.poll() is None, proc.communicate()
        os.killpg(sched.pid, signal.SIGKILL)
        t_kill = time.monotonic()
        try:
            _stdout, stderr = proc.communicate(timeout=90)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            raise AssertionError("linval run hung after the scheduler was lost") from None
        took = time.monotonic() - t_kill
    finally:
        for p in (sched, worker):
            with pytest.raises(ProcessLookupError) if p.poll() is not None else _nothing():
                os.killpg(p.pid, signal.SIGKILL)
            p.wait()
    assert proc.returncode == 3, stderr
    print(f"scheduler lost: the run ended {took:.1f} s after the kill")
    assert took < 60
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "scheduler was lost" in lines[0] and "Traceback" not in stderr
    store = ResultStore(out)
    recs = list(store.iter_records())
    assert {r["status"] for r in recs} <= {"ok", "interrupted"}
    assert sum(r["status"] == "ok" for r in recs) >= 2
    # a plain --resume on the local pool completes it, nothing lost, nothing twice
    res = run(load_campaign(path), out, resume=True)
    assert res.counts == {"ok": 12}
    assert (out / "summary.parquet").read_bytes() == ref.summary_path.read_bytes()


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


@pytest.mark.slow
def test_a_case_that_kills_dask_workers_does_not_take_innocent_cases_with_it(tmp_path):
    pytest.importorskip("distributed")
    import dask

    camp = load_campaign(campaign_file(tmp_path, "crashy", throttle=("2%", "3%"), aircraft=("A4",)))
    local = run(camp, tmp_path / "local")
    with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
        dres = run(camp, tmp_path / "dask", scheduler="local", workers=2)
    a = pd.read_parquet(local.summary_path)
    b = pd.read_parquet(dres.summary_path)
    assert list(a["status"]) == list(b["status"]), b[["status", "error"]].to_string()
    assert (b.loc[b.status == "failed", "manoeuvre.amplitude"].round(6) == 0.03).all()
    pd.testing.assert_frame_equal(a.drop(columns="error"), b.drop(columns="error"))


# -- a malformed aircraft ------------------------------------------------------------------------
@pytest.mark.slow
def test_a_malformed_aircraft_xml_fails_its_cases_only(tmp_path, monkeypatch):
    """Before: the fork server's warm-up raised ParseError and the A4 case never ran."""
    models = tmp_path / "models"
    (models / "Broken").mkdir(parents=True)
    (models / "Broken" / "Broken.xml").write_text(
        '<?xml version="1.0"?>\n<fdm_config name="Broken" version="2.0">\n <metrics>\n'
    )
    monkeypatch.setenv("LINVAL_MODELS", str(models))
    path = tmp_path / "c.toml"
    path.write_text(
        textwrap.dedent("""
        [campaign]
        name = "broken"
        duration = 5.0
        [conditions.cruise]
        altitude_ft = 15000
        mach = 0.7
        [manoeuvres.doublet]
        input = "elevator"
        shape = "doublet"
        [[matrix]]
        aircraft = ["A4", "Broken"]
        conditions = ["cruise"]
        manoeuvres = ["doublet"]
        amplitudes = ["0.5deg"]
        """)
    )
    # a fresh process, so that its fork server warms the campaign's aircraft (Broken too)
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "linval.cli",
            "run",
            str(path),
            "--out",
            str(tmp_path / "out"),
            "--workers",
            "1",
            "--quiet",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 1, proc.stderr  # some failed; none hung, no EOFError
    assert "Traceback" not in proc.stderr
    df = pd.read_parquet(tmp_path / "out" / "summary.parquet").set_index("aircraft")
    assert df.loc["A4", "status"] == "ok"
    assert df.loc["Broken", "status"] == "failed"
    assert "Broken" in df.loc["Broken", "error"]


def test_trim_of_a_malformed_aircraft_is_one_line(tmp_path, monkeypatch, capfd):
    models = tmp_path / "models"
    (models / "Broken").mkdir(parents=True)
    (models / "Broken" / "Broken.xml").write_text(
        '<?xml version="1.0"?>\n<fdm_config name="Broken" version="2.0">\n <metrics>\n'
    )
    monkeypatch.setenv("LINVAL_MODELS", str(models))
    from linval.nonlinear import session

    monkeypatch.setattr(session, "_MODEL_CACHE", {}, raising=False)
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "linval.cli",
            "trim",
            "Broken",
            "--altitude",
            "10000",
            "--mach",
            "0.3",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert "XML parse error" in proc.stderr  # before: a _jsbsim.LogExceptionError traceback


# -- the report's failed-cases page ---------------------------------------------------------------
def test_failed_cases_page_says_why_never_a_red_ok():
    """Before: a case failing only its tau tolerance was headed '[ok]' in red, no reason."""
    from linval.report.text import failure_lines as _failure_lines

    base = {
        "kind": "validate",
        "aircraft": "A4",
        "condition_name": "cruise",
        "manoeuvre_name": "throttle_step",
        "manoeuvre.input": "epsilon",
        "manoeuvre.amplitude": 0.02,
        "tolerance": "part60",
        "tolerance_name": "part60",
    }
    rows = [
        {
            **base,
            "case_id": "a" * 16,
            "status": "ok",
            "pass": False,
            "worst_channel": "tau",
            "worst_margin": 17.1,
            "tau.pass": False,
            "tau.margin": 17.1,
        },
        {
            **base,
            "case_id": "b" * 16,
            "status": "ok",
            "pass": False,
            "verdict": "fail",
            "verdict_reason": "thrust rise time 0.9 s against 0.3 s",
        },
        {**base, "case_id": "c" * 16, "status": "timeout", "error": "timeout: limit 60 s"},
        {
            **base,
            "case_id": "d" * 16,
            "status": "ok",
            "pass": True,
            "worst_channel": "q",
            "worst_margin": 0.2,
        },
    ]
    text = "\n".join(x if isinstance(x, str) else x[0] for x in _failure_lines(rows))
    assert "[ok]" not in text
    assert (
        "aaaaaaaaaaaaaaaa" in text
        and "tau is outside the part60 tolerance: its error is 17.1 times what is allowed" in text
    )
    assert "why: thrust rise time 0.9 s against 0.3 s" in text  # the runner's own words
    assert "NOT COMPLETED" in text and "timeout: limit 60 s" in text
    assert "dddddddddddddddd" not in text  # a pass is not a failure


def test_report_command_on_a_damaged_store_is_not_a_traceback(clean, tmp_path, capsys):
    camp, _ = clean
    out = tmp_path / "out"
    run(camp, out)
    ids = sorted(camp.ids)
    (out / "cases" / f"{ids[0]}.json").write_text("{")
    h = out / "histories" / f"{ids[1]}.parquet"
    h.write_bytes(h.read_bytes()[:-50])
    summ = out / "summary.parquet"
    summ.write_bytes(summ.read_bytes()[:100])
    code = cli.main(["report", str(out), "--no-models", "--no-png", "--worst", "12"])
    printed = capsys.readouterr()
    assert code == 0, printed.err
    assert "Traceback" not in printed.err
    assert f"{ids[0]}.json" in printed.out and str(summ) in printed.out
    assert (out / "report.pdf").is_file()


def test_dask_case_over_its_time_limit_is_recorded_as_timeout(tmp_path):
    """The clock of a case starts when a worker thread executes it: the cases queued behind a
    stuck one (its thread cannot be stopped) are not timed out with it."""
    pytest.importorskip("distributed")
    camp = load_campaign(campaign_file(tmp_path, "sleepy", throttle=("2%", "5%"), aircraft=("A4",)))

    def is_slow(case):
        m = case["manoeuvre"]
        return m["input"] == "epsilon" and round(m["amplitude"], 6) == 0.05

    # 1 s for the 4 s cases; the others get a minute (the first pays the worker's imports)
    ex = DaskExecutor(
        camp.runner,
        "local",
        1,
        {"processes": False, "threads_per_worker": 1},
        timeout=lambda case: 1.0 if is_slow(case) else 60.0,
    )
    t0 = time.monotonic()
    recs = {r["case_id"]: r for r in ex.run([(c.case_id, c.content) for c in camp.cases])}
    assert time.monotonic() - t0 < 60
    slow_ids = {c.case_id for c in camp.cases if is_slow(c.content)}
    assert len(slow_ids) == 2 and len(recs) == 8
    statuses = {cid: r["status"] for cid, r in recs.items()}
    assert {cid for cid, st in statuses.items() if st == "timeout"} == slow_ids, statuses
    assert all("limit 1 s" in recs[cid]["error"] for cid in slow_ids)
