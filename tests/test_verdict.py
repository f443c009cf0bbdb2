"""Verdicts with their reasons: Part 60 as written, linval's own rules, thrust on steps."""

import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from linval.judge.compare import compare
from linval.judge.tolerance import TOLERANCE_SETS, get_tolerance, resolve_tolerance, step_facts
from linval.response import Response
from linval.units import DEG, G0, KT

DT = 1 / 120  # linval's record step at the default dt [s]
UNITS = {
    "u": "ft/s",
    "q": "rad/s",
    "theta": "rad",
    "h": "ft",
    "az": "ft/s^2",
    "tau": "lbf",
    "alpha": "rad",
    "eta": "rad",
    "epsilon": "norm",
}


def _pair(t, ref: dict, pred: dict, inputs: dict):
    names = tuple(ref)
    units = tuple(UNITS[n] for n in names)
    nl = Response(
        t,
        np.array([ref[n] for n in names] + [inputs[k] for k in inputs]),
        names + tuple(inputs),
        units + tuple(UNITS[k] for k in inputs),
        "jsbsim",
    )
    lin = Response(t, np.array([pred[n] for n in names]), names, units, "linear")
    return nl, lin


def _doublet_pair(theta_err_deg: float, q_err_degs: float, az_err_g: float = 0.0):
    """An elevator doublet from t = 1 s; the prediction is off by constant offsets after 3 s."""
    t = np.arange(0.0, 10.0 + DT / 2, DT)
    eta = np.where((t >= 1) & (t < 2), DEG, 0.0) - np.where((t >= 2) & (t < 3), DEG, 0.0)
    base = np.sin(2.0 * np.clip(t - 1, 0, None)) * (t > 1)
    late = (t >= 3.0).astype(float)
    ref = {"theta": 3 * DEG * base, "q": 6 * DEG * base, "az": 0.5 * G0 * base, "u": 0.0 * base}
    pred = {
        "theta": ref["theta"] + theta_err_deg * DEG * late,
        "q": ref["q"] + q_err_degs * DEG * late,
        "az": ref["az"] + az_err_g * G0 * late,
        "u": 10.0 * KT * late,
    }
    return _pair(t, ref, pred, {"eta": eta})


def test_short_period_pitch_angle_or_pitch_rate():
    # θ is 2° off (beyond ±1.5°) but q only 1°/s (within ±2°/s): 2.c.10 passes on pitch rate
    c = compare(*_doublet_pair(2.0, 1.0), tolerance="part60")
    assert c.test == "part60 2.c.10 short period dynamics"
    th, q = c.channel("theta"), c.channel("q")
    assert th.passed is True and q.passed is True and c.passed and c.verdict == "pass"
    assert "pitch rate alternative was used" in th.reason
    assert "peak error 2 deg" in th.reason and "±1.5 deg" in th.reason
    assert q.rule == "part60 2.c.10: pitch rate ±2 deg/s — the alternative used"
    assert_allclose(q.measured, 1.0 * DEG, rtol=1e-12)
    assert_allclose(q.allowed, 2.0 * DEG, rtol=1e-12)
    # the group's margin is the better member's: measured over allowed of q
    assert_allclose(th.margin, 0.5, rtol=1e-12)
    # airspeed is 10 kt off, but 2.c.10 does not judge it
    u = c.channel("u")
    assert u.passed is None
    assert u.rule == (
        "not judged: part60 2.c.10 short period dynamics does not judge airspeed (body-axis u)"
    )
    # the JSON channel objects carry the rule
    d = {ch.name: ch.to_dict() for ch in c.channels}
    json.dumps(d)
    assert d["q"]["rule"].startswith("part60 2.c.10: pitch rate ±2 deg/s")
    assert d["az"]["rule"] == "part60 2.c.10: normal acceleration ±0.1 g (3.217 ft/s^2)"


def test_short_period_fails_when_neither_alternative_holds():
    c = compare(*_doublet_pair(2.0, 2.5), tolerance="part60")
    assert c.verdict == "fail"
    th, q = c.channel("theta"), c.channel("q")
    assert th.passed is False and q.passed is False
    assert q.reason.startswith("peak error 2.5 deg/s at t = ")
    assert "exceeds the ±2 deg/s allowed" in q.reason
    assert "nor does the alternative, pitch angle" in q.reason
    assert_allclose(q.margin, 1.25, rtol=1e-12)  # the better of 2/1.5 and 2.5/2


