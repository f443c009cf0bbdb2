"""The error decomposition: nonlinearity, model error and integration error told apart."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from linval.cli import main
from linval.condition import FlightCondition
from linval.validation.decompose import diagnose, error_model, parts_at, worst
from linval.validation.sweep import default_amplitudes
from linval.validation.validator import Validator, manoeuvre_from_spec

A4 = FlightCondition("A4", 15000.0, mach=0.7)
B737 = FlightCondition("737", 30000.0, mach=0.75)
COOK = FlightCondition("cook_f104", 5000.0, ktas=305.0 / 1.6878099)
C172 = FlightCondition("c172p", 5000.0, ktas=100.0)
DOUBLET = {"input": "eta", "shape": "doublet", "amplitude": math.radians(0.05)}
STEP = {"input": "epsilon", "shape": "step", "amplitude": 0.002}
#: The channels Part 60's tests judge for each input (short period 2.c.10: pitch attitude or
#: rate and normal acceleration; power change 2.c.1: airspeed, altitude and pitch attitude).
JUDGED = {"eta": ("q", "theta", "az"), "epsilon": ("u", "h", "theta")}


# -- the algebra, on signals built from known parts --------------------------------------------
def test_error_model_recovers_known_parts_exactly():
    """y(a, dt) = a y1 + a² y2 + a³ y3 + a c dt against a ŷ1: each part comes back exactly."""
    t = np.linspace(0, 10, 501)
    y1, y2, y3, c = np.sin(t), 0.3 * np.cos(2 * t), -0.05 * t, 0.2 * np.sin(3 * t)
    yhat1 = 0.97 * y1  # a 3 % model error
    dt = 1 / 240

    def flight(a, step):
        return {"x": a * y1 + a * a * y2 + a**3 * y3 + a * c * step}, {"x": a * yhat1}

    a1, a2 = 0.1, 0.2
    em = error_model(
        (a1, flight(a1, dt), flight(-a1, dt)),
        (a2, flight(a2, dt), flight(-a2, dt)),
        (a1, *flight(a1, dt / 2)),
        ["x"],
    )
    np.testing.assert_allclose(em.k_model["x"], y1 - yhat1, atol=1e-12)
    np.testing.assert_allclose(em.k_integration["x"], c * dt, atol=1e-12)
    np.testing.assert_allclose(em.k_cubic["x"], y3, atol=1e-9)
    a = 0.15
    ref, pred = flight(a, dt)
    p = parts_at(em, "x", "-", a, ref["x"], pred["x"], excited=True, failed=False)
    assert p.model == pytest.approx(np.max(np.abs(a * (y1 - yhat1))), rel=1e-9)
    assert p.integration == pytest.approx(np.max(np.abs(a * c * dt)), rel=1e-9)
    assert p.nonlinear == pytest.approx(np.max(np.abs(a * a * y2 + a**3 * y3)), rel=1e-9)
    # the model part is 3 % of y1's peak, the linear peak 0.97 of it: 3.09 % > 3 %
    assert p.diagnosis == "model"


def test_diagnosis_words_and_order():
    assert diagnose(0.01, 0.001, 0.5, 1.0, excited=True, failed=False) == "holds"
    assert diagnose(0.2, 0.001, 0.0, 1.0, excited=True, failed=False) == "nonlinear"
    assert diagnose(0.01, 0.001, 0.0, 1.0, excited=True, failed=True) == "nonlinear"
    assert diagnose(0.5, 0.05, 0.0, 1.0, excited=True, failed=True) == "model"
    assert diagnose(0.5, 0.05, 0.0, 1.0, excited=False, failed=True) == "not excited"
    assert diagnose(0.0, 0.02, 0.0, 1.0, excited=True, failed=False, threshold=0.01) == "model"
    assert worst(["holds", "nonlinear", "not excited"]) == "nonlinear"
    assert worst(["holds", "model"]) == "model"
    assert worst([]) == "not excited"


# -- JSBSim: the bar of the issue ---------------------------------------------------------------
@pytest.fixture(scope="module")
def validator():
    return Validator()


@pytest.mark.jsbsim
@pytest.mark.parametrize("cond", [A4, COOK], ids=["A4", "cook_f104"])
@pytest.mark.parametrize("spec", [DOUBLET, STEP], ids=["doublet", "step"])
def test_small_inputs_hold_and_the_model_part_is_tiny(validator, cond, spec):
    r = validator.validate(cond, manoeuvre_from_spec(spec), decompose=True)
    d = r.decomposition
    for ch in JUDGED[spec["input"]]:
        p = d.channel(ch)
        assert p.diagnosis == "holds", p.line()
        assert p.percent("model") <= 0.3, p.line()  # integration removed
    # the three parts add up to the total error signal
    n = d.time.size
    for ch, sig in d.signals.items():
        total = r.nonlinear[ch][:n] - r.linear[ch][:n]
        np.testing.assert_allclose(
            sig["nonlinear"] + sig["model"] + sig["integration"],
            total,
            rtol=0,
            atol=1e-12 * max(1.0, np.max(np.abs(total))),
        )


@pytest.mark.jsbsim
@pytest.mark.slow
def test_737_holds_at_small_amplitude(validator):
    """The 737 holds too, with the model part ≤ 0.3 % over the record window Part 60's power
    change test judges (5 s before to 15 s after the step). Over the whole 60 s flight it grows
    to 0.8 % in u and 0.6 % in θ — the same at 0.05, 0.1 and 0.2 % steps, so a small real model
    error that shows in the phugoid's phase later on."""
    for spec in (DOUBLET, STEP):
        r = validator.validate(B737, manoeuvre_from_spec(spec), decompose=True)
        for ch in JUDGED[spec["input"]]:
            assert r.decomposition.channel(ch).diagnosis == "holds", ch
            assert r.decomposition.channel(ch).percent("model") <= 0.3, ch
    r = validator.validate(B737, manoeuvre_from_spec(STEP), decompose=True, tolerance="fit90")
    assert 0.5 < r.decomposition.channel("u").percent("model") < 1.2  # whole flight


