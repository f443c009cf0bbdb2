"""The tolerance rules on real flights: the A4's throttle steps and sweeps, and
the figures the README and docs quote.
"""

import math

import pytest
from numpy.testing import assert_allclose


def test_a4_throttle_step_power_change_and_thrust(capsys):
    from linval.condition import FlightCondition
    from linval.report.text import describe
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
    assert e.T_tau < e.dt  # the tangent engine model is a static gain at this dt ...
    # ... but this step's model has the equal-area lag of its spool ramp (26 ms), whose rise
    # linval's rule now judges: 0.0574 s against JSBSim's 0.0421 s, beyond ±0.0084 s
    assert e.equivalent is not None and e.equivalent.step == 0.02
    assert_allclose(e.realised_T_tau, 0.026, atol=0.001)
    assert tau.details["rise_judged"] is True and tau.passed is False
    assert tau.reason.startswith(
        "10-90 % rise time: linear 0.0574 s against JSBSim's 0.0421 s, beyond the ±0.00841 s"
    )
    assert "Cook's τ does not hold for this step's transient" in tau.reason
    # JSBSim's steady change against the engine fit's gain (thrust also follows speed: 5 %)
    assert_allclose(tau.details["steady_reference"], e.k_tau * 0.02, rtol=0.05)
    # the A4's spool ramps up at 3.3-3.6 klbf/s: the 10-90 % mean rate lies near it
    assert 2.8e3 < tau.details["rate_reference"] < 3.8e3
    text = describe(r)
    engine_line = next(ln for ln in text.split("\n") if ln.startswith("engine model:"))
    assert "the small-signal fit at a 0.001 throttle step: a static gain at dt" in engine_line
    assert "Cook's τ is the lag with the spool ramp's area, T_eq 26 ms" in engine_line
    d = r.to_dict()
    assert d["engine"]["lag_resolved"] is False  # the small-signal fit's, as before
    assert_allclose(d["engine"]["equivalent_lag_s"], e.realised_T_tau, rtol=1e-12)
    assert 75 < d["engine"]["first_order_fit_percent"] < 85  # 79.5 %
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
    # a step whose ramp ends within a frame keeps the static gain, and every display says so
    r = v.validate(
        cond,
        manoeuvre_from_spec({"input": "epsilon", "shape": "step", "amplitude": 0.001}, 20.0),
        tolerance="linval",
    )
    tau = r.comparison.channel("tau")
    assert r.condition_model.engine.static_gain
    assert tau.details["rise_judged"] is False and tau.passed is True
    text = describe(r)
    assert "static gain — lag not resolved at dt = 0.004167 s" in text
    assert "T_tau" not in text.split("\n")[1] and "fit 100.0 %" not in text
    assert "spool ramp ends within a frame" in text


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
    # the steady change holds (1.6 %); the rise of the step's equal-area lag does not
    assert a4.comparison.verdict == "fail"
    assert [ch.name for ch in a4.comparison.failures()] == ["tau"]
    assert tau.measured_text.startswith(
        "steady change (mean over t = 3-4 s) 171.7 lbf (JSBSim) against 168.9 lbf (linear)"
    )
    assert "JSBSim rises in 0.0421 s (10-90 %, mean rate 3.27 klbf/s)" in tau.measured_text
    assert "linear model rises in 0.0574 s" in tau.measured_text
    # the one-frame spike the old peak rule judged, 154 lbf at the step edge with the static
    # gain, is 24.6 lbf with the step's lag (early in the ramp, where the lag leads it)
    assert tau.metrics.peak_error == pytest.approx(24.64, abs=0.05)
    assert 1.0 <= tau.metrics.t_peak_error < 1.05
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


def test_readme_validate_example():
    """README's `linval validate A4 ... --amplitude 0.5deg` output, line by line."""
    from linval.report.text import describe
    from linval.testing import check_case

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


@pytest.mark.slow
def test_a4_throttle_sweep_thrust_limit_under_linval():
    """Judged by its steady change and, with each step's equal-area lag, its rise, the A4's
    thrust holds to a 1.1 % step (its steady change alone held to 6 %; the peak error at the
    step edge failed beyond 0.5 %) (docs)."""
    from linval.condition import FlightCondition
    from linval.validation.sweep import default_amplitudes, geometric_grid
    from linval.validation.validator import Validator

    v = Validator()
    amps = default_amplitudes("epsilon", both_signs=False)
    assert amps == pytest.approx(geometric_grid(0.002, 0.3, 8, False))
    res = v.sweep(
        FlightCondition("A4", 15000.0, mach=0.7), "epsilon", "step", amps, tolerance="linval"
    )
    assert res.limits["tau"].limit == pytest.approx(0.0111, abs=0.0005)
    assert res.limits["u"].limit == pytest.approx(0.1326, abs=0.0005)


def test_docs_fit99_failure_example():
    """The pytest-check failure docs/validation.md and README show (fit99, 3° doublet)."""
    from linval.report.text import describe
    from linval.testing import check_case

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
