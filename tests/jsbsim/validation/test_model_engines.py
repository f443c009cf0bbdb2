"""The engine as it sits at the trim, validated (linval.validation.model's engine parts and the
engine models under them): a constant-speed propeller on its pitch stop validated as fixed
pitch, a turbine's throttle step with the equal-area lag of that step, and the cases the engine
does not drive left as they were.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from linval.condition import FlightCondition
from linval.nonlinear.engine.spool import area_lag
from linval.validation.validator import Validator, manoeuvre_from_spec

C182 = FlightCondition("c182", 5000.0, ktas=120.0)
#: A few per cent off the round numbers: the F4N's thrust table has a breakpoint at 20000 ft
#: (/work/shared/JSBSIM_NOTES.md), smooth here.
F4N = FlightCondition("F4N", 21500.0, mach=0.63)


def _step(a: float, duration: float = 20.0):
    return manoeuvre_from_spec({"input": "epsilon", "shape": "step", "amplitude": a}, duration)


def _doublet():
    return manoeuvre_from_spec(
        {"input": "eta", "shape": "doublet", "amplitude": math.radians(0.5)}, 20.0
    )


# -- constant-speed propeller on its stop ---------------------------------------------------------
def test_c182_on_its_maximum_pitch_stop_is_validated_as_fixed_pitch():
    """c182 at 120 KTAS, 5000 ft: the blade on its 31.8° stop (the governor, at advance 0,
    seeks 900 rpm against 1964), so a +1 % throttle step is a fixed-pitch propeller's: thrust
    and u follow the propeller-speed model (measured: steady thrust 6.442 lbf JSBSim against
    6.486 linear, rise 2.06 s both, thrust fit 97.0 %, u fit 95.0 %, u peak error 0.034 ft/s
    of a 0.93 ft/s speed change)."""
    from linval.nonlinear.engine.propeller import propeller_info
    from linval.report.text import describe

    v = Validator()
    r = v.validate(C182, _step(0.01, 60.0), tolerance="linval")
    cm = r.condition_model
    s = v.session("c182")
    # independently: the blade angle JSBSim flies at the trim is the XML's maximum pitch
    info = propeller_info(s, 0)
    assert s.get("propulsion/engine[0]/blade-angle") == info.max_pitch == 31.8
    g = cm.engine.propeller.governors[0]
    assert (g.stop, g.acts, g.rpm_set) == ("maximum", False, 900.0)
    text = describe(r)
    phrase = (
        "constant-speed, on its maximum-pitch stop at the trim (blade angle 31.8° = max; 1964 "
        "rpm, 1064 above the governor's 900 rpm): modelled as fixed pitch"
    )
    engine_line = next(ln for ln in text.split("\n") if ln.startswith("engine model:"))
    assert phrase in engine_line
    e = json.loads(json.dumps(r.to_dict()))["engine"]
    assert e["model"] == "propeller speed" and e["propeller_pitch"] == phrase
    assert e["propeller"]["governors"][0]["blade_deg"] == 31.8
    assert e["equivalent_lag_s"] is None and e["first_order_fit_percent"] is None
    c = r.comparison
    assert c.verdict == "pass"
    tau, u = c.channel("tau"), c.channel("u")
    assert tau.details["steady_reference"] == pytest.approx(6.442, abs=0.002)
    assert tau.details["steady_linear"] == pytest.approx(tau.details["steady_reference"], rel=0.01)
    assert tau.metrics.fit_percent > 96 and u.metrics.fit_percent > 94
    assert u.metrics.peak_error < 0.04  # ft/s, of a 0.93 ft/s speed change
    # the rise is the propeller's (2.06 s), judged and held
    assert tau.details["rise_judged"] and tau.details["rise_reference"] > 1.5
    assert tau.details["rise_linear"] == pytest.approx(tau.details["rise_reference"], rel=0.02)


# -- a turbine's throttle step --------------------------------------------------------------------
@pytest.fixture(scope="module")
def f4n():
    v = Validator()
    base = v.prepare(F4N)
    A0 = base.model.A.copy()
    out = {a: v.validate(F4N, _step(a), tolerance="linval") for a in (0.05, 0.02, -0.05, 0.1)}
    return v, base, A0, out


def _flight_area_lag(r) -> float:
    """The equal-area lag of JSBSim's in-flight thrust after the step, measured here from the
    flight's own record: every recorded sample is the thrust after an odd number of frames
    (the thrust responds within the frame the throttle moves), so the area between the thrust
    and its value 0.5 s on is the midpoint sum of the record."""
    t, y = r.nonlinear.time, r.nonlinear["tau"]
    i = np.flatnonzero(t >= 1.0 - 1e-9)[0]
    j = np.flatnonzero(t <= 1.5 + 1e-9)[-1]
    return float(np.sum(1.0 - y[i : j + 1] / y[j]) * (t[1] - t[0]))


def test_f4n_throttle_step_gets_the_lag_of_its_ramp(f4n):
    """+5 %: the equal-area lag of the spool ramp measured with the airframe frozen (59.9 ms)
    against the same area of the in-flight thrust measured here (60.1 ms), the 63 % time of
    the ramp (75 ms, a ramp reaches 63 % at 1.26 T_eq), a first-order lag's best fit 78.3 %."""
    _, _, _, out = f4n
    r = out[0.05]
    e = r.to_dict()["engine"]
    T_eq, T_flight = e["equivalent_lag_s"], _flight_area_lag(r)
    assert T_eq == pytest.approx(T_flight, rel=0.03)
    assert 0.055 < T_eq < 0.065
    t, y = r.nonlinear.time, r.nonlinear["tau"]
    on = t >= 1.0 - 1e-9
    t63 = t[on][np.argmax(y[on] >= (1 - math.exp(-1)) * y[np.flatnonzero(t <= 1.5)[-1]])] - 1.0
    assert 1.1 * T_eq < t63 < 1.4 * T_eq
    assert 75 < e["first_order_fit_percent"] < 82
    # the spool-rate estimate k|a|/2R of docs/theory.md, with the largest rate: 8 % short
    assert 0.85 < e["equivalent_lag"]["T_spool_rate"] / T_eq < 0.97
    # the linear model's τ now rises, as the equal-area lag: ln 9 · T_eq, judged by linval's
    # rule, and 40 % slower than JSBSim's ramp (95 ms): Cook's τ does not hold for it
    tau = r.comparison.channel("tau")
    assert tau.details["rise_resolved_linear"] and tau.details["rise_judged"]
    assert tau.details["rise_linear"] == pytest.approx(math.log(9) * T_eq, abs=0.0084)
    assert tau.details["rise_reference"] == pytest.approx(0.095, abs=0.005)
    assert tau.passed is False and len(tau.reasons) == 1
    assert tau.reason.startswith("10-90 % rise time: linear 0.134 s against JSBSim's 0.0951 s")
    assert "rate-limited ramp, not a lag" in tau.reason
    assert "Cook's τ does not hold for this step's transient" in tau.reason
    assert tau.rule.startswith("linval (own): thrust")
    # the steady change stays the tangent's: 3.4 % under JSBSim's at +5 %, within ±5 %
    st = tau.details
    assert st["steady_linear"] / st["steady_reference"] - 1 == pytest.approx(-0.034, abs=0.003)
    assert e["description"].startswith(
        "k_tau 14324 lbf (the small-signal fit at a 0.001 throttle step: a static gain at dt"
    )
    assert "Cook's τ is the lag with the spool ramp's area, T_eq 60 ms" in e["description"]
    assert "static gain — lag not resolved" not in e["description"]
    assert e["static_gain"] is False and e["lag_resolved"] is False  # the latter: the tangent's