@pytest.mark.jsbsim
def test_integration_part_is_first_order_in_dt():
    """Halving dt halves the integration part (the Richardson estimate assumes order 1)."""
    m = manoeuvre_from_spec(DOUBLET)
    coarse = Validator().validate(A4, m, decompose=True).decomposition
    fine = Validator(dt=1 / 480, record_every=4).validate(A4, m, decompose=True).decomposition
    for ch in ("q", "theta", "az"):
        ratio = coarse.channel(ch).integration / fine.channel(ch).integration
        assert ratio == pytest.approx(2.0, rel=0.1), ch
        # and the model part does not depend on dt
        assert abs(coarse.channel(ch).model - fine.channel(ch).model) <= (
            0.002 * coarse.channel(ch).linear_peak
        )


@pytest.mark.jsbsim
def test_larger_doublet_is_nonlinear_where_the_theory_says(validator):
    """At 0.5° u and h are mostly second order (26 % and 31 % of their linear peaks), while
    q, θ and a_z hold: the doublet hardly excites u and h linearly."""
    m = manoeuvre_from_spec({**DOUBLET, "amplitude": math.radians(0.5)})
    d = validator.validate(A4, m, decompose=True).decomposition
    for ch in ("u", "h"):
        assert d.channel(ch).diagnosis == "nonlinear"
        assert 15 < d.channel(ch).percent("nonlinear") < 45
    for ch in ("q", "theta", "az"):
        assert d.channel(ch).diagnosis == "holds"


# -- a user's model ------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def a4_model_files(validator, tmp_path_factory):
    """linval's own A4 model as a file, and the same with m_w 30 % too large."""
    from linval.linear.modelfile import save_model

    d = tmp_path_factory.mktemp("models")
    model = validator.prepare(A4).model
    good = save_model(model, d / "a4.toml")
    A = model.A
    A[model.state_index("q"), model.state_index("w")] *= 1.3
    bad = save_model(model.with_matrices(A=A), d / "a4_mw.toml")
    return good, bad


@pytest.mark.jsbsim
def test_wrong_derivative_is_diagnosed_model(validator, a4_model_files):
    good, bad = a4_model_files
    m = manoeuvre_from_spec({**DOUBLET, "amplitude": math.radians(0.1)})
    r = validator.validate(A4, m, model=str(bad), decompose=True)
    assert r.diagnosis == "model"
    for ch in ("alpha", "q", "theta", "az"):  # what m_w moves
        assert r.decomposition.channel(ch).diagnosis == "model"
        assert r.decomposition.channel(ch).percent("model") > 20
    r = validator.validate(A4, m, model=str(good), decompose=True)
    assert r.diagnosis == "holds"
    assert r.condition_model.source == str(good)


@pytest.mark.jsbsim
def test_wrong_derivative_is_flagged_in_a_sweep(validator, a4_model_files):
    good, bad = a4_model_files
    amps = [math.radians(a) for a in (0.05, 0.1, 0.2)]
    amps += [-a for a in amps]
    res = validator.sweep(A4, "eta", "doublet", amps, model=str(bad))
    assert res.model_error["q"] and res.model_error_percent["q"] > 20
    res = validator.sweep(A4, "eta", "doublet", amps, model=str(good))
    assert not any(res.model_error.values())
    # adaptive: ±0.05° (the decomposition), +0.05° at dt/2, ±0.2° (every limit above it); the
    # baselines at dt and dt/2 were flown by the sweep before
    assert res.meta["flights"] == 5