def test_normal_acceleration_is_required_alongside_pitch():
    c = compare(*_doublet_pair(0.0, 0.0, az_err_g=0.12), tolerance="part60")
    assert c.channel("az").passed is False and not c.passed
    assert "exceeds the ±3.217 ft/s^2 allowed" in c.channel("az").reason


def _power_change(theta_peak_deg: float, theta_err_deg: float, late_err_deg: float = 0.0):
    """A throttle step at t = 1 s, 30 s recorded; the θ error is constant from 5 s to 16 s,
    and ``late_err_deg`` more after 16 s (outside 2.c.1's window: 15 s after the step)."""
    t = np.arange(0.0, 30.0 + DT / 2, DT)
    eps = np.where(t >= 1.0, 0.02, 0.0)
    theta = theta_peak_deg * DEG * np.sin(0.1 * np.clip(t - 1, 0, None)) * (t > 1)
    err = theta_err_deg * DEG * ((t >= 5) & (t <= 16)) + late_err_deg * DEG * (t > 16.05)
    return _pair(t, {"theta": theta}, {"theta": theta + err}, {"epsilon": eps})


def test_power_change_pitch_percentage_on_the_largest_change():
    # θ changes by up to 10°: 20 % of it (2°) is less restrictive than 1.5°, so 1.8° passes
    c = compare(*_power_change(10.0, 1.8), tolerance="part60")
    th = c.channel("theta")
    assert c.test == "part60 2.c.1 power change dynamics"
    ref_max = np.max(np.abs(c.reference["theta"][c.reference.time <= 16.0 + 1e-9]))
    assert_allclose(th.allowed, 0.20 * ref_max, rtol=1e-12)
    assert th.allowed > 1.5 * DEG and th.passed is True
    # (θ peaks at 10° at t = 16.7 s, after the window closes at 16 s: 9.975° within it)
    assert th.allowed_text == (
        "±1.995 deg (20 % of the largest change 9.975 deg, larger than ±1.5 deg)"
    )
    # θ changes by up to 5°: 20 % is 1°, so ±1.5° applies and 1.8° fails
    c = compare(*_power_change(5.0, 1.8), tolerance="part60")
    th = c.channel("theta")
    assert_allclose(th.allowed, 1.5 * DEG, rtol=1e-12)
    assert th.passed is False
    assert "peak error 1.8 deg" in th.reason and "exceeds the ±1.5 deg" in th.reason


def test_power_change_record_window():
    # a 5° error 20 s after the step lies outside "15 s after the power change is completed"
    c = compare(*_power_change(10.0, 1.0, late_err_deg=5.0), tolerance="part60")
    th = c.channel("theta")
    assert th.passed is True
    assert_allclose(th.measured, 1.0 * DEG, rtol=1e-9)
    assert th.metrics.peak_error > 5.0 * DEG  # the whole-record figure still reports it
    assert "record from 5 s before the input to 15 s after it" in th.rule
    assert "the record ends" not in th.measured_text
    # a record that stops 9 s after the power change is judged over what it has, and says so
    nl, lin = _power_change(10.0, 1.0)
    keep = nl.time <= 10.0 + 1e-9
    cut = lambda r: Response(r.time[keep], r.values[:, keep], r.names, r.units, r.source)  # noqa: E731
    th = compare(cut(nl), cut(lin), tolerance="part60").channel("theta")
    assert th.passed is True
    assert th.measured_text.endswith(
        "; the record ends 9 s after the input, short of the 15 s "
        "the rule's window asks for: judged over what it has"
    )


def _thrust_pair(ref_tau: np.ndarray, pred_tau: np.ndarray, t: np.ndarray):
    eps = np.where(t >= 1.0, 0.02, 0.0)
    return _pair(t, {"tau": ref_tau}, {"tau": pred_tau}, {"epsilon": eps})


