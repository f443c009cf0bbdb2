"""Your own aircraft (linval.paths): --aircraft-path, $LINVAL_AIRCRAFT_PATH and
aircraft_path in campaign and check files, flown.
"""

from __future__ import annotations

import json
import re
import shutil

import pytest

from linval.paths import AIRCRAFT_PATH_ENV
from tests.helpers import ROOT
from tests.helpers.aircraft import _bundled, _jsbsim_root
from tests.helpers.cli import _run


# -- resolution --------------------------------------------------------------------------------
@pytest.mark.usefixtures("no_user_aircraft")
def test_a_jsbsim_root_on_the_path_is_searched_first(tmp_path, monkeypatch):
    from linval.nonlinear.catalogue import resolve, search_roots
    from linval.nonlinear.session import Session

    root = _jsbsim_root(tmp_path)
    monkeypatch.setenv(AIRCRAFT_PATH_ENV, str(root))
    assert [r.source for r in search_roots()] == ["user", "jsbsim_models", "bundled"]
    info = resolve("myjet")
    assert info.source == "user" and info.root == str(root.resolve())
    assert info.engine_dir == str((root / "engine").resolve())
    s = Session("myjet")
    assert s.n_engines == 1 and s.engines[0].kind == "turbine"


@pytest.mark.usefixtures("no_user_aircraft")
def test_cli_validate_and_aircraft_with_a_user_aircraft(capsys, tmp_path, monkeypatch):
    root = _jsbsim_root(tmp_path)
    monkeypatch.chdir(tmp_path)
    code, out, _ = _run(capsys, "aircraft", "--aircraft-path", "root", "--json")
    rows = {r["name"]: r for r in json.loads(out)}
    assert code == 0 and rows["myjet"]["source"] == "user"
    assert rows["myjet"]["root"] == str(root.resolve())
    code, out, _ = _run(capsys, "aircraft", "--aircraft-path", "root")
    assert re.search(r"^\s+\[1\] user\s+" + re.escape(str(root.resolve())), out, re.M)
    assert re.search(r"^myjet\s+user \[1\]", out, re.M)
    # the copy flies like the bundled A4 it was made from: same numbers to the last digit
    args = ["--altitude", "15000", "--mach", "0.7", "--amplitude", "0.5deg", "--json"]
    code, mine, _ = _run(capsys, "validate", "myjet", "--aircraft-path", "root", *args)
    monkeypatch.delenv(AIRCRAFT_PATH_ENV)
    code_a4, a4, _ = _run(capsys, "validate", "A4", *args)
    assert code == code_a4 == 0
    m, a = json.loads(mine), json.loads(a4)
    assert m["pass"] and a["pass"]
    q_mine = next(c for c in m["channels"] if c["name"] == "q")
    q_a4 = next(c for c in a["channels"] if c["name"] == "q")
    assert q_mine["peak_error"] == pytest.approx(q_a4["peak_error"], rel=1e-9)
    assert q_mine["peak_error"] > 0


@pytest.mark.usefixtures("no_user_aircraft")
def test_jsbsim_model_elsewhere_prints_a_next_step_that_works(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    table = ROOT / "examples" / "derivatives" / "nelson_navion.toml"
    code, out, _ = _run(capsys, "jsbsim-model", str(table), "--out", "elsewhere/navion2")
    assert code == 0
    hint = out.strip().splitlines()[-1].split("trim it with: ", 1)[1]
    assert "--aircraft-path elsewhere" in hint
    monkeypatch.delenv(AIRCRAFT_PATH_ENV, raising=False)
    code, out, _ = _run(capsys, *hint.split()[1:])
    assert code == 0 and out.startswith("navion2 ") and "(user," in out


@pytest.mark.usefixtures("no_user_aircraft")
def test_check_file_aircraft_path_is_relative_to_the_file(tmp_path):
    from linval.paths import aircraft_path
    from linval.testing import check_case

    _jsbsim_root(tmp_path)
    check = {
        "aircraft": "myjet",
        "aircraft_path": "root",
        "altitude": 15000,
        "mach": 0.7,
        "amplitude": "0.1deg",
        "outputs": ["q", "theta"],
    }
    result = check_case(check, file=str(tmp_path / "linval_mine.toml"))
    assert result.passed and result.condition_model.op.label.startswith("myjet")
    assert aircraft_path() == ()  # restored after the check


@pytest.mark.usefixtures("no_user_aircraft")
@pytest.mark.slow
def test_campaign_aircraft_path_and_a_model_that_would_abort_fails_alone(tmp_path, monkeypatch):
    """A campaign whose aircraft_path (relative to the file) holds the bundled f104 as it is:
    its cases fail with the probe's message, the A4 cases beside it pass, the process lives,
    and the manifest records the path and the hashes."""
    from linval.campaign import load_campaign, run_campaign

    planes = tmp_path / "camp" / "planes"
    shutil.copytree(_bundled() / "aircraft" / "f104", planes / "f104")
    text = """
[campaign]
name = "mine"
aircraft_path = "planes"
duration = 5.0
[conditions.c]
altitude_ft = 10000
mach = 0.6
[manoeuvres.d]
input = "elevator"
shape = "doublet"
[[matrix]]
aircraft = ["f104", "A4"]
conditions = ["c"]
manoeuvres = ["d"]
amplitudes = ["0.2deg"]
"""
    f = tmp_path / "camp" / "mine.toml"
    f.write_text(text)
    camp = load_campaign(f)
    res = run_campaign(camp, tmp_path / "out", workers=1, progress=False)
    assert res.counts == {"failed": 1, "ok": 1}
    import pandas as pd

    summary = pd.read_parquet(res.summary_path)
    bad = summary[summary["aircraft"] == "f104"].iloc[0]
    assert "systems/radar/range" in bad["error"] and "would abort" in bad["error"]
    manifest = json.loads((tmp_path / "out" / "manifest.json").read_text())
    assert manifest["aircraft_path"] == [str(planes.resolve())]
    assert manifest["aircraft"]["f104"]["paths"] == [str(planes.resolve() / "f104")]
    assert len(manifest["aircraft"]["f104"]["sha256"]) == 64
