"""Issue 14's bar, measured (tests/helpers/engine_bar.py): model error with
JSBSim's integration error extrapolated away, for fixed-pitch propeller aircraft.

linval validates them with the 6-DoF model plus the propeller-speed engine (the propeller's
torque reaction, gyroscopic moment and P-factor couple the axes: a throttle step rolls and
yaws the aeroplane and ``r × I_p Ω`` pitches it). Small elevator doublets and throttle steps
then meet the bar on the c172p and the J3Cub; the longitudinal model alone misses the throttle
step (c172p u 5.8 %, J3Cub u 10 %), and with the propeller's sense set to 0 in JSBSim the
longitudinal model suffices, which shows where the error came from.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from linval.condition import FlightCondition
from tests.helpers.engine_bar import BAR_CHANNELS, odd_errors

#: The issue's bar [%].
BAR_PERCENT = 2.0
C172 = FlightCondition("c172p", 5000, ktas=100)
J3 = FlightCondition("J3Cub", 3000, ktas=65)
C172_95 = FlightCondition("c172p", 5000, ktas=95)
DOUBLET = {"input": "eta", "shape": "doublet", "amplitude": math.radians(0.02)}
STEP = {"input": "epsilon", "shape": "step", "amplitude": 0.005}


def _assert_bar(res):
    worst = {c: res[c]["model"] for c in BAR_CHANNELS}
    assert max(worst.values()) <= BAR_PERCENT, worst


@pytest.mark.slow
@pytest.mark.parametrize("cond", [C172, J3], ids=["c172p", "J3Cub"])
def test_small_elevator_doublet_meets_the_bar(cond):
    """c172p u 1.98 %, h 0.38 %, θ 0.26 %; J3Cub 0.09 / 0.09 / 0.02 % (docs/linearize.md).
    The c172p's u is close to the bar because its drag table has a breakpoint 0.014 ft/s of
    w above the trim (tests/jsbsim/validation/test_model.py); 0.01° doublets stay inside it."""
    res = odd_errors(cond, DOUBLET)
    _assert_bar(res)
    # the extrapolation removed something real: JSBSim's θ error at dt is above dt/2's
    assert res["theta"]["dt"] > res["theta"]["dt/2"]


@pytest.fixture
def no_propeller_torque(monkeypatch):
    """JSBSim with every propeller's sense set to 0: no torque reaction, gyroscopic moment
    or P-factor (FGPropeller multiplies all three by it); thrust is unchanged."""
    from linval.nonlinear import session as S

    load, reload = S.Session._load, S.Session.reload

    def zero(self):
        for i in range(self.n_engines):
            if self.has(f"propulsion/engine[{i}]/propeller-sense"):
                self.fdm[f"propulsion/engine[{i}]/propeller-sense"] = 0.0

    def _load(self, xml):
        load(self, xml)
        zero(self)

    def _reload(self):
        reload(self)
        zero(self)

    monkeypatch.setattr(S.Session, "_load", _load)
    monkeypatch.setattr(S.Session, "reload", _reload)


@pytest.mark.slow
@pytest.mark.parametrize("cond", [C172, J3], ids=["c172p", "J3Cub"])
def test_throttle_step_meets_the_bar_without_propeller_torque(cond, no_propeller_torque):
    """Nothing couples, so linval's model is the longitudinal one (docs: c172p 0.20 / 0.08 /
    0.14 %, J3Cub 0.15 / 0.03 / 0.05 %)."""
    from linval.validation.validator import Validator

    assert "p" not in Validator().prepare(cond).model.states
    res = odd_errors(cond, STEP)
    _assert_bar(res)
    np.testing.assert_allclose(
        [res[c]["model"] for c in BAR_CHANNELS], TORQUE_OFF[cond.aircraft], atol=0.05
    )


@pytest.fixture
def longitudinal_only(monkeypatch):
    """linval's validation with the longitudinal model alone (the torque coupling ignored)."""
    from linval.nonlinear.engine import model as engine

    monkeypatch.setattr(engine, "torque_couples_axes", lambda session, eng: False)


@pytest.mark.slow
@pytest.mark.parametrize("cond", [C172, J3], ids=["c172p", "J3Cub"])
def test_throttle_step_with_propeller_torque_meets_the_bar(cond):
    """The 6-DoF model with the engine's lateral rows and the heading's Coriolis column: c172p
    u 0.29 %, J3Cub u 0.17 % (docs/linearize.md); the longitudinal model missed with 5.8 % and
    10.1 %."""
    from linval.validation.validator import Validator

    assert "p" in Validator().prepare(cond).model.states  # chosen automatically
    res = odd_errors(cond, STEP)
    _assert_bar(res)
    np.testing.assert_allclose(
        [res[c]["model"] for c in BAR_CHANNELS],
        {"c172p": [0.29, 0.11, 0.25], "J3Cub": [0.17, 0.15, 0.21]}[cond.aircraft],
        atol=0.05,
    )


