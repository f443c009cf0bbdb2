"""One validation case end to end on real JSBSim aircraft."""

import json
import math

import numpy as np
import pytest

from linval.campaign.cases import run_case
from linval.cli import main
from linval.condition import FlightCondition
from linval.validation.validator import Validator, manoeuvre_from_spec

pytestmark = pytest.mark.jsbsim

A4 = FlightCondition("A4", 15000.0, mach=0.7)
#: At 0.05° the nonlinear terms are ~0.1 % of the response; what remains is JSBSim's
#: integration error at dt = 1/240 s (~1.7 % in q, first order in dt): "a few per cent".
SMALL_AMPLITUDE_RTOL = 0.03


@pytest.fixture(scope="module")
def validator():
    return Validator()


def _doublet(deg, duration=20.0):
    return manoeuvre_from_spec(
        {"input": "eta", "shape": "doublet", "amplitude": math.radians(deg)}, duration
    )


def test_small_doublet_agrees_to_a_few_percent(validator):
    r = validator.validate(A4, _doublet(0.05))
    for ch in ("q", "theta", "alpha", "az"):
        m = r.comparison.channel(ch).metrics
        assert m.peak_error <= SMALL_AMPLITUDE_RTOL * abs(m.peak_reference), ch
    assert r.passed
    # the recorded surface moved by exactly the requested radians
    assert np.max(np.abs(r.nonlinear["eta"])) == pytest.approx(math.radians(0.05), rel=1e-9)
    # the short period estimated from JSBSim's free response matches the linear eigenvalue
    sp = [m for m in r.comparison.modes if m.name == "short period"]
    assert sp and sp[0].wn_nonlinear == pytest.approx(sp[0].wn_linear, rel=0.02)


def test_even_part_is_quadratic_and_odd_part_is_linear(validator):
    """y(+a) + y(−a) holds only the nonlinearity: it must scale like a².

    Below ~0.5° of elevator the A4 stays between its aerodynamic tables' breakpoints, so the
    nonlinearity is analytic and the even part quadruples exactly when a doubles; integration
    error, being linear in a, cancels in the sum.
    """
    even = {}
    for a in (0.05, 0.1):
        rp, rm = validator.validate(A4, _doublet(a)), validator.validate(A4, _doublet(-a))
        even[a] = np.max(np.abs(rp.nonlinear["q"] + rm.nonlinear["q"])) / 2
        odd = (rp.nonlinear["q"] - rm.nonlinear["q"]) / 2
        mismatch = np.max(np.abs(odd - rp.linear["q"])) / np.max(np.abs(rp.linear["q"]))
        assert mismatch < SMALL_AMPLITUDE_RTOL
    assert math.log(even[0.1] / even[0.05], 2) == pytest.approx(2.0, abs=0.02)


def test_large_input_is_reported_out_of_envelope_not_a_crash():
    out = run_case(
        {
            "aircraft": "c172p",
            "condition": {"altitude_ft": 3000.0, "ktas": 100.0},
            "manoeuvre": {"input": "eta", "shape": "step", "amplitude": -0.35},
            "duration": 30.0,
        },
        {},
    )
    assert out.status == "out-of-envelope", out.error
    assert "at t = " in out.error
    assert out.histories is not None


def test_untrimmable_case_fails_with_reason():
    out = run_case(
        {
            "aircraft": "c172p",
            "condition": {"altitude_ft": 3000.0, "ktas": 300.0},
            "manoeuvre": {"input": "eta", "shape": "doublet", "amplitude": 0.001},
        },
        {},
    )
    assert out.status == "failed" and "trim" in out.error.lower()
    assert "udot" in out.error  # the residuals are named


