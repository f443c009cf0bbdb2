"""Engine models of issue 14 (linval.nonlinear.engine): the propeller-speed
identification, turbine spool facts, and the refusal of governed propellers.

The propeller-speed model is checked against JSBSim in ways the identification does not use:
its roots against an output-only (Prony) estimate from a recorded throttle step, its settled
rpm change against a frozen-airframe run left to settle, its thrust prediction against a 60 s
step, its airframe columns against the linearisation, and its modes against FGLinearization.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from linval.condition import FlightCondition
from linval.errors import LinvalError
from linval.nonlinear.engine.frozen import EngineModelError
from linval.nonlinear.engine.lag import identify_engine
from linval.nonlinear.engine.model import identify_engine_model
from linval.nonlinear.engine.propeller import MODEL_PROPELLER, propeller_info
from linval.nonlinear.engine.spool import MODEL_SPOOL
from linval.nonlinear.linearize import fg_linearization
from linval.nonlinear.session import Session
from linval.nonlinear.trim import trim

C172 = FlightCondition("c172p", 5000, ktas=100)


# -- JSBSim: the propeller-speed model ----------------------------------------------------------
@pytest.fixture(scope="module")
def c172():
    s = Session("c172p")
    op = trim(s, C172)
    return s, op, identify_engine_model(s, op, step=0.001)


def test_c172p_gets_the_propeller_speed_model_and_the_regression_is_linear(c172):
    _, _, em = c172
    assert em.model == MODEL_PROPELLER
    p = em.propeller
    assert p.states == ("rpm", "map")
    assert p.residual < 1e-5  # odd parts, frame by frame: JSBSim's engine is LTI at this size
    # the realised model predicts the recorded 0.1 % step far better than the first-order lag
    assert em.model_fit_percent > 99.0 > 90.0 > em.lag.fit_percent
    lam = max(p.eigenvalues, key=lambda z: z.imag)  # docs/linearize.md: −1.21 ± 0.55j 1/s
    np.testing.assert_allclose([lam.real, lam.imag], [-1.21, 0.55], atol=0.01)


def test_c172p_w_derivatives_have_a_breakpoint_at_the_trim(c172):
    """docs/linearize.md: x_w is 0.098 below the trim w and 0.057 above, the default central
    difference (±1e-4 V0 ≈ 0.017 ft/s) straddles the breakpoint unevenly and gives 0.094."""
    from linval.nonlinear.linearize import (
        TrimSnapshot,
        linearize,
        scratch_session,
    )

    s, op, _ = c172
    w = scratch_session(s, op)
    snap = TrimSnapshot(w)
    a0 = snap.evaluate()
    h = 0.2
    above = (snap.evaluate({"ic/w-fps": h})[0] - a0[0]) / h
    below = (a0[0] - snap.evaluate({"ic/w-fps": -h})[0]) / h
    np.testing.assert_allclose([below, above], [0.096, 0.057], atol=0.003)
    np.testing.assert_allclose(linearize(s, op).A[0, 1], 0.094, atol=0.001)


def _prony_roots(y: np.ndarray, dt: float, order: int) -> np.ndarray:
    """Continuous roots of the increments of a step response (output only)."""
    d = np.diff(y)
    rows = np.column_stack([d[order - 1 - j : len(d) - 1 - j] for j in range(order)])
    a = np.linalg.lstsq(rows, d[order:], rcond=None)[0]
    return np.log(np.roots(np.concatenate([[1.0], -a])).astype(complex)) / dt


def test_propeller_model_roots_match_jsbsims_recorded_step(c172):
    """A recorded step sees the roots of JSBSim's frame map, which differ from the continuous
    ones by O(dt) (0.2 % at 1/240 s); two step sizes extrapolate that away (Richardson), and
    the identified continuous roots must then agree far more closely."""
    from linval.nonlinear.engine.propeller import identify_propeller_speed

    s, _op, em = c172
    est, ident = {}, {}
    for dt in (s.dt, s.dt / 2):
        w = Session("c172p", dt=dt)
        wop = trim(w, C172)
        up = identify_engine(w, wop, step=0.002, duration=6.0)
        down = identify_engine(w, wop, step=-0.002, duration=6.0)
        odd = (up.thrust - down.thrust) / 2  # no quadratic part
        est[dt] = np.array(sorted(_prony_roots(odd[5:], dt, 2), key=lambda z: z.imag))
        ident[dt] = np.array(
            sorted(identify_propeller_speed(w, wop).eigenvalues, key=lambda z: z.imag)
        )
    model = sorted(em.propeller.eigenvalues, key=lambda z: z.imag)
    # the identification, done in JSBSim's in-frame order, does not depend on dt ...
    np.testing.assert_allclose(ident[s.dt / 2], ident[s.dt], rtol=1e-6)
    np.testing.assert_allclose(ident[s.dt], model, rtol=1e-9)
    # ... while the recorded frame map is off by O(dt), and extrapolates onto it
    assert np.max(np.abs(est[s.dt] - model)) > 1e-3
    np.testing.assert_allclose(2 * est[s.dt / 2] - est[s.dt], model, rtol=5e-5)


def test_settled_rpm_per_ft_s_matches_a_run_left_to_settle(c172):
    from linval.nonlinear.linearize import TrimSnapshot, scratch_session

    s, op, em = c172
    w = scratch_session(s, op)
    snap = TrimSnapshot(w)
    rpm = w.node("propulsion/engine[0]/propeller-rpm")
    out = {}
    for du in (0.5, -0.5):
        snap.evaluate({"ic/u-fps": du})
        w.set("simulation/models/FGPropagate/enabled", 0.0)
        w.run_frames(round(30 / w.dt))  # engine roots ≈ −1.2 1/s: settled to e⁻³⁶
        out[du] = rpm.get_double_value()
        w.set("simulation/models/FGPropagate/enabled", 1.0)
    measured = (out[0.5] - out[-0.5]) / 1.0
    np.testing.assert_allclose(em.propeller.rpm_per_speed, measured, rtol=1e-3)
    # the figure, with the airframe free, was 2.67 rpm per ft/s: same order, as it
    # must be (here the airframe is held)
    assert 2.5 < measured < 2.9


def test_propeller_thrust_prediction_holds_over_a_minute(c172):
    s, op, em = c172
    up = identify_engine(s, op, step=0.002, duration=60.0)
    down = identify_engine(s, op, step=-0.002, duration=60.0)
    odd = (up.thrust - down.thrust) / 2
    pred = em.propeller.step_thrust(up.time, 0.002)
    final = odd[-1]
    # settled: the engine model's gain to 1e-5; on the way: within the O(dt) difference of
    # JSBSim's frame map from the continuous model (0.23 % of the change at 1/240 s)
    np.testing.assert_allclose(pred[-240:], odd[-240:], rtol=1e-5)
    assert np.max(np.abs(pred - odd)) < 4e-3 * abs(final)


def test_frozen_runs_reproduce_the_airframe_speed_derivatives(c172):
    """The u column measured in the engine runs equals linearize's (both at fixed engine
    state). The w column is not compared: the c172p has a table breakpoint 0.01 ft/s above
    its trim w, so x_w depends on the step (docs/linearize.md)."""
    from linval.nonlinear.linearize import linearize

    s, op, em = c172
    A = linearize(s, op).A
    p = em.propeller
    # (the regression sees the offsets switched on one after another, with the engine moving:
    # 3e-4 of m_u is what that costs against a clean central difference)
    np.testing.assert_allclose(p.accel_uwqh[:, 0], A[:3, 0], rtol=5e-4)  # u
    np.testing.assert_allclose(p.accel_uwqh[:, 2], A[:3, 2], rtol=5e-4)  # q
    # the propeller sees u + q z_p: its q terms are its u terms times the arm z_p
    z_p = s.engine_arm_ft(0)[2]
    np.testing.assert_allclose(p.thrust_uwqh[2], p.thrust_uwqh[0] * z_p, rtol=1e-3)
    np.testing.assert_allclose(p.thrust_uwqh[2], -1.68, atol=0.02)  # docs/linearize.md
    np.testing.assert_allclose(p.E[0, 2], p.E[0, 0] * z_p, rtol=1e-3)


def test_fglinearization_cross_check(c172):
    """FGLinearization re-runs the engines to steady state at every evaluation: its airframe
    rows do not depend on its Rpm0 state, so Rpm0's root is not a torque-balance root and
    cannot be compared with Ω's. What can be compared: its phugoid and short period (engine
    settled) against the model with the propeller-speed state (engine roots 5x faster than
    the phugoid)."""
    from linval.linear.solve import modes
    from linval.validation.validator import Validator

    s, _op, _ = c172
    fgl = fg_linearization(s, C172)
    names = list(fgl.x_names)
    idx = [names.index(k) for k in ("Vt", "Alpha", "Theta", "Q", "Rpm0", "Alt")]
    A = fgl.A[np.ix_(idx, idx)]
    assert np.max(np.abs(A[:4, 4])) < 1e-6  # Rpm0 does not feed the airframe in FGLinearization
    lam = np.linalg.eigvals(A)
    fgl_phugoid = max((z for z in lam if 0.1 < z.imag < 1.0), key=lambda z: z.imag)
    fgl_sp = max(lam, key=lambda z: z.imag)
    cm = Validator().prepare(C172)
    ours = {m.name: complex(m.eigenvalues[0]) for m in modes(cm.model)}
    ours = {k: complex(v.real, abs(v.imag)) for k, v in ours.items()}
    np.testing.assert_allclose(ours["phugoid"], fgl_phugoid, rtol=0.01)
    # docs/linearize.md: −0.0250 ± 0.2506j (ζ 0.0993; the 6-DoF model validate uses)
    np.testing.assert_allclose(ours["phugoid"], -0.0250 + 0.2506j, atol=1e-4)
    assert ours["phugoid"].real / abs(ours["phugoid"]) == pytest.approx(-0.0993, abs=5e-4)
    np.testing.assert_allclose(ours["short period"], fgl_sp, rtol=0.01)
    assert "engine" in ours  # the propeller-speed roots, named as such


# -- refusals ---------------------------------------------------------------------------------
def test_governed_propeller_is_refused_everywhere():
    from linval.campaign.cases import run_case
    from linval.cli import main
    from linval.validation.validator import Validator

    s = Session("DHC6")
    assert propeller_info(s, 0).governed
    assert propeller_info(Session("c172p"), 0).fixed_pitch
    cond = FlightCondition("DHC6", 5000, ktas=140)
    op = trim(s, cond)
    # refused for its engine (a turboprop), with what was measured at the trim: the blade on
    # its 12° stop, the governor (seeking 1994 rpm, faster than the propeller) holding it there
    with pytest.raises(EngineModelError, match="constant-speed propeller") as exc:
        identify_engine_model(s, op, step=0.001)
    assert "a turboprop engine" in str(exc.value)
    assert "blade angle 12° on its minimum-pitch stop; the propeller at 1467 rpm" in str(exc.value)
    with pytest.raises(LinvalError, match="constant-speed propeller"):
        Validator().prepare(cond)
    case = {
        "aircraft": "DHC6",
        "condition": {"altitude_ft": 5000, "ktas": 140},
        "manoeuvre": {"input": "eta", "shape": "doublet", "amplitude": 0.001},
    }
    out = run_case(case, {})
    assert out.status == "failed" and "constant-speed propeller" in out.error
    assert out.summary["error_type"] == "EngineModelError"
    assert main(["linearize", "DHC6", "--altitude", "5000", "--ktas", "140"]) == 2


def test_a_governor_that_acts_at_the_trim_is_refused_with_what_it_does():
    """The c182 at 100 KTAS, 5000 ft with the propeller lever at 0.9: JSBSim's trim leaves the
    blade on its 17° minimum-pitch stop with the propeller at 2472 rpm, faster than the 2250 rpm
    the governor seeks, so the governor moves the blade at once (measured here: by (rpm −
    2250) · dt degrees in the next frame). Refused, naming that."""
    s = Session("c182")
    s.set("fcs/advance-cmd-norm", 0.9)
    op = trim(s, FlightCondition("c182", 5000, ktas=100))
    blade = "propulsion/engine[0]/blade-angle"
    with pytest.raises(EngineModelError) as exc:
        identify_engine_model(s, op, step=0.001, in_place=True)
    msg = str(exc.value)
    assert "at the trim its governor acts: blade angle 17° on its minimum-pitch stop" in msg
    assert "the propeller at 2472 rpm, 222 rpm above the 2250 rpm the governor seeks" in msg
    assert "the governor moves the blade up off the stop" in msg and "wrong sign" not in msg
    # independently: the next frame moves the blade by the rpm error times dt
    b0, rpm0 = s.get(blade), s.get("propulsion/engine[0]/propeller-rpm")
    s.run_frames(1)
    assert b0 == 17.0
    assert s.get(blade) - b0 == pytest.approx((rpm0 - 2250.0) * s.dt, rel=1e-9)


def test_c182_on_its_stop_gets_the_propeller_speed_model():
    s = Session("c182")
    op = trim(s, FlightCondition("c182", 5000, ktas=120))
    em = identify_engine_model(s, op, step=0.001)
    assert em.model == MODEL_PROPELLER and em.states == ("rpm", "map")
    assert em.reason.startswith("constant-speed, on its maximum-pitch stop at the trim")
    assert "propeller constant-speed, on its maximum-pitch stop" in em.describe()
    d = em.to_dict()
    assert d["propeller_pitch"].endswith("modelled as fixed pitch")
    assert d["propeller"]["governors"][0]["stop"] == "maximum"
    assert em.model_fit_percent > 99  # the fixed-pitch model fits the frozen step (99.6 %)


# -- turbines ---------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def a4_engine():
    s = Session("A4")
    op = trim(s, FlightCondition("A4", 15000, mach=0.7))
    return s, op, identify_engine_model(s, op, step=0.001)


def test_turbine_rate_limits_and_describing_function(a4_engine):
    s, _op, em = a4_engine
    assert em.model == MODEL_SPOOL and em.static_gain
    f = em.spool
    # JSBSim's J52 N2 rates (15.5 %/s up, 46 %/s down) as thrust rates, measured before
    assert 3.3e3 < f.rate_up < 3.8e3 and 9.3e3 < f.rate_down < 1.0e4
    np.testing.assert_allclose(f.within_frame_step, f.rate_up * s.dt / f.k_tau, rtol=1e-12)
    assert 0.0015 < f.within_frame_step < 0.002  # docs: "below 0.18 %"
    curve = {c["step"]: c for c in f.curve}
    # below the within-frame step the ramp ends in one frame: the fit is a static gain
    assert not curve[0.001]["resolved"] and curve[0.001]["T_tau"] < s.dt
    # above it the lag grows in proportion to the step, as the ramp's area predicts
    for a in (0.01, 0.02, 0.05, 0.1):
        assert curve[a]["resolved"]
        assert 1.0 < curve[a]["T_tau"] / curve[a]["T_eq"] < 1.3
    np.testing.assert_allclose(curve[0.1]["T_tau"] / curve[0.01]["T_tau"], 10, rtol=0.05)


def test_static_gain_is_what_every_display_says(a4_engine, capsys):
    from linval.cli import main

    _, _, em = a4_engine
    assert "static gain — lag not resolved at dt" in em.describe()
    assert "T_tau" not in em.describe().split("static gain")[0].replace("k_tau", "")
    d = em.to_dict()
    assert d["static_gain"] and d["T_tau_display"] == "static gain — lag not resolved at dt"
    assert d["spool"]["rate_up"] > 0 and len(d["spool"]["curve"]) == 14
    json.dumps(d)
    assert main(["engine", "A4", "--altitude", "15000", "--mach", "0.7", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["engine"]["model"] == MODEL_SPOOL
    assert main(["engine", "A4", "--altitude", "15000", "--mach", "0.7"]) == 0
    text = capsys.readouterr().out
    assert "static gain — lag not resolved at dt" in text and "spool rate limits" in text


def test_engine_command_for_a_propeller(capsys):
    from linval.cli import main

    assert main(["engine", "c172p", "--altitude", "5000", "--ktas", "100", "--json"]) == 0
    e = json.loads(capsys.readouterr().out)["engine"]
    assert e["model"] == MODEL_PROPELLER and e["states"] == ["rpm", "map"]
    assert len(e["propeller"]["A"]) == 2 and e["model_fit_percent"] > 99
    assert math.isfinite(e["propeller"]["rpm_per_speed"])


#: docs/linearize.md, "Constant-speed propellers" (without a trim: every one refused).
GOVERNED = ("B17", "Boeing314", "C130", "c182", "c310", "DHC6", "L410", "p51d", "pa28", "pc7")
FIXED = ("c172p", "c172r", "c172x", "J3Cub")


@pytest.mark.slow
def test_which_bundled_propeller_aircraft_are_refused():
    from linval.nonlinear.engine.propeller import check_propeller_model

    for name in GOVERNED:
        with pytest.raises(EngineModelError, match="constant-speed"):
            check_propeller_model(Session(name))
    with pytest.raises(EngineModelError, match="turboprop"):
        check_propeller_model(Session("pogo-jsbsim"))
    for name in FIXED:
        check_propeller_model(Session(name))  # no refusal
    # the bundled L17 (fixed pitch too) is refused before that: JSBSim aborts the process when
    # it is reset to its initial conditions (fcs/flaps-pos-deg is read but never declared)
    from linval.errors import AircraftError

    with pytest.raises(AircraftError, match="fcs/flaps-pos-deg"):
        Session("L17")


def test_rise_time_facts_match_the_recorded_steps(c172, a4_engine):
    """The 10–90 % rise time the engine model gives (what a thrust verdict compares) against
    JSBSim's recorded throttle steps, airframe frozen."""
    from linval.nonlinear.engine.model import _rise_time

    s, op, em = c172
    rec = identify_engine(s, op, step=0.002)
    np.testing.assert_allclose(em.rise_time(0.002), _rise_time(rec.time, rec.thrust), rtol=0.01)
    s, op, em = a4_engine
    for a in (0.05, -0.05):  # a ramp of rate R_up / R_down
        rec = identify_engine(s, op, step=a)
        np.testing.assert_allclose(em.rise_time(a), _rise_time(rec.time, rec.thrust), rtol=0.1)
    assert em.to_dict()["rise_time_10_90"] < s.dt  # small signal: within a frame


