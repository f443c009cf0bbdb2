"""Every output row of the validation model against JSBSim, on elevator and throttle inputs.

An output row ``y = C x + D u`` is a statement about JSBSim that needs no dynamics: applied to
the states JSBSim itself flew, it must give the output JSBSim recorded (to second order in the
perturbation). That checks each row on its own, whatever the accuracy of A and B — the a_z row
once lacked the height column z_h and no test flew a throttle step to look at it. A turbine
(A4) and a piston-propeller aircraft (c172p) are flown, each with both inputs.
"""

import math

import numpy as np
import pytest
from engine_bar import fly_both_axes

from linval.condition import FlightCondition
from linval.validation.validator import Validator, manoeuvre_from_spec

pytestmark = pytest.mark.jsbsim

CONDITIONS = {
    "A4": FlightCondition("A4", 15000.0, mach=0.7),
    "c172p": FlightCondition("c172p", 5000.0, ktas=100.0),
}
MANOEUVRES = {
    "elevator": {"input": "eta", "shape": "doublet", "amplitude": math.radians(0.05)},
    "throttle": {"input": "epsilon", "shape": "step", "amplitude": 0.002},
}
#: At these amplitudes second-order terms are ~0.1 % of each output; measured residuals are
#: 2e-5 … 3e-3 of the output's peak (c172p a_z under the doublet the largest).
ROW_RTOL = 0.006


@pytest.fixture(scope="module")
def validator():
    return Validator()


def _states_from_jsbsim(model, nl):
    """The model's state trajectory as JSBSim flew it (τ from the recorded total thrust).

    With the propeller-speed engine (c172p) the thrust from the engine states is
    ``c_τ · x_e``; only the rpm carries thrust (``c_τ`` of the manifold pressure is 0, and it
    acts on no output), so rpm is recovered from the recorded thrust the same way and the
    manifold pressure, which no output row reads, is set to 0.
    """
    coupling = model.condition.get("atmosphere_coupling", {})
    x = {s: nl[s] for s in ("u", "w", "q", "theta", "h")}
    if "v" in model.states:  # the 6-DoF model of a turning propeller: v = V0 β to first order
        x.update({s: nl[s] for s in ("p", "r", "phi", "psi")}, v=model.condition["V0"] * nl["beta"])
    engine_thrust = nl["tau"] - sum(coupling.get(f"T_{s}", 0.0) * nl[s] for s in ("u", "w", "h"))
    if "tau" in model.states:
        x["tau"] = engine_thrust
    else:
        it = model.output_index("tau")
        c = {s: model.C[it, model.state_index(s)] for s in ("rpm", "map")}
        assert c["map"] == 0.0
        for out in LONGITUDINAL:  # the manifold pressure acts on no output but its own
            if out not in ("map", "tau"):
                assert model.C[model.output_index(out), model.state_index("map")] == 0.0
        x["rpm"] = engine_thrust / c["rpm"]
        x["map"] = np.zeros_like(engine_thrust)
    return (
        np.array([x[s] for s in model.states]),
        np.array([nl[i] if i in nl.names else np.zeros(nl.n) for i in model.inputs]),
    )


#: The output rows checked (the lateral ones of a 6-DoF model are its states but a_y).
LONGITUDINAL = ("u", "w", "alpha", "q", "theta", "h", "gamma", "az")


@pytest.mark.parametrize("aircraft", sorted(CONDITIONS))
@pytest.mark.parametrize("kind", sorted(MANOEUVRES))
def test_output_rows_hold_on_jsbsims_own_states(validator, aircraft, kind):
    cond = CONDITIONS[aircraft]
    model = validator.prepare(cond).model
    # the engine models chosen; the c172p's propeller torque couples the axes (6-DoF)
    extra = {"c172p": {"rpm", "map", "v", "p", "r", "phi", "psi"}}.get(aircraft, {"tau"})
    assert set(model.states) == {"u", "w", "q", "theta", "h"} | extra
    nl = fly_both_axes(validator, cond, MANOEUVRES[kind])
    x, u = _states_from_jsbsim(model, nl)
    for out in LONGITUDINAL:
        k = model.output_index(out)
        y = model.C[k] @ x + model.D[k] @ u
        ref = nl[out]
        assert np.max(np.abs(y - ref)) <= ROW_RTOL * np.max(np.abs(ref)), out


def test_az_needs_the_height_column_under_a_throttle_step(validator):
    """The test above can fail: without z_h the a_z row misses 40 % of a throttle step's a_z."""
    cond = CONDITIONS["A4"]
    model = validator.prepare(cond).model
    nl, _, _ = validator.fly_pair(cond, manoeuvre_from_spec(MANOEUVRES["throttle"]))
    x, u = _states_from_jsbsim(model, nl)
    k = model.output_index("az")
    c = model.C[k].copy()
    c[model.state_index("h")] = 0.0
    miss = np.max(np.abs(c @ x + model.D[k] @ u - nl["az"])) / np.max(np.abs(nl["az"]))
    assert miss > 0.2


def test_az_excludes_the_gravity_gradient(validator):
    """An accelerometer does not feel ∂g/∂h: a_z's height entry is z_h less cos θe ∂g/∂h."""
    cm = validator.prepare(CONDITIONS["A4"])
    model, op = cm.model, cm.op
    coupling = model.condition["atmosphere_coupling"]
    # the gravity gradient of a spherical Earth, −2 g / R, to a few per cent (JSBSim: WGS84)
    assert coupling["g_h"] == pytest.approx(-2 * 32.17 / 20.9e6, rel=0.05)
    k, ih = model.output_index("az"), model.state_index("h")
    assert model.C[k, ih] == pytest.approx(
        coupling["z_h"] - math.cos(op.theta_e) * coupling["g_h"], rel=1e-12
    )


@pytest.mark.slow
@pytest.mark.parametrize(
    "aircraft, altitude, mach",
    [("A4", 15000.0, 0.7), ("787-8", 35000.0, 0.8), ("MD11", 30000.0, 0.8)],
)
def test_az_fit_on_a_small_throttle_step(aircraft, altitude, mach):
    """A 0.2 % throttle step: a_z fits ≥ 95 % (it fitted −23 % on the 787-8 and 74 % on the
    MD11 while the row lacked z_h); u, θ and h ≥ 90 % (the MD11's u is 91 %)."""
    v = Validator()
    r = v.validate(
        FlightCondition(aircraft, altitude, mach=mach), manoeuvre_from_spec(MANOEUVRES["throttle"])
    )
    assert r.comparison.channel("az").metrics.fit_percent >= 95.0
    for ch in ("u", "theta", "h"):
        assert r.comparison.channel(ch).metrics.fit_percent >= 90.0, ch
