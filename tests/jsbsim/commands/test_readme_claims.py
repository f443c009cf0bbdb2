"""The README's sentences about the quick campaign (issue 29, item 6), measured: what a rerun
of ``linval run`` does on its results, and how much more the c172p's thrust changes than the
linear engine model predicts (relative to the linear model's change)."""

from __future__ import annotations

import json
import re

import pytest

from tests.helpers import ROOT
from tests.helpers.subprocess_cli import run_linval


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("quick") / "quick"
    proc = run_linval("run", "--example", "quick", "--out", str(out), "--quiet", "--workers", "1")
    assert proc.returncode in (0, 1), proc.stderr
    return out


def _readme() -> str:
    return " ".join((ROOT / "README.md").read_text().split())


@pytest.mark.slow
def test_a_plain_rerun_is_refused_and_resume_has_nothing_to_do(quick):
    again = run_linval("run", "--example", "quick", "--out", str(quick), "--quiet")
    assert again.returncode == 2 and "--resume" in again.stderr, again.stderr
    resumed = run_linval("run", "--example", "quick", "--out", str(quick), "--resume", "--quiet")
    assert "ran 0, skipped 6 already done" in resumed.stdout, resumed.stdout
    readme = _readme()
    assert "A plain rerun is refused" in readme
    assert "`--resume` runs only the missing cases (none here)" in readme


@pytest.mark.slow
def test_the_c172p_thrust_excess_the_readme_quotes(quick):
    proc = run_linval("status", str(quick), "--json")
    failures = json.loads(proc.stdout)["failures"]
    reason = next(f["reason"] for f in failures if "steady thrust change" in f["reason"])
    m = re.search(r"linear ([\d.]+) lbf against JSBSim's ([\d.]+) lbf", reason)
    assert m, reason
    linear, jsbsim = map(float, m.groups())
    more = 100.0 * (jsbsim / linear - 1.0)  # relative to what the linear model predicts
    quoted = re.search(r"the c172p's changes ([\d.]+) % more than the linear engine", _readme())
    assert quoted, "README no longer quotes the c172p's thrust excess"
    assert float(quoted.group(1)) == pytest.approx(more, abs=0.05), (more, reason)


@pytest.mark.slow
def test_aircraft_check_json_is_the_document_with_whole_reasons():
    """Every model is loaded (JSBSim talks on stdout while some load): stdout parses, and a
    refusal's reason is whole (it ends with what to do)."""
    proc = run_linval("aircraft", "--check", "--json", timeout=900)
    assert proc.returncode == 0, proc.stderr[-2000:]
    rows = json.loads(proc.stdout)
    refused = [r["loads"] for r in rows if r["loads"] != "ok"]
    assert refused, "no bundled model refused: nothing to check the reasons on"
    assert all(r.rstrip(")").endswith("docs/aircraft.md") for r in refused), refused
