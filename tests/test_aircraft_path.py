"""Your own aircraft: --aircraft-path, $LINVAL_AIRCRAFT_PATH, aircraft_path in campaign and check
files; the search order; the abort probe; the start-up imports; --help defaults."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from linval.cli import build_parser, main
from linval.errors import AircraftError
from linval.paths import AIRCRAFT_PATH_ENV, data_dir

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True)
def _isolated(monkeypatch, tmp_path):
    """Each test starts with no user aircraft path and its own probe cache."""
    monkeypatch.delenv(AIRCRAFT_PATH_ENV, raising=False)
    monkeypatch.delenv("LINVAL_MODELS", raising=False)
    monkeypatch.setenv("LINVAL_CACHE_DIR", str(tmp_path / "cache"))


def _bundled():
    from linval.nonlinear.catalogue import BUNDLED_ROOT

    return BUNDLED_ROOT


def _jsbsim_root(tmp_path: Path, name: str = "myjet", base: str = "A4") -> Path:
    """A JSBSim root (aircraft/NAME/NAME.xml, engine/, systems/) holding a renamed copy of a
    bundled aircraft whose engines come from the root's own engine/ folder."""
    root = tmp_path / "root"
    src = _bundled() / "aircraft" / base
    dst = root / "aircraft" / name
    shutil.copytree(src, dst)
    (dst / f"{base}.xml").rename(dst / f"{name}.xml")
    shutil.copytree(_bundled() / "engine", root / "engine")
    (root / "systems").mkdir()
    return root


def _run(capsys, *argv) -> tuple[int, str, str]:
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


# -- resolution --------------------------------------------------------------------------------
@pytest.mark.jsbsim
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


@pytest.mark.jsbsim
def test_a_folder_of_aircraft_folders_shadows_linval_and_bundled(tmp_path, monkeypatch):
    from linval.nonlinear.catalogue import list_aircraft, resolve

    planes = tmp_path / "planes"
    shutil.copytree(data_dir("jsbsim_models") / "cook_f104", planes / "cook_f104")
    monkeypatch.setenv(AIRCRAFT_PATH_ENV, os.pathsep.join([str(tmp_path / "none"), str(planes)]))
    info = resolve("cook_f104")
    assert info.source == "user" and info.path == str(
        planes.resolve() / "cook_f104" / "cook_f104.xml"
    )
    row = {a.name: a for a in list_aircraft()}["cook_f104"]
    assert row.shadows == (str(data_dir("jsbsim_models") / "cook_f104" / "cook_f104.xml"),)
    # linval's fixed f104 still hides the bundled one
    assert resolve("f104").source == "jsbsim_models"


def test_a_missing_aircraft_path_is_a_one_line_error(capsys, tmp_path):
    code, _, err = _run(capsys, "aircraft", "--aircraft-path", str(tmp_path / "nope"))
    assert code == 2 and "is not a directory" in err and len(err.strip().splitlines()) == 1


@pytest.mark.jsbsim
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


@pytest.mark.jsbsim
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


@pytest.mark.jsbsim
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


@pytest.mark.jsbsim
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


# -- the abort probe ----------------------------------------------------------------------------
@pytest.mark.jsbsim
def test_probe_names_the_model_the_property_and_the_fix_and_caches(tmp_path, monkeypatch):
    from linval.nonlinear import probe
    from linval.nonlinear.session import Session

    planes = tmp_path / "planes"
    shutil.copytree(_bundled() / "aircraft" / "f104", planes / "f104")
    monkeypatch.setenv(AIRCRAFT_PATH_ENV, str(planes))
    probe._memory.clear()
    with pytest.raises(AircraftError) as exc:
        Session("f104")
    msg = str(exc.value)
    assert "'f104'" in msg and "systems/radar/range" in msg and "fixed copy" in msg
    assert "\n" not in msg
    cached = list((tmp_path / "cache" / "probe").glob("*.json"))
    assert len(cached) == 1 and json.loads(cached[0].read_text())["ok"] is False
    # the second time comes from the cache: no child process
    probe._memory.clear()
    monkeypatch.setattr(probe, "_run_child", lambda info: pytest.fail("probed again"))
    with pytest.raises(AircraftError, match="radar/range"):
        Session("f104")
    # a changed file is a new verdict: with the radar system removed it loads
    xml = planes / "f104" / "f104.xml"
    xml.write_text(xml.read_text().replace('<system file="radar"/>', ""))
    monkeypatch.undo()
    monkeypatch.setenv(AIRCRAFT_PATH_ENV, str(planes))
    monkeypatch.setenv("LINVAL_CACHE_DIR", str(tmp_path / "cache"))
    assert Session("f104").info.source == "user"


@pytest.mark.jsbsim
def test_probe_child_really_dies_where_the_parent_would():
    """The probe's premise: flying the bundled f104 in-process aborts the interpreter."""
    code = (
        "import os; os.environ['JSBSIM_DEBUG']='0'\n"
        "import jsbsim\n"
        "f = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())\n"
        "f.load_model('f104')\n"
        "f.reset_to_initial_conditions(0)\n"
    )  # as Session.reset does
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode < 0 and "systems/radar/range" in proc.stderr