def test_validate_json_contract(capsys):
    rc = main(
        [
            "validate",
            "A4",
            "--altitude",
            "15000",
            "--mach",
            "0.7",
            "--input",
            "elevator",
            "--shape",
            "doublet",
            "--amplitude",
            "0.1deg",
            "--json",
        ]
    )
    d = json.loads(capsys.readouterr().out)
    assert rc == 0 and d["pass"] is True
    assert set(d) >= {"case", "channels", "pass"}
    ch = {c["name"]: c for c in d["channels"]}
    assert set(ch["q"]) >= {"name", "unit", "peak_error", "rms_error", "fit_percent", "tic", "pass"}
    assert ch["q"]["unit"] == "rad/s" and ch["q"]["fit_percent"] > 95


def test_cli_errors_are_one_line(capsys):
    rc = main(["validate", "A44", "--altitude", "15000", "--mach", "0.7", "--amplitude", "0.1deg"])
    err = capsys.readouterr().err
    assert rc == 2 and "A4" in err and "Traceback" not in err


def test_recording_every_second_step_samples_the_same_flight():
    """Decimated recording (the default, 120 Hz) reads the very same JSBSim trajectory."""
    from linval.nonlinear.fly import fly
    from linval.nonlinear.session import Session
    from linval.nonlinear.trim import trim

    s = Session("A4")
    op = trim(s, A4)
    man = _doublet(0.5, duration=4.0)
    full = fly(s, op, man)
    half = fly(s, op, man, record_dt=2 * s.dt)
    assert half.n == (full.n - 1) // 2 + 1
    for ch in ("u", "w", "q", "theta", "h", "eta", "tau"):
        np.testing.assert_array_equal(half[ch], full[ch][::2], err_msg=ch)


def test_linear_side_is_flown_at_the_integration_step(validator):
    """The linear model runs at dt and is sampled at the recording step: for a doublet whose
    edges lie on the recording grid it equals a simulation at the recording step."""
    from linval.linear.simulate import simulate

    r = validator.validate(A4, _doublet(0.1))
    cm = r.condition_model
    coarse = simulate(cm.model, r.linear.time, {"eta": r.nonlinear["eta"]})
    np.testing.assert_allclose(
        r.linear["q"], coarse["q"], rtol=0, atol=1e-9 * np.max(np.abs(coarse["q"]))
    )


def test_resolved_tolerance_is_kept_per_set_inputs_and_timing_and_equals_a_fresh_one():
    """The validator keeps a tolerance resolved for a manoeuvre; what it keeps is what a
    fresh resolution gives, for a shipped name, a set object and a table, and another
    manoeuvre timing or another table content resolves again."""
    from linval.judge.sets import TOLERANCE_SETS, get_tolerance
    from linval.validation.validator import effective_tolerance

    v = Validator()
    table = {"name": "mine", "based_on": "part60", "channels": {"q": {"peak_deg": 1.0}}}
    early = manoeuvre_from_spec(
        {"input": "eta", "shape": "doublet", "amplitude": 0.01, "start": 1.0}, 20.0
    )
    late = manoeuvre_from_spec(
        {"input": "eta", "shape": "doublet", "amplitude": 0.02, "start": 3.0}, 20.0
    )
    thr = manoeuvre_from_spec(
        {"input": "epsilon", "shape": "step", "amplitude": 0.01, "start": 1.0}, 20.0
    )
    for spec in ("part60", None, TOLERANCE_SETS["linval"], table):
        for m in (early, late, thr):
            got = v._tolerance(spec, set(m.inputs), m)
            assert got == effective_tolerance(get_tolerance(spec), set(m.inputs), m)
            assert v._tolerance(spec, set(m.inputs), m) is got  # kept
    p60 = [v._tolerance("part60", set(m.inputs), m) for m in (early, late, thr)]
    assert (p60[0].channels["q"].t_on, p60[1].channels["q"].t_on) == (1.0, 3.0)  # timed
    assert set(p60[2].channels) != set(p60[0].channels)  # the power-change test
    other = {**table, "channels": {"q": {"peak_deg": 2.0}}}
    assert v._tolerance(other, {"eta"}, early).channels["q"].peak == pytest.approx(
        2 * v._tolerance(table, {"eta"}, early).channels["q"].peak
    )
