"""The abort probe (linval.nonlinear.probe): a model that would abort the process
is named with the property and the fix, and the verdict is cached.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import pytest

from linval.errors import AircraftError
from linval.paths import AIRCRAFT_PATH_ENV
from tests.helpers.aircraft import _bundled


# -- the abort probe ----------------------------------------------------------------------------
@pytest.mark.usefixtures("no_user_aircraft")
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


@pytest.mark.usefixtures("no_user_aircraft")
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