def test_f4n_step_down_and_a_larger_step_up(f4n):
    """−5 %: faster (the spool runs down 2.8 times faster), T_eq 19.6 ms; +10 %: T_eq 121 ms,
    and the steady change fails ±5 % by the spool's own curvature, which the reason says."""
    _, _, _, out = f4n
    down = out[-0.05].to_dict()["engine"]
    assert down["equivalent_lag_s"] == pytest.approx(_flight_area_lag(out[-0.05]), rel=0.1)
    assert 0.3 < down["equivalent_lag_s"] / out[0.05].to_dict()["engine"]["equivalent_lag_s"]
    assert down["equivalent_lag_s"] < 0.022
    big = out[0.1]
    tau = big.comparison.channel("tau")
    e = big.to_dict()["engine"]
    assert e["equivalent_lag_s"] == pytest.approx(_flight_area_lag(big), rel=0.03)
    assert e["equivalent_lag"]["steady_ratio"] == pytest.approx(1.071, abs=0.005)
    steady = [w for w in tau.reasons if w.startswith("steady thrust change")]
    assert steady and "the engine's own nonlinearity" in steady[0]
    assert "+7.1 % of the tangent k_τ's (thrust grows like N2²" in steady[0]


def test_each_step_keeps_its_own_lag_and_the_condition_model_is_untouched(f4n):
    v, base, A0, out = f4n
    lags = {a: r.to_dict()["engine"]["equivalent_lag_s"] for a, r in out.items()}
    assert lags[0.1] == pytest.approx(2 * lags[0.05], rel=0.02)  # the ramp grows with the step
    assert lags[0.02] < lags[0.05] < lags[0.1]
    # the +5 % case again, after the others: the same lag, the same linear response, bit for bit
    again = v.validate(F4N, _step(0.05), tolerance="linval")
    assert again.to_dict()["engine"]["equivalent_lag_s"] == lags[0.05]
    np.testing.assert_array_equal(again.linear.values, out[0.05].linear.values)
    # the condition's own model (every other case's) is the tangent still
    assert v.prepare(F4N) is base
    np.testing.assert_array_equal(base.model.A, A0)
    assert base.engine.equivalent is None and base.engine.static_gain
    assert set(base.steps) == {round(a, 12) for a in out}


