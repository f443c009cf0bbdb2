"""The JSBSim session (linval.nonlinear.session): guarded property access,
engines, the fixed models, models that cannot load.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from linval.errors import AircraftError, PropertyError
from linval.nonlinear.linearize import fg_linearization
from linval.nonlinear.session import Session


def test_unknown_aircraft_suggests_closest_names():
    with pytest.raises(AircraftError) as exc:
        Session("B74")
    msg = str(exc.value)
    assert "'B747'" in msg and "linval aircraft" in msg


@pytest.fixture(scope="module")
def a4():
    return Session("A4")


def test_misspelled_property_raises_and_is_not_created(a4):
    bad = "fcs/elevator-cmd-nrom"
    with pytest.raises(PropertyError, match="fcs/elevator-cmd-norm"):
        a4.set(bad, 0.1)
    with pytest.raises(PropertyError):
        a4.get(bad)
    with pytest.raises(PropertyError):
        a4.node(bad)
    assert not a4.has(bad)


def test_read_only_property_cannot_be_written(a4):
    with pytest.raises(PropertyError, match="read-only"):
        a4.set("inertia/mass-slugs", 1.0)


def test_node_reads_and_writes_the_same_property_as_the_executive(a4):
    node = a4.node("fcs/elevator-cmd-norm")
    assert a4.node("fcs/elevator-cmd-norm") is node  # cached
    node.set_double_value(0.125)
    assert a4.fdm["fcs/elevator-cmd-norm"] == 0.125
    a4.set("fcs/elevator-cmd-norm", 0.0)
    assert node.get_double_value() == 0.0


def test_engine_geometry_matches_the_xml_and_mass_is_weight_over_g():
    s = Session("B747")
    assert s.n_engines == 4
    kinds = {e.kind for e in s.engines}
    assert kinds == {"turbine"} and not s.propeller
    # B747.xml: engine 1 thruster at x=996, y=-460, z=-121 in; engines 0/3 mirror in y
    np.testing.assert_allclose(s.engines[1].location_in, (996.0, -460.0, -121.0))
    np.testing.assert_allclose(s.engines[0].location_in[1], -s.engines[3].location_in[1])
    s.fdm.run_ic()
    g0 = 32.174  # JSBSim's standard gravity [ft/s²] used for weight
    np.testing.assert_allclose(s.weight_lbf / s.mass_slug, g0, rtol=1e-3)
    dx, _, dz = s.engine_arm_ft(1)
    cgx, _, cgz = s.cg_in
    np.testing.assert_allclose(dx, -(996.0 - cgx) / 12.0)
    np.testing.assert_allclose(dz, -(-121.0 - cgz) / 12.0)
    assert s.iyy_slugft2 > 1e6  # a jumbo: tens of millions of slug·ft²


def test_propeller_aircraft_is_detected_from_its_thruster():
    s = Session("c172p")
    assert s.propeller and s.engines[0].kind == "piston" and s.engines[0].propeller


def test_fixed_f104_and_fokker100_load_and_initialise():
    for name in ("f104", "fokker100"):
        s = Session(name)
        assert s.fdm.run_ic()
        assert math.isfinite(s.get("fcs/elevator-pos-rad"))


def test_models_needing_flightgear_properties_are_refused():
    # fokker50 reads /controls/engines/engine/throttle; flying it would abort the process
    with pytest.raises(AircraftError, match="/controls/engines/engine/throttle"):
        Session("fokker50")


def test_bad_dt_is_refused():
    with pytest.raises(AircraftError, match="dt"):
        Session("A4", dt=0.0)


def test_fg_linearization_restores_dt_and_leaves_the_session_untouched():
    from linval.condition import FlightCondition
    from linval.nonlinear.trim import reset_to_trim, trim

    cond = FlightCondition("A4", 15000, mach=0.7)
    s = Session("A4")
    op = trim(s, cond)
    lin = fg_linearization(s, cond)  # in a scratch session
    assert lin.x_names[:4] == ("Vt", "Alpha", "Theta", "Q") and "DeCmd" in lin.u_names
    # JSBSIM_NOTES: A4 short period -1.206 ± 3.837j at this condition
    eig = np.linalg.eigvals(lin.A[:4, :4])
    sp = eig[np.argmax(abs(eig.imag))]
    np.testing.assert_allclose([sp.real, abs(sp.imag)], [-1.206, 3.837], atol=2e-3)
    reset_to_trim(s, op)  # untouched: still bit-identical
    # in place: dt comes back, but the IC is spoilt and reset_to_trim says so
    s.fg_linearization()
    assert s.fdm.get_delta_t() == s.dt
    t0 = s.time
    s.run_frames(2)
    np.testing.assert_allclose(s.time - t0, 2 * s.dt)
    from linval.errors import TrimError

    with pytest.raises(TrimError, match="FGLinearization"):
        reset_to_trim(s, op)


@pytest.mark.usefixtures("fakes_on_pythonpath")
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
