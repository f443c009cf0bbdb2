"""Table breakpoints found where the linearisation is made (issue 28 item 1).

The F80C at M0.6 / 20000 ft sits exactly on its J33 engine's Mach breakpoint (and on the
density-altitude one): the thrust's speed derivative is 1.045 lbf per ft/s above and 0.244
below, which the J33-A-35 XML and FGTurbine's thrust law give independently. A few percent off
(M0.63 / 21500 ft), and the A4 at its usual trim, are smooth.
"""

from __future__ import annotations

import json

import pytest

from linval.condition import FlightCondition

F80C_ON = FlightCondition("F80C", 20000, mach=0.6)
F80C_OFF = FlightCondition("F80C", 21500, mach=0.63)
A4 = FlightCondition("A4", 15000, mach=0.7)
CONTRACT = {"row", "column", "central", "forward", "backward", "relative_difference", "property"}


def _by_entry(found):
    return {(b["row"], b["column"]): b for b in found}


def test_the_f80c_at_m06_sits_on_the_j33_thrust_breakpoint(validator):
    cm = validator.prepare(F80C_ON)
    found = _by_entry(cm.breakpoints)
    # what this trim truly has: the speed column (thrust, and the pitch feel's elevator through
    # the Mach-scheduled gain), the height column through Mach (speed of sound) and density
    # altitude (exactly 20000 ft); ẇ/u and u̇/w break too, by 0.59 % and 0.49 %, below the
    # 1 % a slope jump must reach to be listed (SUSPECT_REL)
    assert set(found) == {
        ("udot", "u"),
        ("qdot", "u"),
        ("udot", "h"),
        ("qdot", "h"),
        ("thrust", "u"),
        ("thrust", "w"),
        ("thrust", "h"),
    }
    t = found[("thrust", "u")]
    # Independent reference: FGTurbine's thrust T = MT·I + MT(1 − I)·M_l·n², with the
    # J33-A-35 tables at 20000 ft (IdleThrust I: 0.0272 at M0.4, 0 at M0.6 and M0.8;
    # MilThrust M_l: 0.506, 0.532, 0.582), MT = 4600 lbf; n² from the trim thrust (I = 0).
    op = cm.op
    mt, mil = 4600.0, 0.532
    n2 = sum(op.controls["thrust_lbf"]) / (mt * mil)
    dm_du = (op.Ue / op.V0) / (op.V0 / op.states["mach"])
    above = mt * n2 * (0.582 - 0.532) / 0.2 * dm_du
    d_idle, d_mil = (0.0 - 0.0272) / 0.2, (0.532 - 0.506) / 0.2
    below = (mt * d_idle * (1 - mil * n2) + mt * d_mil * n2) * dm_du
    assert t["forward"] == pytest.approx(above, rel=2e-3)
    assert t["backward"] == pytest.approx(below, rel=2e-3)
    assert (t["forward"], t["backward"]) == pytest.approx((1.045, 0.2442), abs=5e-4)
    assert t["central"] == pytest.approx(0.5 * (t["forward"] + t["backward"]), rel=1e-6)
    assert t["ratio"] > 0.99  # the slope jump did not shrink with the half step
    assert t["property"].startswith("propulsion/engine[0]/")
    labels = [x["label"] for x in t["tables"]]
    assert "propulsion J33-A-35 MilThrust table" in labels
    assert all(x["property"].startswith("propulsion/") for x in t["tables"])  # engine only
    assert (t["variable"], t["breakpoint"]) == ("velocities/mach", 0.6)
    assert t["value"] == pytest.approx(0.6, abs=1e-12)
    assert t["clear"] == {"mach": 0.63}
    # the airframe's x_u: mostly the thrust kink over the mass (measured 0.84 of it: the
    # Mach-scheduled pitch feel moves the trimmed elevator too, and is named beside it)
    xu = found[("udot", "u")]
    assert "fcs/pitch-feel" in [x["property"] for x in xu["tables"]]
    jump = (t["forward"] - t["backward"]) / op.mass_slug
    assert (xu["forward"] - xu["backward"]) / jump == pytest.approx(0.84, abs=0.02)
    # the height column: Mach and density altitude both on breakpoints, both cleared
    th = found[("thrust", "h")]
    assert {x["variable"] for x in th["tables"]} == {
        "velocities/mach",
        "atmosphere/density-altitude",
    }
    assert th["clear"] == {"mach": 0.63, "altitude_offset_ft": 1000.0}
    # the model keeps the list it was built from; the lateral block adds nothing here
    assert cm.model.condition["breakpoints"] == cm.breakpoints
    assert validator.prepare(F80C_ON, axis="lateral").breakpoints == cm.breakpoints


@pytest.mark.parametrize("cond", [F80C_OFF, A4], ids=["F80C M0.63 21500 ft", "A4 M0.7 15000 ft"])
def test_smooth_trims_list_no_breakpoint(validator, cond):
    assert validator.prepare(cond).breakpoints == []
    assert validator.prepare(cond, axis="lateral").breakpoints == []


def test_the_search_costs_a_few_evaluations_where_smooth(trimmed, monkeypatch):
    """A4: one evaluation of f(x0), and ±h/2 only for the columns whose one-sided differences
    disagree by more than 0.1 % (curvature: u̇/w and ẇ/θ here), which the half step clears."""
    from linval.nonlinear import linearize as lin

    s, op = trimmed(A4)
    calls = []
    real = lin.TrimSnapshot.evaluate

    def counted(self, offsets=None):
        calls.append(dict(offsets or {}))
        return real(self, offsets)

    monkeypatch.setattr(lin.TrimSnapshot, "evaluate", counted)
    model = lin.linearize(s, op)
    assert model.condition["breakpoints"] == []
    central = 2 * 4 + 2  # ± per state, ± the elevator
    assert central < len(calls) <= central + 1 + 2 * 2
    assert calls[0] == {}  # f(x0), once, first


def test_linearize_and_validate_json_carry_the_breakpoints(capsys):
    from linval.cli import main

    args = ["F80C", "--altitude", "20000", "--mach", "0.6"]
    assert main(["linearize", *args, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    found = _by_entry(out["breakpoints"])
    assert ("thrust", "u") in found and all(CONTRACT <= set(b) for b in out["breakpoints"])
    assert found[("thrust", "u")]["property"].startswith("propulsion/engine[0]/")
    assert main(["linearize", *args]) == 0
    text = capsys.readouterr().out
    assert (
        "breakpoint at this trim: thrust/u forward 1.045 vs backward 0.2442 (1.2e+02 %): "
        "propulsion J33-A-35" in text
    )
    assert "a smooth trim nearby: mach 0.63" in text
    rc = main(["validate", *args, "--amplitude", "0.1deg", "--duration", "3", "--json"])
    assert rc in (0, 1)
    v = json.loads(capsys.readouterr().out)
    assert [(b["row"], b["column"]) for b in v["breakpoints"]] == [
        (b["row"], b["column"]) for b in out["breakpoints"]
    ]
    assert main(["linearize", "A4", "--altitude", "15000", "--mach", "0.7", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["breakpoints"] == []