# -- start-up -------------------------------------------------------------------------------------
def test_pytest_plugin_and_help_import_neither_numpy_nor_jsbsim():
    code = (
        "import sys, linval.pytest_plugin\n"
        "from linval.cli import build_parser\n"
        "build_parser().format_help()\n"
        "heavy = [m for m in ('numpy', 'jsbsim', 'control', 'scipy', 'pandas', "
        "'matplotlib', 'pyarrow') if m in sys.modules]\n"
        "print(heavy)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert out.strip() == "[]"


def test_help_states_each_default_once():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.choices and isinstance(a.choices, dict))
    for name, p in sub.choices.items():
        text = p.format_help()
        assert "(default: None)" not in text, name
        for action in p._actions:
            help_text = p.formatter_class(prog="x")._get_help_string(action)
            n = help_text.lower().count("default")
            assert n <= 1 or "default:" in help_text.lower(), (name, action.dest, help_text)
    tf = sub.choices["tf"].format_help()
    assert "(default 5)" in tf and "default: 5" not in tf


# -- the engine lag fit without scipy.optimize ---------------------------------------------------
def test_lag_fit_recovers_a_known_lag_and_beats_or_equals_least_squares():
    import numpy as np
    from scipy.optimize import least_squares

    from linval.nonlinear.engine._lagfit import fit_lag

    t = np.arange(0, 60, 1 / 120)
    for k, T in ((8400.0, 0.35), (903.0, 1.48), (-250.0, 12.0)):
        y = 0.01 * k * -np.expm1(-t / T)
        kf, Tf = fit_lag(t, y, 0.01, T_min=1e-5)
        assert kf == pytest.approx(k, rel=1e-9) and Tf == pytest.approx(T, rel=1e-9)
    # noisy, not exactly first order: the residual is at most least_squares' own
    rng = np.random.default_rng(3)
    y = 0.01 * 8000.0 * -np.expm1(-np.clip(t - 0.2, 0, None) / 0.8) + rng.normal(0, 0.5, t.size)
    kf, Tf = fit_lag(t, y, 0.01, T_min=1e-5)

    def res(p):
        return 0.01 * p[0] * -np.expm1(-t / p[1]) - y

    ref = least_squares(res, [y[-1] / 0.01, 1.0], bounds=([-np.inf, 1e-5], [np.inf, np.inf]))
    assert (res([kf, Tf]) ** 2).sum() <= (res(ref.x) ** 2).sum() * (1 + 1e-12)
    assert Tf == pytest.approx(ref.x[1], rel=1e-4)


def test_startup_benchmark_prints_the_three_figures(tmp_path):
    out = tmp_path / "startup.json"
    proc = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "startup.py"), "--quick", "--json", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,
        env={**os.environ, "LINVAL_CACHE_DIR": str(tmp_path)},
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    for label in (
        "linval --help / import numpy",
        "linval aircraft / import numpy",
        "linval validate / import numpy, jsbsim, scipy.linalg",
        "import linval.pytest_plugin imports numpy / jsbsim",
    ):
        assert label in proc.stdout
    data = json.loads(out.read_text())
    for cmd, floor in (
        ("linval --help", "import numpy"),
        ("linval validate", "import numpy, jsbsim, scipy.linalg"),
    ):
        assert data["ratios"][cmd] == pytest.approx(data["min"][cmd] / data["min"][floor])
    assert data["plugin_imports"] == []


def test_readme_is_short_and_nothing_points_outside_the_project():
    assert len((ROOT / "README.md").read_text().splitlines()) <= 150
    hits = subprocess.run(
        ["git", "grep", "-n", "-I", "-E", r"THEORY\.md|\.\./shared"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    if hits.returncode == 128:
        pytest.skip("not a git checkout")
    offenders = [
        h for h in hits.stdout.splitlines() if not h.startswith("tests/test_aircraft_path.py")
    ]
    assert offenders == []


def test_sweep_help_states_the_real_point_limit():
    from linval.commands import validate as cmd
    from linval.inputs import MAX_SWEEP_POINTS

    assert cmd._MAX_SWEEP_POINTS == MAX_SWEEP_POINTS


@pytest.mark.parametrize("n", [3, 300, 14401])
def test_lag_fit_grid_finds_the_point_by_point_minimum_to_the_bit(n):
    """The grid of the lag fit, evaluated as matrix rows to choose its candidates, ends on the
    same grid point and the same SSE bits as evaluating every point with ``_sse``: on clean,
    noisy and quantised lags, a step within a frame, a flat record and one holding a NaN."""
    import math

    import numpy as np

    from linval.nonlinear.engine import _lagfit

    rng = np.random.default_rng(n)
    t = np.arange(n) / 240
    records = []
    for T in (3e-5, 0.004, 0.05, 0.8, 15.0):
        clean = 0.01 * 8400.0 * -np.expm1(-t / T)
        records += [clean, clean + rng.normal(0, 0.3, n), np.round(clean, 1)]
    records += [np.where(t > 0, 84.0, 0.0), np.zeros(n), np.where(t > 0.5 * t[-1], np.nan, t)]
    for y in records:
        logs = np.linspace(math.log(1e-5), math.log(max(100 * t[-1], 1e-4)), _lagfit.GRID)
        each = [_lagfit._sse(t, y, 0.01, math.exp(v))[0] for v in logs]
        i = int(np.argmin(each))
        got_i, got_sse = _lagfit._grid_min(t, y, 0.01, logs)
        assert got_i == i
        assert np.array([got_sse]).tobytes() == np.array([each[i]]).tobytes()
