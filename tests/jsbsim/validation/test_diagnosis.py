"""Each diagnosis on an aircraft that shows its cause (linval.validation.diagnosis,
linval.validation.evidence): a table breakpoint at the trim, integration error not yet first
order, an open-loop unstable model, a model error; each by its own evidence."""

import json
import math

import pytest

from linval.cli import main
from linval.condition import FlightCondition
from linval.validation.validator import Validator, manoeuvre_from_spec

F80_KINK = FlightCondition("F80C", 20000.0, mach=0.6)  # the J33 thrust table breaks at M0.6
F80_SMOOTH = FlightCondition("F80C", 21500.0, mach=0.63)
STEP = {"input": "throttle", "shape": "step", "amplitude": 0.005}


@pytest.fixture(scope="module")
def validator():
    return Validator()


def test_a_trim_on_a_breakpoint_is_diagnosed_breakpoint_not_model(validator):
    r = validator.validate(F80_KINK, manoeuvre_from_spec(STEP), decompose=True)
    d = r.decomposition
    assert d.diagnosis == "breakpoint", d.text()
    for ch in ("w", "q", "az"):
        c = d.channel(ch)
        assert c.diagnosis == "breakpoint", c.line()
        per = [c.measured.per_unit[m] for m in sorted(c.measured.per_unit)]
        # per unit amplitude the "model part" is not constant (it grows as the larger steps
        # carry the flight across the breakpoint, away from the side the unforced flight drifts
        # to, whose slopes the model carries), by more than the 10 % a model error may move
        assert 1.1 * per[0] < per[1] and 1.1 * per[1] < per[2], c.line()
        assert "not a model error" in c.evidence
        # the linearisation found the kink too, and the words name its table and a way off it
        assert "IdleThrust" in c.evidence and "mach 0.63" in c.evidence
    w = d.channel("w").measured  # docs/validation.md: 5.3 → 7.8 → 9.4 %, even part a^1.3
    assert [round(100 * w.per_unit[m], 1) for m in sorted(w.per_unit)] == pytest.approx(
        [5.3, 7.8, 9.4], abs=0.35
    )
    assert w.even_order == pytest.approx(1.3, abs=0.1)
    # 0.03 in Mach and 1500 ft away the same step holds
    r = validator.validate(F80_SMOOTH, manoeuvre_from_spec(STEP), decompose=True)
    assert r.decomposition.diagnosis == "holds", r.decomposition.text()
    for ch in ("u", "h", "theta"):  # what 2.c.1 judges (0.5 % with the static-gain τ, before
        # the step's equal-area lag: its ramp shape moves h's model part to 0.94 %)
        assert r.decomposition.channel(ch).percent("model") < 1.0


def test_integration_not_first_order_at_a_coarse_step_is_integration():
    """The J3Cub's real roots near −10 1/s at dt = 1/60 s (λ·dt ≈ −0.2): the q "model part"
    of Richardson on dt, dt/2 falls eightfold with dt/2, dt/4 — JSBSim's, not the model's."""
    v = Validator(dt=1 / 60)
    cond = FlightCondition("J3Cub", 3000.0, mach=0.1)
    m = manoeuvre_from_spec({"input": "eta", "shape": "doublet", "amplitude": math.radians(0.1)})
    d = v.validate(cond, m, decompose=True).decomposition
    q = d.channel("q")
    assert q.diagnosis == "integration", q.line()
    assert q.measured.model > 0.03 and q.measured.model_fine < q.measured.model / 4
    # docs/validation.md: 4.6 % from dt, dt/2; 0.58 % from dt/2, dt/4; ratio 2.7
    assert 100 * q.measured.model == pytest.approx(4.6, abs=0.05)
    assert 100 * q.measured.model_fine == pytest.approx(0.58, abs=0.01)
    assert q.measured.ratio == pytest.approx(2.7, abs=0.05)
    assert not 1.5 <= q.measured.ratio <= 2.67 or q.measured.shrinks_with_dt
    assert d.diagnosis == "integration"
    # at linval's default step the same doublet's q has no model part to speak of
    d = Validator().validate(cond, m, decompose=True).decomposition
    assert d.channel("q").percent("model") < 1.5 and d.channel("q").diagnosis != "integration"


def test_an_unstable_linear_model_is_diagnosed_unstable_and_its_departure_compared(capsys):
    """The Concorde at M0.9 / 30000 ft: the bare airframe's pitch root +0.72 1/s."""
    rc = main(
        [
            "validate", "Concorde", "--altitude", "30000", "--mach", "0.9",
            "--input", "elevator", "--shape", "doublet", "--amplitude", "0.1deg",
            "--decompose", "--json",
        ]
    )  # fmt: skip
    d = json.loads(capsys.readouterr().out)
    assert rc in (0, 1)
    assert d["diagnosis"] == "unstable" and d["diagnosis_whole"] == "unstable"
    q = next(c for c in d["channels"] if c["name"] == "q")
    assert q["diagnosis"] == "unstable"
    dep = q["departure"]
    assert dep["root"][0] == pytest.approx(0.72, abs=0.01)
    assert dep["time_to_double_s"] == pytest.approx(math.log(2) / dep["root"][0])
    assert dep["predicts"] and dep["error_percent"] == pytest.approx(0.52, abs=0.005)
    assert dep["time_to_double_s"] == pytest.approx(0.963, abs=5e-4)  # docs/validation.md
    assert "predicts the departure" in q["evidence"]