def test_rise_time_of_a_first_order_lag():
    # 10-90 % of 1 − exp(−t/T) takes T ln 9: an identity, resolved to interpolation error
    t = np.arange(0.0, 20.0 + DT / 2, DT)
    T = 0.4
    y = 50.0 * -np.expm1(-np.clip(t - 1.0, 0, None) / T)
    f = step_facts(t, y, 1.0, 1.0, settle=2.0)  # settled: 4-5 s after the step, 1e-4 off
    assert f.resolved
    assert_allclose(f.rise, T * math.log(9), rtol=2e-3)
    assert_allclose(f.steady, 50.0, rtol=1e-4)
    # the judged rule moves its window to 3 × the 90 % time by itself (0.1 % of the change)
    c = compare(*_thrust_pair(y, y, t), tolerance="linval")
    assert_allclose(c.channel("tau").details["rise_reference"], T * math.log(9), rtol=3e-3)


def test_thrust_ramp_below_dt_is_judged_on_its_steady_change():
    t = np.arange(0.0, 20.0 + DT / 2, DT)
    s = np.clip(t - 1.0, 0.0, None)
    ramp = 168.0 * np.clip(s / 0.05, 0.0, 1.0)  # JSBSim: a 3.4 klbf/s spool ramp over 6 samples
    jump = 166.0 * (t >= 1.0)  # linear: T_tau below dt, the step lands within one sample
    c = compare(*_thrust_pair(ramp, jump, t), tolerance="linval")
    tau = c.channel("tau")
    assert tau.passed is True
    assert tau.details["rise_judged"] is False
    assert tau.details["rise_resolved_linear"] is False
    assert tau.details["rise_resolved_reference"] is True
    assert_allclose(tau.details["rise_reference"], 0.8 * 0.05, atol=1e-9)
    assert_allclose(tau.details["rate_reference"], 168.0 / 0.05, rtol=1e-9)
    assert "static gain — lag not resolved at dt = 0.008333 s" in tau.measured_text
    assert "only the steady change is judged" in tau.measured_text
    assert_allclose(tau.measured, 2.0, rtol=1e-9)
    assert_allclose(tau.allowed, 0.05 * 168.0, rtol=1e-9)
    # the peak error at the edge is 0.8 · 168 lbf, which the old rule called a failure
    assert tau.metrics.peak_error > 0.05 * 168.0
    # a steady change 10 % off fails, and says so in words
    c = compare(*_thrust_pair(ramp, 151.2 * (t >= 1.0), t), tolerance="linval")
    tau = c.channel("tau")
    assert tau.passed is False
    assert tau.reason == (
        "steady thrust change: linear 151.2 lbf against JSBSim's 168 lbf, an "
        "error of 16.8 lbf beyond the ±8.4 lbf (5 %) allowed"
    )


def test_resolved_lag_is_judged_on_its_rise_time():
    t = np.arange(0.0, 20.0 + DT / 2, DT)
    s = np.clip(t - 1.0, 0.0, None)
    ref = 40.0 * -np.expm1(-s / 0.4)
    c = compare(*_thrust_pair(ref, 40.0 * -np.expm1(-s / 0.6), t), tolerance="linval")
    tau = c.channel("tau")
    assert tau.details["rise_judged"] is True
    assert tau.passed is False  # 0.6 s against 0.4 s: 50 % beyond ±20 %
    assert_allclose(tau.details["rise_linear"], 0.6 * math.log(9), rtol=1e-2)
    assert tau.reason.startswith(
        "10-90 % rise time: linear 1.31 s against JSBSim's 0.879 s, beyond the ±0.176 s allowed"
    )
    c = compare(*_thrust_pair(ref, 40.0 * -np.expm1(-s / 0.44), t), tolerance="linval")
    assert c.channel("tau").passed is True  # 10 % slower is within ±20 %


def test_part60_does_not_judge_thrust_and_linval_labels_its_own():
    t = np.arange(0.0, 20.0 + DT / 2, DT)
    nl, lin = _thrust_pair(np.zeros_like(t), 50.0 * (t >= 1.0), t)
    assert compare(nl, lin, tolerance="part60").channel("tau").passed is None
    c = compare(nl, lin, tolerance="linval")
    assert c.channel("tau").rule.startswith("linval (own): thrust steady change ±5 %")
    assert c.channel("tau").tolerance.reason
    for inp, test in TOLERANCE_SETS["linval"].tests.items():
        for ch, ct in test.channels.items():
            # Part 60's rows (the lateral ones named by their table, A2A) or own with a reason
            assert ct.source.startswith(("part60 2.c.", "part60 A2A")) or (
                ct.source == "linval (own)" and ct.reason
            ), (inp, ch)


