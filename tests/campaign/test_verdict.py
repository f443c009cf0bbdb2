"""Verdicts of stored cases (linval.campaign.verdict): the new keys and the fallback
to pass and worst channel, counts, and what run, status and --check say.

These use the fake runners of tests/helpers/campaign_fakes.py (python-control models, no
JSBSim), so they test the batch machinery itself; tests/jsbsim/campaign/ runs the real one.
"""

from __future__ import annotations

import json

import pandas as pd
import pytest

from linval import cli
from linval.campaign.verdict import case_verdict, count_verdicts
from tests.helpers.campaign_fakes import campaign_file

pytestmark = pytest.mark.usefixtures("fakes_on_pythonpath")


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
        "  6af14cd095d567aa  A4 high doublet 1 deg part60\n"
        "      q: q outside the part60 tolerance\n" in text
    )
    assert "  039a2833eeaf1737  A4 high step 4 % part60\n" in text, text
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