def test_validate_and_linearize_show_the_engine_model(capsys):
    from linval.cli import main

    args = ["c172p", "--altitude", "5000", "--ktas", "100"]
    main(
        [
            "validate",
            *args,
            "--input",
            "throttle",
            "--shape",
            "step",
            "--amplitude",
            "0.005",
            "--json",
        ]
    )
    d = json.loads(capsys.readouterr().out)
    e = d["engine"]
    assert e["model"] == MODEL_PROPELLER and e["states"] == ["rpm", "map"]
    assert e["k_tau"] > 0 and e["rise_time_10_90"] > 0  # the keys validate printed before stay
    assert "T_tau" in e
    assert d["trim"]["axes_coupled"] is True and "6-DoF" in d["trim"]["linear_model"]
    main(["validate", *args, "--input", "throttle", "--shape", "step", "--amplitude", "0.005"])
    assert "linear model: 6-DoF with the engine states" in capsys.readouterr().out
    assert main(["linearize", *args]) == 0
    text = capsys.readouterr().out
    assert "model: propeller speed" in text and "engine          " in text  # the mode row
    assert "rpm" in text.split("Augmented model")[1]
    assert "validate uses this engine in the 6-DoF model" in text


def test_validate_json_engine_carries_the_spool_facts(capsys):
    """The thrust verdict's engine object: the verdict's keys and the spool facts."""
    from linval.cli import main

    main(
        [
            "validate",
            "A4",
            "--altitude",
            "15000",
            "--mach",
            "0.7",
            "--input",
            "throttle",
            "--shape",
            "step",
            "--amplitude",
            "0.002",
            "--tolerance",
            "linval",
            "--json",
        ]
    )
    d = json.loads(capsys.readouterr().out)
    e = d["engine"]
    assert e["model"] == MODEL_SPOOL and e["static_gain"] and not e["lag_resolved"]
    assert 3.3e3 < e["spool"]["rate_up"] < 3.8e3 and 9.3e3 < e["spool"]["rate_down"] < 1.0e4
    assert e["spool"]["curve"] == []  # the T_tau(a) curve is `linval engine`'s
    assert e["description"].startswith("k_tau 8389.8 lbf per unit throttle, static gain")
    assert d["pass"] is True  # the thrust holds by steady change and rise time at 0.2 %