def test_custom_file_based_on_part60_overrides_every_test(tmp_path):
    f = tmp_path / "mine.toml"
    f.write_text('based_on = "part60"\n[channels.u]\npeak = 1.0\n')
    tol = get_tolerance(str(f))
    for inp in ("eta", "epsilon"):
        r = resolve_tolerance(tol, {inp}, 1.0, 1.0)
        assert r.channels["u"].peak == 1.0
        window = " (record from 5 s before the input to 15 s after it)" * (inp == "epsilon")
        assert r.channels["u"].rule_text("u", "ft/s", r.name) == (
            "mine: airspeed (body-axis u) ±1 ft/s" + window
        )
    # the inherited Part 60 rows stay as written
    assert resolve_tolerance(tol, {"epsilon"}, 1.0, 1.0).channels["h"].peak == 100.0
    # a tighter pitch rate keeps 2.c.10's "pitch angle or pitch rate" and 2.c.1's window
    f.write_text('based_on = "part60"\n[channels.q]\npeak_deg = 0.5\n[channels.h]\npeak = 50\n')
    tol = get_tolerance(str(f))
    sp = resolve_tolerance(tol, {"eta"}, 1.0, 1.0)
    assert sp.channels["q"].group == sp.channels["theta"].group == "pitch"
    assert resolve_tolerance(tol, {"epsilon"}, 1.0, 1.0).channels["h"].window == (-4.0, 16.0)
    c = compare(*_doublet_pair(0.0, 1.0), tolerance=tol)  # q 1 deg/s > 0.5, θ exact
    assert c.passed and "pitch angle alternative was used" in c.channel("q").reason


def test_relative_bound_says_measured_against_allowed():
    t = np.arange(0.0, 10.0, 0.01)
    y = 49.42 * np.sin(t)
    c = compare(
        *_pair(t, {"tau": y}, {"tau": y + 7.214 * (t > 5)}, {}),
        tolerance={"channels": {"tau": {"relative": 0.05}}},
    )
    why = c.channel("tau").reason
    assert why.startswith("peak error 7.214 lbf at t = ")
    assert why.endswith("exceeds the ±2.471 lbf (5 % of the largest change 49.42 lbf) allowed")


@pytest.mark.jsbsim
def test_a4_throttle_step_power_change_and_thrust(capsys):
    from linval.condition import FlightCondition
    from linval.testing import describe
    from linval.validation.validator import Validator, manoeuvre_from_spec

    v = Validator()
    cond = FlightCondition("A4", 15000.0, mach=0.7)
    m = manoeuvre_from_spec({"input": "epsilon", "shape": "step", "amplitude": 0.02}, 20.0)
    r = v.validate(cond, m, tolerance="part60")
    c = r.comparison
    assert c.test == "part60 2.c.1 power change dynamics"
    assert {ch.name for ch in c.channels if ch.passed is not None} == {"u", "h", "theta"}
    assert c.verdict == "pass"
    # 2.c.1's window: 5 s before to 15 s after the step at 1 s, clipped to the record
    assert c.channel("u").tolerance.window == (-4.0, 16.0)
    r = v.validate(cond, m, tolerance="linval")
    tau = r.comparison.channel("tau")
    e = r.condition_model.engine
    assert e.T_tau < e.dt  # the tangent engine model is a static gain at this dt
    assert tau.details["rise_judged"] is False and tau.passed is True
    # JSBSim's steady change against the engine fit's gain (thrust also follows speed: 5 %)
    assert_allclose(tau.details["steady_reference"], e.k_tau * 0.02, rtol=0.05)
    # the A4's spool ramps up at 3.3-3.6 klbf/s: the 10-90 % mean rate lies near it
    assert 2.8e3 < tau.details["rate_reference"] < 3.8e3
    text = describe(r)
    assert "static gain — lag not resolved at dt = 0.004167 s" in text
    assert "T_tau" not in text.split("\n")[1] and "fit 100.0 %" not in text
    d = r.to_dict()
    assert d["engine"]["lag_resolved"] is False
    ramp = d["engine"]["flight_ramp"]
    assert ramp["direction"] == "up"
    assert_allclose(ramp["rate_lbf_s"], tau.details["rate_reference"], rtol=1e-12)
    # the step whose thrust change the ramp covers in one frame: rate · dt / k_tau
    assert_allclose(ramp["one_frame_step"] * e.k_tau / e.dt, ramp["rate_lbf_s"], rtol=1e-12)
    assert 0.0013 < ramp["one_frame_step"] < 0.0019
    assert "a throttle step below 0.0016 completes within one frame" in text
    chans = {ch["name"]: ch for ch in d["channels"]}
    assert chans["u"]["rule"].startswith("part60 2.c.1: airspeed (body-axis u) ±3 kt")
    assert chans["tau"]["rule"].startswith("linval (own): thrust")