@pytest.mark.slow
@pytest.mark.parametrize("cond", [C172, J3], ids=["c172p", "J3Cub"])
def test_longitudinal_model_misses_the_throttle_step(cond, longitudinal_only):
    """Without the lateral states the torque coupling is missing: the bar fails on u."""
    from linval.validation.validator import Validator

    assert "p" not in Validator().prepare(cond).model.states
    res = odd_errors(cond, STEP)
    np.testing.assert_allclose(
        [res[c]["model"] for c in BAR_CHANNELS],
        {"c172p": [5.77, 1.25, 1.41], "J3Cub": [10.1, 1.64, 2.71]}[cond.aircraft],
        rtol=0.03,
    )
    assert res["u"]["model"] > 2 * BAR_PERCENT


@pytest.fixture
def no_heading_column(monkeypatch):
    """linval's 6-DoF model with the heading column of the dynamic rows zeroed (the Coriolis
    terms the rotating Earth adds)."""
    from linval.nonlinear import lateral

    keep = lateral.linearize_axis

    def without(*args, **kwargs):
        m = keep(*args, **kwargs)
        if "psi" not in m.states:
            return m
        A = m.A
        A[[m.state_index(s) for s in ("u", "w", "q", "v", "p", "r")], m.state_index("psi")] = 0
        return m.with_matrices(A=A)

    monkeypatch.setattr(lateral, "linearize_axis", without)


@pytest.mark.slow
@pytest.mark.parametrize("cond", [C172, J3], ids=["c172p", "J3Cub"])
def test_throttle_step_needs_the_heading_column(cond, no_heading_column):
    """docs/linearize.md: without the Coriolis column u kept 1.27 % (c172p) and 0.88 %
    (J3Cub), growing over the minute the propeller's torque turns the aeroplane."""
    res = odd_errors(cond, STEP)
    assert res["u"]["model"] == pytest.approx(
        {"c172p": 1.27, "J3Cub": 0.88}[cond.aircraft], abs=0.05
    )


#: docs/linearize.md's table: model error of u, h, θ [%] (odd part, dt → 0), measured.
DOUBLET_05 = {**DOUBLET, "amplitude": math.radians(0.05)}
TABLE = {
    ("c172p", "doublet 0.02"): (C172, DOUBLET, (1.98, 0.38, 0.26)),
    ("c172p", "doublet 0.05"): (C172, DOUBLET_05, (3.48, 0.71, 0.43)),
    ("J3Cub", "doublet 0.02"): (J3, DOUBLET, (0.09, 0.09, 0.02)),
    ("J3Cub", "doublet 0.05"): (J3, DOUBLET_05, (0.08, 0.05, 0.02)),
    # between two rows of the c172p's CDwbh table the amplitude dependence goes
    ("c172p 95 KTAS", "doublet 0.02"): (C172_95, DOUBLET, (0.36, 0.08, 0.03)),
    ("c172p 95 KTAS", "doublet 0.05"): (C172_95, DOUBLET_05, (0.20, 0.03, 0.02)),
}
TORQUE_OFF = {"c172p": (0.20, 0.08, 0.14), "J3Cub": (0.15, 0.03, 0.05)}


@pytest.mark.slow
@pytest.mark.parametrize("row", sorted(TABLE), ids=lambda r: " ".join(r))
def test_docs_table_rows(row):
    cond, spec, expect = TABLE[row]
    res = odd_errors(cond, spec)
    np.testing.assert_allclose([res[c]["model"] for c in BAR_CHANNELS], expect, atol=0.05)


@pytest.mark.slow
@pytest.mark.parametrize("cond", [C172, J3], ids=["c172p", "J3Cub"])
def test_phugoid_from_jsbsim_matches_the_linear_one(cond):
    """Part 60 2.c.9: ±0.02 damping ratio and ±10 % period (the issue measured 0.097 against
    0.129 on the c172p with the first-order lag)."""
    from linval.validation.validator import Validator, manoeuvre_from_spec

    r = Validator().validate(cond, manoeuvre_from_spec(STEP))
    m = next(m for m in r.comparison.modes if m.name == "phugoid")
    assert abs(m.zeta_nonlinear - m.zeta_linear) <= 0.02
    assert abs(m.period_nonlinear / m.period_linear - 1) <= 0.10


@pytest.mark.slow
def test_thrust_output_follows_jsbsim_in_flight():
    """docs/linearize.md: the engine model's thrust agrees with JSBSim's to 0.3 % in flight
    (c172p throttle step, odd part, integration error extrapolated away)."""
    res = odd_errors(C172, STEP, channels=("tau",))
    assert res["tau"]["model"] < 0.5
