"""Flight conditions and trim."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from linval.condition import FlightCondition
from linval.errors import ConditionError, TrimError
from linval.nonlinear.session import Session
from linval.nonlinear.trim import ROTATIONAL_TOL, TRANSLATIONAL_TOL, reset_to_trim, trim


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(altitude_ft=-500, mach=0.5),
        dict(altitude_ft=1e6, mach=0.5),
        dict(altitude_ft=float("nan"), mach=0.5),
        dict(altitude_ft=10000, mach=-0.3),
        dict(altitude_ft=10000, kcas=0.0),
        dict(altitude_ft=10000, ktas=50000),
        dict(altitude_ft=10000, mach=25),
        dict(altitude_ft=10000),  # no speed
        dict(altitude_ft=10000, mach=0.5, kcas=300),  # two speeds
        dict(altitude_ft=10000, mach=0.5, gamma_deg=80),
        dict(altitude_ft=10000, mach=0.5, gear="sideways"),
        dict(altitude_ft=10000, mach=0.5, flaps=3),
    ],
)
def test_absurd_conditions_raise_condition_error(kwargs):
    with pytest.raises(ConditionError):
        FlightCondition("A4", **kwargs)


def test_condition_round_trips_through_json_and_has_a_label():
    c = FlightCondition("A4", 15000, mach=0.7)
    assert c.label == "A4 M0.70 15000 ft"
    back = FlightCondition.from_dict(json.loads(json.dumps(c.to_dict())))
    assert back == c
    assert FlightCondition("B747", 35000, kcas=280).label == "B747 280 KCAS 35000 ft"
    with pytest.raises(ConditionError, match="altitude_ft"):
        FlightCondition.from_dict({"aircraft": "A4", "altitud_ft": 1, "mach": 0.5})


def _assert_trimmed(op):
    r = op.residuals
    for k in ("udot", "wdot"):
        assert abs(r[k]) < TRANSLATIONAL_TOL, (k, r)
    assert abs(r["qdot"]) < ROTATIONAL_TOL, r
    if op.trim_mode == 1:
        assert abs(r["vdot"]) < TRANSLATIONAL_TOL and abs(r["pdot"]) < ROTATIONAL_TOL


@pytest.mark.jsbsim
def test_a4_trim_meets_jsbsim_tolerances_and_kinematic_identities():
    s = Session("A4")
    op = trim(s, FlightCondition("A4", 15000, mach=0.7))
    _assert_trimmed(op)
    st = op.states
    np.testing.assert_allclose(st["mach"], 0.7, rtol=1e-6)
    np.testing.assert_allclose(st["h"], 15000, atol=1e-6)
    # level flight: gamma = 0, theta = alpha; body components rebuild V0
    assert abs(op.gamma_e) < 1e-6
    np.testing.assert_allclose(op.theta_e, op.alpha_e, atol=1e-6)
    np.testing.assert_allclose(math.hypot(op.Ue, op.We), op.V0, rtol=1e-12)
    np.testing.assert_allclose(math.hypot(st["u_aero"], st["w_aero"]), op.V0, rtol=1e-9)
    np.testing.assert_allclose(op.weight_lbf / op.mass_slug, 32.174, rtol=1e-3)
    # the trim sets the stabiliser (pitch trim), not the elevator command
    assert op.controls["elevator_cmd_norm"] == 0.0 and op.controls["pitch_trim_cmd_norm"] != 0
    assert 0 < op.controls["throttle"][0] < 1
    json.dumps(op.to_dict())


@pytest.mark.jsbsim
def test_climb_trim_has_the_requested_flight_path_angle():
    s = Session("B747")
    op = trim(s, FlightCondition("B747", 20000, kcas=280, gamma_deg=2.0))
    _assert_trimmed(op)
    np.testing.assert_allclose(op.gamma_e, math.radians(2.0), atol=1e-5)
    np.testing.assert_allclose(op.states["hdot"], op.V0 * math.sin(op.gamma_e), rtol=1e-4)
    np.testing.assert_allclose(op.states["vc_kts"], 280, rtol=1e-6)


@pytest.mark.jsbsim
def test_propeller_aircraft_trims_in_full_mode_without_roll_acceleration():
    s = Session("c172p")
    op = trim(s, FlightCondition("c172p", 5000, ktas=100))
    assert op.trim_mode == 1
    _assert_trimmed(op)
    assert abs(op.residuals["pdot"]) < ROTATIONAL_TOL


@pytest.mark.jsbsim
def test_untrimmable_condition_raises_with_residuals_and_advice():
    s = Session("A4")
    with pytest.raises(TrimError) as exc:
        trim(s, FlightCondition("A4", 45000, mach=0.2))  # far too slow for the A-4 up there
    err = exc.value
    assert "A4 M0.20 45000 ft" in str(err) and "try" in str(err)
    assert set(err.residuals) >= {"udot", "wdot", "qdot"}
    assert max(abs(err.residuals[k]) for k in ("udot", "wdot")) > TRANSLATIONAL_TOL


@pytest.mark.jsbsim
def test_gear_up_is_applied_and_changes_the_trim():
    s = Session("A4")
    up = trim(s, FlightCondition("A4", 10000, mach=0.6, gear="up"))
    assert s.get("gear/gear-pos-norm") == 0.0
    down = trim(s, FlightCondition("A4", 10000, mach=0.6, gear="down"))
    assert s.get("gear/gear-pos-norm") == 1.0
    # gear drag needs more thrust
    assert down.controls["throttle"][0] > up.controls["throttle"][0]


@pytest.mark.jsbsim
def test_retrim_is_bit_identical_to_a_fresh_session():
    cond = FlightCondition("737", 30000, mach=0.75)
    s = Session("737")
    op = trim(s, cond)
    s.run_frames(200)
    reset_to_trim(s, op)
    again = trim(s, cond)
    fresh = trim(Session("737"), cond)
    assert again.states == op.states == fresh.states
    assert again.controls == fresh.controls


@pytest.mark.jsbsim
def test_session_and_condition_aircraft_must_match():
    with pytest.raises(ConditionError, match="A4"):
        trim(Session("B747"), FlightCondition("A4", 15000, mach=0.7))


@pytest.mark.jsbsim
def test_fixed_f104_trims_at_cruise():
    s = Session("f104")
    op = trim(s, FlightCondition("f104", 20000, mach=0.8))
    _assert_trimmed(op)
    assert 0 < op.alpha_e < math.radians(10)


@pytest.mark.jsbsim
def test_chosen_integrators_survive_the_reset_inside_trim():
    from linval.nonlinear.session import INTEGRATORS

    s = Session("A4")
    s.integrators = {"simulation/integrator/rate/rotational": 5}
    trim(s, FlightCondition("A4", 15000, mach=0.7))
    assert s.get("simulation/integrator/rate/rotational") == 5
    s2 = Session("A4")
    trim(s2, FlightCondition("A4", 15000, mach=0.7))
    for prop, code in INTEGRATORS.items():
        assert s2.get(prop) == code


@pytest.mark.jsbsim
def test_asymmetric_jet_moves_on_to_full_trim_when_roll_acceleration_is_left():
    # the fixed fokker100 leaves pdot ~3e-3 rad/s² after a longitudinal trim
    s = Session("fokker100")
    op = trim(s, FlightCondition("fokker100", 30000, mach=0.7))
    assert op.trim_mode == 1
    _assert_trimmed(op)
    assert abs(op.residuals["pdot"]) < ROTATIONAL_TOL
    reset_to_trim(s, op)  # bit-identical in the mode it ended in


@pytest.mark.jsbsim
def test_trim_command_json_and_errors(capsys):
    from linval.cli import main

    assert main(["trim", "B747", "--altitude", "35000", "--kcas", "280", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["aircraft"] == "B747" and out["condition"]["kcas"] == 280
    np.testing.assert_allclose(out["states"]["vc_kts"], 280, rtol=1e-6)
    assert len(out["controls"]["throttle"]) == 4
    assert main(["trim", "A4", "--altitude", "-5", "--mach", "0.5"]) == 2
    assert "altitude" in capsys.readouterr().err
    assert main(["trim", "B74", "--altitude", "5000", "--mach", "0.5"]) == 2
    assert "'B747'" in capsys.readouterr().err
    assert main(["trim", "A4", "--altitude", "45000", "--mach", "0.2"]) == 2
    err = capsys.readouterr().err
    assert "could not trim" in err and "udot" in err


@pytest.mark.jsbsim
def test_aircraft_command_marks_non_direct_pitch_channels(capsys):
    from linval.cli import main

    assert main(["aircraft"]) == 0
    lines = {ln.split()[0]: ln for ln in capsys.readouterr().out.splitlines()[2:] if ln}
    assert "*" not in lines["A4"] and "direct" in lines["A4"]
    assert "*fly-by-wire" in lines["f16"]
    assert "jsbsim_models" in lines["f104"]
    assert main(["aircraft", "--direct", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert rows and all(r["pitch_channel"] == "direct" for r in rows)


@pytest.mark.jsbsim
def test_fixed_gear_stays_down_and_keeps_its_drag():
    s = Session("pa28")  # fixed gear, whose drag the aero scales by gear/gear-pos-norm
    assert not s.retractable_gear
    up = trim(s, FlightCondition("pa28", 3000, ktas=90, gear="up"))
    down = trim(s, FlightCondition("pa28", 3000, ktas=90, gear="down"))
    assert up.controls["gear_pos_norm"] == 1.0
    assert up.controls["throttle"] == down.controls["throttle"]


@pytest.mark.jsbsim
def test_fuel_freeze_stops_the_fuel_burn():
    # (propulsion/fuel_freeze always reads 0 in jsbsim 1.3.3; its setter works)
    s = Session("A4")
    burnt = {}
    for freeze in (True, False):
        trim(s, FlightCondition("A4", 15000, mach=0.7, fuel_freeze=freeze))
        before = s.get("propulsion/total-fuel-lbs")
        s.run_frames(round(10 / s.dt))
        burnt[freeze] = before - s.get("propulsion/total-fuel-lbs")
    assert burnt[True] == 0.0
    assert burnt[False] > 1.0  # lbf of fuel in 10 s at cruise thrust