@pytest.mark.jsbsim
def test_quick_campaign_throttle_steps_as_docs_say():
    """The numbers docs/validation.md quotes for the quick campaign's throttle steps."""
    from linval.condition import FlightCondition
    from linval.validation.validator import Validator, manoeuvre_from_spec

    v = Validator()
    step = lambda a: manoeuvre_from_spec(  # noqa: E731
        {"input": "epsilon", "shape": "step", "amplitude": a}, 20.0
    )
    a4 = v.validate(FlightCondition("A4", 15000.0, mach=0.7), step(0.02), tolerance="linval")
    tau = a4.comparison.channel("tau")
    assert a4.comparison.verdict == "pass"
    assert tau.measured_text.startswith(
        "steady change (mean over t = 3-4 s) 171.7 lbf (JSBSim) against 168.9 lbf (linear)"
    )
    assert "JSBSim rises in 0.0421 s (10-90 %, mean rate 3.27 klbf/s)" in tau.measured_text
    # the one-frame spike the old peak rule judged: 154 lbf at the step edge
    assert tau.metrics.peak_error == pytest.approx(154.3, abs=0.05)
    assert tau.metrics.t_peak_error == pytest.approx(1.0, abs=1e-9)
    c172 = v.validate(
        FlightCondition("c172p", 4000.0, ktas=100.0, gear="down"), step(0.05), tolerance="linval"
    )
    tau = c172.comparison.channel("tau")
    assert c172.comparison.verdict == "fail" and tau.passed is False
    assert [ch.name for ch in c172.comparison.failures()] == ["tau"]
    # with the propeller-speed engine model the rise time holds (1.92 s against 1.94 s; the
    # first-order lag gave 2.34 s) and the steady change is 3.5 lbf off (the lag: 5.9 lbf)
    assert tau.reason == (
        "steady thrust change: linear 42.99 lbf against JSBSim's 46.52 lbf, an error of 3.539 lbf"
        " beyond the ±2.326 lbf (5 %) allowed"
    )
    assert "linear model rises in 1.92 s" in tau.measured_text
    assert tau.details["steady_window"] == pytest.approx([6.975, 7.967], abs=1e-3)
    # and the campaign's four elevator doublets pass 2.c.10
    for cond in (
        FlightCondition("A4", 15000.0, mach=0.7),
        FlightCondition("c172p", 4000.0, ktas=100.0, gear="down"),
    ):
        for deg in (0.5, 1.0):
            m = manoeuvre_from_spec(
                {
                    "input": "eta",
                    "shape": "doublet",
                    "start": 1.0,
                    "width": 1.0,
                    "amplitude": math.radians(deg),
                },
                20.0,
            )
            c = v.validate(cond, m, tolerance="part60").comparison
            assert (c.test, c.verdict) == ("part60 2.c.10 short period dynamics", "pass")


