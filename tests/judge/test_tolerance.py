"""Verdicts with their reasons (linval.judge.tolerance): Part 60 as written,
linval's own rules, thrust on steps, tolerance files, a rule's record window.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from linval.errors import ConfigError
from linval.judge.compare import compare
from linval.judge.sets import TOLERANCE_SETS, get_tolerance
from linval.judge.tolerance import ChannelTolerance, resolve_tolerance, step_facts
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


def test_custom_sets_inherit_the_dutch_roll_period_alternative():
    assert get_tolerance({"based_on": "part60"}).mode_period_abs == {"dutch roll": 0.5}
    assert get_tolerance({"based_on": "fit95"}).mode_period_abs == {}
    assert get_tolerance({"channels": {"q": {"peak_deg": 1.0}}}).mode_period_abs == {}


def test_tolerance_files_and_errors(tmp_path):
    f = tmp_path / "mine.toml"
    f.write_text('based_on = "part60"\n[channels.q]\npeak_deg = 1.0\n')
    tol = get_tolerance(str(f))
    assert tol.name == "mine" and tol.channels["q"] == ChannelTolerance(peak=1.0 * DEG)
    assert tol.channels["theta"].peak == pytest.approx(1.5 * DEG)  # inherited
    f.write_text("[channels.q]\npeak_dge = 1.0\n")
    with pytest.raises(ConfigError, match=r"mine.toml: channels.q.peak_dge: .*peak_deg"):
        get_tolerance(str(f))
    with pytest.raises(ConfigError, match="did you mean 'part60'"):
        get_tolerance("part6")


@pytest.mark.parametrize(
    "window",
    [
        (1.0, 2.0),
        (0.995 + 1e-10, 1.005 - 1e-10),
        (0.5, 0.5),
        (1.0049, 1.0051),
        (4.0, 9.0),
        (7.0, 9.0),
        (-3.0, 0.3),
        (2.0, 1.0),
        None,
    ],
)
def test_a_rules_record_window_is_the_samples_its_time_mask_selects(window):
    """The windowed peak error reads samples i0..i1-1, found by bisection: the same samples as
    (t >= w0 - 1e-9) & (t <= w1 + 1e-9) on a record grid (edges within rounding, empty and
    out-of-record windows included), and the same peak error, time and basis."""
    from linval.judge.metrics import channel_metrics
    from linval.judge.tolerance import ChannelTolerance, _window_range

    t = np.arange(501) * 0.01  # 0 .. 5 s, with the grid's rounding
    rng = np.random.default_rng(3)
    y, yhat = rng.normal(size=t.size), rng.normal(size=t.size)
    i0, i1 = _window_range(t, window)
    if window is None:
        mask = np.ones(t.size, bool)
    else:
        mask = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
    assert np.array_equal(np.flatnonzero(mask), np.arange(i0, i1))
    m = channel_metrics("q", "rad/s", t, y, yhat)
    j = ChannelTolerance(peak=1.0, window=window).judge(t, y, yhat, m)
    e = np.abs(yhat - y)
    k = int(np.argmax(np.where(mask, e, -1.0)))
    assert j.measured == e[k]
    assert f"t = {t[k]:.2f} s" in j.measured_text
    assert j.passed is bool(e[k] <= 1.0)
    rel = ChannelTolerance(relative=0.5, window=window).judge(t, y, yhat, m)
    assert rel.allowed == (0.5 * np.max(np.abs(y[mask])) if mask.any() else 0.0)


def _synthetic(err_p_deg_s: float, peak_p_deg_s: float):
    """An aileron doublet's reference and a prediction whose roll rate is off by a given peak
    error [deg/s] (everything else exact)."""
    from linval.response import CHANNEL_UNITS, Response

    t = np.arange(0, 10, 0.01)
    xi = np.where((t >= 1) & (t < 2), 0.01, 0.0) - np.where((t >= 2) & (t < 3), 0.01, 0.0)
    p = math.radians(peak_p_deg_s) * np.sin(np.pi * np.clip(t - 1, 0, 2) / 2)
    names = ("p", "phi", "xi")
    ref = Response(
        t,
        np.array([p, np.cumsum(p) * 0.01, xi]),
        names,
        tuple(CHANNEL_UNITS[n] for n in names),
        "jsbsim",
    )
    bump = math.radians(err_p_deg_s) * np.exp(-((t - 2) ** 2) / 0.01)
    pred = Response(
        t,
        np.array([p + bump, np.cumsum(p) * 0.01, xi]),
        names,
        tuple(CHANNEL_UNITS[n] for n in names),
        "linear",
    )
    return ref, pred


def test_part60_roll_rate_is_the_less_restrictive_of_its_two_bounds():
    """Roll response: ±2°/s or ±10 % of the peak. A 2.5°/s error on a 30°/s roll passes (10 %
    allows 3°/s), on a 10°/s roll it fails (both bounds exceeded)."""
    from linval.judge.compare import compare

    ref, pred = _synthetic(2.5, 30.0)
    c = compare(ref, pred, channels=["p", "phi"], tolerance="part60")
    assert "roll response" in c.tolerance.test
    assert next(r for r in c.channels if r.name == "p").passed is True
    ref, pred = _synthetic(2.5, 10.0)
    c = compare(ref, pred, channels=["p", "phi"], tolerance="part60")
    assert next(r for r in c.channels if r.name == "p").passed is False