def test_an_elevator_case_is_as_it_was(f4n):
    """After the throttle steps, the F4N's elevator doublet in the same validator: bit-identical
    to a fresh validator's, with the engine's step fields null."""
    v, _, _, _ = f4n
    r = v.validate(F4N, _doublet(), tolerance="part60")
    fresh = Validator().validate(F4N, _doublet(), tolerance="part60")
    np.testing.assert_array_equal(r.linear.values, fresh.linear.values)
    np.testing.assert_array_equal(r.nonlinear.values, fresh.nonlinear.values)
    assert r.to_dict()["channels"] == fresh.to_dict()["channels"]
    e = r.to_dict()["engine"]
    assert e["equivalent_lag_s"] is None and e["first_order_fit_percent"] is None
    assert e["equivalent_lag"] is None and e["propeller_pitch"] is None
    assert r.condition_model is v.prepare(F4N)


def test_the_equivalent_lag_is_the_area_of_the_frozen_record(f4n):
    """The lag the model realises is the area of the spool's record it came from (airframe
    frozen), in the τ row of the case's model, with the tangent gain."""
    _, base, _, out = f4n
    cm = out[0.05].condition_model
    eng = cm.engine.equivalent
    rec = eng.measured
    assert rec.step == 0.05 and area_lag(rec.time, rec.thrust) == eng.T_model
    it, ie = cm.model.state_index("tau"), cm.model.input_index("epsilon")
    assert cm.model.A[it, it] == pytest.approx(-1 / eng.T_model, rel=1e-12)
    gain = lambda m: -m.B[it, ie] / m.A[it, it]  # noqa: E731
    assert gain(cm.model) == pytest.approx(gain(base.model), rel=1e-12)
    assert gain(base.model) == pytest.approx(base.engine.k_tau, rel=1e-12)