@pytest.mark.jsbsim
def test_readme_validate_example():
    """README's `linval validate A4 ... --amplitude 0.5deg` output, line by line."""
    from linval.testing import check_case, describe

    r = check_case(
        {
            "aircraft": "A4",
            "altitude": 15000,
            "mach": 0.7,
            "input": "elevator",
            "shape": "doublet",
            "amplitude": "0.5deg",
        }
    )
    lines = describe(r).split("\n")
    assert lines[2] == "test: part60 2.c.10 short period dynamics — verdict: pass"
    rows = {ln.split()[0]: ln.split() for ln in lines[5:14]}
    assert rows["q"][1:5] == ["pass", "0.05115", "deg/s", "±2"]
    assert rows["theta"][1:5] == ["pass", "0.02273", "deg", "±1.5"]
    assert rows["az"][1:5] == ["pass", "0.2328", "ft/s^2", "±3.217"]
    assert rows["u"][1:3] == ["not", "judged"] and rows["u"][5:7] == ["0.1267", "ft/s"]
    assert (
        "  not judged by part60 2.c.10 short period dynamics: u, w, alpha, h, gamma, tau" in lines
    )


@pytest.mark.jsbsim
@pytest.mark.slow
def test_a4_throttle_sweep_thrust_limit_under_linval():
    """Judged by its steady change, the A4's thrust holds to a 6 % step, not 0.5 % (docs)."""
    from linval.condition import FlightCondition
    from linval.validation.sweep import default_amplitudes, geometric_grid
    from linval.validation.validator import Validator

    v = Validator()
    amps = default_amplitudes("epsilon", both_signs=False)
    assert amps == pytest.approx(geometric_grid(0.002, 0.3, 8, False))
    res = v.sweep(
        FlightCondition("A4", 15000.0, mach=0.7), "epsilon", "step", amps, tolerance="linval"
    )
    assert res.limits["tau"].limit == pytest.approx(0.0613, abs=0.0005)
    assert res.limits["u"].limit == pytest.approx(0.1387, abs=0.0005)


@pytest.mark.jsbsim
def test_docs_fit99_failure_example():
    """The pytest-check failure docs/validation.md and README show (fit99, 3° doublet)."""
    from linval.testing import check_case, describe

    r = check_case(
        {
            "aircraft": "A4",
            "altitude": 15000,
            "mach": 0.7,
            "input": "elevator",
            "shape": "doublet",
            "amplitude": "3deg",
            "tolerance": "fit99",
            "outputs": ["q", "theta", "alpha", "az"],
        }
    )
    lines = describe(r).split("\n")
    assert lines[2] == "test: fit99 — verdict: fail"
    assert lines[5].split() == [
        "q",
        "FAIL",
        "-",
        "-",
        "0.9735",
        "deg/s",
        "3.01",
        "0.1714",
        "deg/s",
        "95.3",
        "0.023",
    ]
    assert lines[6].split() == [
        "theta",
        "FAIL",
        "-",
        "-",
        "0.5191",
        "deg",
        "3.28",
        "0.3457",
        "deg",
        "73.8",
        "0.125",
    ]
    assert lines[8].split() == [
        "az",
        "FAIL",
        "-",
        "-",
        "5.613",
        "ft/s^2",
        "3.17",
        "0.9298",
        "ft/s^2",
        "94.8",
        "0.025",
    ]
    assert "      FAIL: fit 95.3 % is below the 99 % required" in lines


def test_pdf_condition_page_prints_the_recorded_verdict():
    from linval.report.text import verdict_lines as _verdict_lines

    nan = float("nan")
    row = {
        "case_id": "abc",
        "kind": "validate",
        "status": "ok",
        "verdict": "fail",
        "test": "linval: part60 2.c.1 power change dynamics plus linval's own rules",
        "manoeuvre_name": "throttle_step",
        "manoeuvre.input": "epsilon",
        "manoeuvre.shape": "step",
        "manoeuvre.amplitude": 0.05,
        "u.pass": True,
        "u.rule": "part60 2.c.1: airspeed (body-axis u) ±3 kt (5.063 ft/s)",
        "u.measured": "peak error 0.5689 ft/s at t = 10.60 s",
        "u.allowed": "±5.063 ft/s",
        "u.reason": nan,
        "u.peak_error": 0.57,
        "tau.pass": False,
        "tau.rule": "linval (own): thrust steady change ±5 %",
        "tau.measured": "steady change 46.52 lbf (JSBSim) against 40.58 lbf (linear)",
        "tau.allowed": "steady change ±2.326 lbf (5 %)",
        "tau.peak_error": 7.2,
        "tau.reason": "steady thrust change: linear 40.58 lbf against JSBSim's 46.52 lbf",
        "w.pass": nan,
        "w.rule": "not judged: ... does not judge body-axis w",
        "w.peak_error": 0.1,
    }
    lines = [ln if isinstance(ln, str) else ln[0] for ln in _verdict_lines([row])]
    text = "\n".join(lines)
    assert "FAIL — linval: part60 2.c.1 power change dynamics" in text
    assert "tau: FAIL — linval (own): thrust steady change ±5 %" in text
    assert "why: steady thrust change: linear 40.58 lbf against JSBSim's 46.52 lbf" in text
    assert "u: pass — part60 2.c.1: airspeed (body-axis u)" in text
    assert "not judged by this test: w" in text
    assert "nan" not in text and "[ok]" not in text