@pytest.mark.jsbsim
def test_c172p_has_no_model_error_with_the_propeller_speed_model(validator):
    """With propeller speed held fixed in the airframe derivatives (the first-order lag) the
    c172p left a 9 % model error in u and 7 % in h at the smallest amplitudes, flagged. The
    propeller-speed engine model (issue 14, in the 6-DoF model) removes it: nothing is flagged,
    u's model error is 2.0 %, h's 0.4 %, and the thrust's under a doublet 2.2 % (15 % without
    the pitch-rate term of the propeller's inflow) — measured at the sweep's smallest
    amplitude, 0.02°."""
    res = validator.sweep(
        C172, "eta", "doublet", default_amplitudes("eta")[:2] + default_amplitudes("eta")[8:10]
    )
    assert not any(res.model_error.values()), res.model_error_percent
    np.testing.assert_allclose(
        [res.model_error_percent[c] for c in ("u", "h", "tau")], [1.98, 0.385, 2.22], atol=0.04
    )


def test_model_file_errors_name_the_valid_names(tmp_path, capsys):
    f = tmp_path / "m.toml"
    # "x" is no state of either axis ("v" was, before the lateral axis made it one)
    f.write_text(
        '[model]\nstates = ["u", "x"]\ninputs = ["eta"]\nA = [[0, 0], [0, 0]]\nB = [[1], [0]]\n'
    )
    rc = main(
        [
            "validate",
            "A4",
            "--altitude",
            "15000",
            "--mach",
            "0.7",
            "--amplitude",
            "0.1deg",
            "--model",
            str(f),
        ]
    )
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1
    assert "unknown state 'x'" in err and "alpha" in err


@pytest.mark.jsbsim
def test_cli_decompose_json_contract(capsys):
    rc = main(
        [
            "validate",
            "A4",
            "--altitude",
            "15000",
            "--mach",
            "0.7",
            "--amplitude",
            "0.05deg",
            "--decompose",
            "--json",
        ]
    )
    d = json.loads(capsys.readouterr().out)
    assert rc == 0 and d["diagnosis"] == "holds"
    for ch in d["channels"]:
        assert set(ch["error_parts"]) == {"nonlinear", "model", "integration"}
        assert ch["diagnosis"] in ("holds", "nonlinear", "model", "not excited")


@pytest.mark.jsbsim
def test_cli_decompose_text_says_each_channel():
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "linval.cli",
            "validate",
            "A4",
            "--altitude",
            "15000",
            "--mach",
            "0.7",
            "--amplitude",
            "0.05deg",
            "--decompose",
        ],
        capture_output=True,
        text=True,
        check=False,
    ).stdout
    assert "error decomposition" in out
    assert any(line.strip().startswith("q: holds — nonlinear") for line in out.splitlines())


@pytest.mark.jsbsim
def test_model_in_a_campaign_and_a_pytest_check(validator, a4_model_files, tmp_path):
    """``model = "FILE.toml"`` (relative to the file) on a campaign matrix and in a check."""
    import shutil

    from linval.campaign.cases import run_case
    from linval.campaign.spec import load_campaign
    from linval.testing import check_case

    _, bad = a4_model_files
    shutil.copy(bad, tmp_path / "mine.toml")
    camp = tmp_path / "c.toml"
    camp.write_text(
        '[campaign]\nname = "m"\n[conditions.c]\naltitude_ft = 15000\nmach = 0.7\n'
        '[manoeuvres.d]\ninput = "elevator"\nshape = "doublet"\n'
        '[[matrix]]\naircraft = ["A4"]\nconditions = ["c"]\nmanoeuvres = ["d"]\n'
        'amplitudes = ["0.1deg"]\nmodel = "mine.toml"\n'
    )
    (case,) = load_campaign(camp).cases
    assert case.content["model"]["file"] == str(tmp_path / "mine.toml")
    out = run_case(case.content, {"validator": validator})
    assert out.status == "ok" and out.summary["model_file"] == str(tmp_path / "mine.toml")
    assert out.summary["q.fit_percent"] < 80  # m_w 30 % off
    r = check_case(
        {
            "aircraft": "A4",
            "altitude": 15000,
            "mach": 0.7,
            "amplitude": "0.1deg",
            "model": "mine.toml",
            "decompose": True,
        },
        file=str(tmp_path / "linval_x.toml"),
    )
    assert r.diagnosis == "model"