def test_a_model_error_is_linear_in_a_and_survives_dt4(validator, tmp_path):
    from linval.linear.modelfile import save_model

    a4 = FlightCondition("A4", 15000.0, mach=0.7)
    model = validator.prepare(a4).model
    A = model.A
    A[model.state_index("q"), model.state_index("w")] *= 1.3
    bad = save_model(model.with_matrices(A=A), tmp_path / "a4_mw.toml")
    m = manoeuvre_from_spec({"input": "eta", "shape": "doublet", "amplitude": math.radians(0.1)})
    r = validator.validate(a4, m, model=str(bad), decompose=True)
    d = r.decomposition
    assert d.diagnosis == "model" and d.diagnosis_whole == "model"
    # part60 passes it: the verdict line says what the pass does not show
    from linval.report.text import describe

    assert r.passed
    text = describe(r).splitlines()
    assert text[0].endswith(": pass")
    assert text[1].startswith("  but: JSBSim's short period") and "not judged by part60" in text[1]
    assert text[2].startswith("  but: the decomposition diagnoses model on u, w, alpha, q")
    good = validator.validate(a4, m)
    assert not describe(good).splitlines()[1].startswith("  but:")
    q = d.channel("q")
    assert q.measured.linear_in_a and q.measured.converged
    per = list(q.measured.per_unit.values())
    assert max(per) / min(per) < 1.02  # the same per unit amplitude at a/4, a/2, a
    assert q.measured.model_fine == pytest.approx(q.measured.model, rel=0.02)
    assert 100 * q.measured.model == pytest.approx(34, abs=0.5)  # docs/validation.md
    assert "linear in a" in q.evidence and "9 more flights" in d.text()
    # the JSON contract: both windows' parts and diagnoses per channel, the case's whole
    js = q.to_dict()
    assert js["diagnosis_whole"] == "model"
    assert set(js["error_parts_percent_whole"]) == {"nonlinear", "model", "integration"}


def test_a_sweep_on_a_breakpoint_flags_no_model_error(validator):
    amps = [0.0025, 0.005, 0.01]
    res = validator.sweep(F80_KINK, "throttle", "step", amps + [-a for a in amps])
    assert not any(res.model_error.values()), res.model_error
    assert res.model_error_percent["w"] > 3  # above the threshold: a candidate, ...
    assert res.diagnosis["w"] == "breakpoint", res.evidence["w"]  # ... which is no model error
    d = res.to_dict()
    assert d["diagnosis"]["w"] == "breakpoint" and "not linear in a" in d["evidence"]["w"]


def test_a_campaign_with_decompose_stores_each_diagnosis(validator, tmp_path):
    from linval.campaign.cases import run_case
    from linval.campaign.spec import load_campaign

    camp = tmp_path / "c.toml"
    camp.write_text(
        '[campaign]\nname = "d"\ndecompose = true\n'
        "[conditions.kink]\naltitude_ft = 20000\nmach = 0.6\n"
        '[manoeuvres.s]\ninput = "throttle"\nshape = "step"\n'
        '[[matrix]]\naircraft = ["F80C"]\nconditions = ["kink"]\nmanoeuvres = ["s"]\n'
        'amplitudes = ["0.5%"]\n'
    )
    (case,) = load_campaign(camp).cases
    assert case.content["decompose"] is True
    out = run_case(case.content, {"validator": validator})
    assert out.status == "ok"
    s = out.summary
    assert s["diagnosis"] == "breakpoint" and s["w.diagnosis"] == "breakpoint"
    assert "not a model error" in s["w.evidence"] and s["w.model_percent"] > 3
    assert s["diagnosis_whole"] in ("breakpoint", "holds", "nonlinear", "integration")
    camp.write_text(camp.read_text().replace("decompose = true", 'decompose = "yes"'))
    from linval.errors import ConfigError

    with pytest.raises(ConfigError, match=r"campaign\.decompose.*true or false"):
        load_campaign(camp)


def test_higher_order_terms_on_a_smooth_turboprop_are_nonlinear_not_model(validator):
    """The OV10 (M0.35, 8000 ft): at 3° of doublet u and thrust carry a "model part" of
    4.5 % from the two largest amplitudes, but per unit amplitude it is 5 → 5.7 → 12 % at
    a/4, a/2, a — it grows like a³ (an a⁵ term), while at 0.1° the model part is 0.01 %."""
    cond = FlightCondition("OV10", 8000.0, mach=0.35)
    big = manoeuvre_from_spec({"input": "eta", "shape": "doublet", "amplitude": math.radians(3)})
    d = validator.validate(cond, big, decompose=True).decomposition
    for ch in ("u", "tau"):
        c = d.channel(ch).whole
        assert c.measured.model > 0.03  # what two amplitudes alone call a model error
        assert c.diagnosis == "nonlinear", c.line()
        assert c.measured.variation_order == pytest.approx(3.0, abs=0.3)
        assert c.measured.even_order == pytest.approx(2.0, abs=0.1)  # smooth, no kink
        assert "higher-order nonlinearity" in c.evidence
    small = manoeuvre_from_spec(
        {"input": "eta", "shape": "doublet", "amplitude": math.radians(0.1)}
    )
    d = validator.validate(cond, small, decompose=True).decomposition
    assert d.diagnosis == "holds" and d.diagnosis_whole == "holds"
    assert d.channel("u").whole.percent("model") < 0.05