def test_stored_case_view_uses_the_recorded_rule_and_allowed_figure():
    from linval.report.figures.case import case_view_from_store

    t = np.arange(0.0, 5.0, 0.01)
    h = Response(
        t,
        np.array([np.sin(t), 1.1 * np.sin(t), 0.01 * (t > 1)]),
        ("nonlinear.q", "linear.q", "input.eta"),
        ("rad/s", "rad/s", "rad"),
        "case",
    )
    row = {
        "case_id": "x",
        "status": "ok",
        "pass": True,
        "aircraft": "A4",
        "tolerance": "part60",
        "q.pass": True,
        "q.margin": 0.3,
        "q.rule": "part60 2.c.10: pitch rate ±2 deg/s",
        "q.allowed_value": 2.0 * DEG,
        "q.reason": "a reason in words",
    }
    view = case_view_from_store(h, row)
    (q,) = view.channels
    assert q.rule == "part60 2.c.10: pitch rate ±2 deg/s"
    assert_allclose(q.band, 2.0 * DEG)
    assert q.reason == "a reason in words" and q.margin == 0.3


@pytest.mark.jsbsim
def test_a4_doublet_sweep_under_part60_as_written():
    """docs: the A4's doublet holds 2.c.10 to 2.17° (a_z); pitch angle or rate beyond 5°."""
    from linval.condition import FlightCondition
    from linval.validation.sweep import geometric_grid
    from linval.validation.validator import Validator

    res = Validator().sweep(
        FlightCondition("A4", 15000.0, mach=0.7),
        "eta",
        "doublet",
        geometric_grid(math.radians(0.02), math.radians(5.0), 4, False),
    )
    assert math.degrees(res.limits["az"].limit) == pytest.approx(2.172, abs=0.005)
    for ch in ("q", "theta"):  # the pair: one holding suffices
        assert res.limits[ch].bound_positive == "above"  # ≥ the largest amplitude, 5°
        assert math.degrees(res.limits[ch].limit) == pytest.approx(5.0)
    for ch in ("u", "h", "alpha", "gamma", "tau"):
        assert res.limits[ch].bound_positive == "none"  # 2.c.10 does not judge them


def test_phugoid_by_2c9_says_which_damping_alternative_held():
    from linval.judge.modes import estimate_modes

    t = np.arange(0.0, 300.0, 0.05)
    p_lin = complex(-0.006, 0.07)  # a phugoid: 90 s period, ζ 0.086
    p_jsb = complex(-0.0072, 0.0702)  # t½ 17 % shorter, ζ 0.102 (+0.017): only ζ holds
    env = np.exp(p_jsb.real * t)
    y = np.array([env * np.cos(p_jsb.imag * t), env * np.sin(p_jsb.imag * t)])
    ref = Response(t, y, ("u", "theta"), ("ft/s", "rad"), "jsbsim")
    tol = resolve_tolerance(TOLERANCE_SETS["part60"], {"eta"}, 1.0, 1.0)
    (m,) = estimate_modes(ref, [("phugoid", p_lin)], 0.0, tol, judge=tol.judged_modes)
    assert m.passed is True
    assert m.rule == (
        "part60 2.c.9: period ±10 %, and time to half amplitude ±10 % or damping "
        "ratio ±0.02 (the damping-ratio alternative was used)"
    )
    # the short period is not a 2.c.9 row: part60 reports it only
    (s,) = estimate_modes(ref, [("short period", p_lin)], 0.0, tol, judge=tol.judged_modes)
    assert s.passed is None
    assert s.rule == "reported, not judged by part60 2.c.10 short period dynamics"


def test_thrust_step_rule_does_not_judge_a_throttle_pulse():
    t = np.arange(0.0, 20.0 + DT / 2, DT)
    pulse = 50.0 * ((t >= 1.0) & (t < 3.0))
    eps = np.where((t >= 1.0) & (t < 3.0), 0.02, 0.0)
    nl, lin = _pair(t, {"tau": pulse}, {"tau": 0.9 * pulse}, {"epsilon": eps})
    tau = compare(nl, lin, tolerance="linval").channel("tau")
    assert tau.passed is None and tau.tolerance is None
    assert tau.rule == (
        "not judged: linval (own) judges thrust on throttle steps and ramps (a "
        "settled change); this input returns towards trim"
    )


def _pole(period_s: float, zeta: float) -> complex:
    """The upper root of an oscillatory mode of this period and damping ratio."""
    wd = 2 * math.pi / period_s
    wn = wd / math.sqrt(1 - zeta * zeta)
    return complex(-zeta * wn, wd)


@pytest.mark.parametrize("set_name", ["part60", "linval"])
@pytest.mark.parametrize(
    ("mode", "period", "estimated", "ok"),
    [
        # period 3 s: 10 % is 0.3 s, so ±0.5 s (the larger) applies to the Dutch roll
        ("dutch roll", 3.0, 3.45, True),
        ("dutch roll", 3.0, 2.55, True),
        ("dutch roll", 3.0, 3.55, False),
        # period 8 s: 10 % is 0.8 s, larger than 0.5 s, so ±10 % applies
        ("dutch roll", 8.0, 8.75, True),
        ("dutch roll", 8.0, 8.85, False),
        # the phugoid (2.c.9) has no absolute alternative: 3.45 s against 3 s fails
        ("phugoid", 3.0, 3.45, False),
        ("phugoid", 3.0, 3.25, True),
    ],
)
def test_dutch_roll_period_is_the_larger_of_half_a_second_and_ten_percent(
    set_name, mode, period, estimated, ok
):
    """Part 60's Dutch roll: "±0.5 s or ±10 % of period", the less restrictive (issue 16)."""
    from linval.judge.modes import _judge_mode, _mode_rule

    tol = TOLERANCE_SETS[set_name]
    passed, why, _used = _judge_mode(tol, _pole(period, 0.2), _pole(estimated, 0.2), mode)
    assert passed is ok, why
    if not ok:
        bound = "±0.5 s" if mode == "dutch roll" and period == 3.0 else "±10 %"
        assert bound in why[0]
    rule = _mode_rule(tol, mode, "")
    assert ("±0.5 s or ±10 %, the larger" in rule) is (mode == "dutch roll")


@pytest.mark.parametrize(
    ("zeta_est", "ok", "used"),
    [
        (0.20, True, "time to half amplitude holds"),
        # ζ 0.215 at the same frequency: t½ 7 % shorter, ±10 % holds
        (0.215, True, "time to half amplitude holds"),
        # ζ 0.235: t½ 15 % shorter (fails ±10 %), ζ within ±0.02? no (0.035): fails
        (0.235, False, ""),
        # a lightly damped Dutch roll: ζ 0.05 vs 0.065, t½ off by 23 % but ζ within ±0.02
        (0.065, True, "the damping-ratio alternative was used"),
    ],
)
def test_dutch_roll_damping_time_to_half_or_zeta(zeta_est, ok, used):
    """ "±10 % of time to ½ amplitude or ±0.02 damping ratio", either alternative sufficing."""
    from linval.judge.modes import _judge_mode

    tol = TOLERANCE_SETS["part60"]
    zeta_lin = 0.05 if zeta_est == 0.065 else 0.20
    p, q = _pole(3.0, zeta_lin), _pole(3.0, zeta_est)
    passed, why, got = _judge_mode(tol, p, q, "dutch roll")
    assert passed is ok, why
    assert got == used


def test_custom_sets_inherit_the_dutch_roll_period_alternative():
    assert get_tolerance({"based_on": "part60"}).mode_period_abs == {"dutch roll": 0.5}
    assert get_tolerance({"based_on": "fit95"}).mode_period_abs == {}
    assert get_tolerance({"channels": {"q": {"peak_deg": 1.0}}}).mode_period_abs == {}
