"""Augmentation (docs/theory.md §2): original transfer functions unchanged,
composability; the realised engine states.
"""

from __future__ import annotations

import itertools
import math

import control
import numpy as np
import pytest
from numpy.testing import assert_allclose

from linval.errors import ModelError
from linval.linear import augment
from linval.linear.augment import add_engine_states, add_height
from linval.linear.derivatives import from_american, from_concise
from linval.linear.model import LinearModel

#: Frequency responses of equivalent realisations agree to rounding of 5-7th order solves.
RTOL = 1e-9

#: Test points in the s-plane [1/s]: slow, short-period, fast and off-axis.
S = np.array([0.05j, 0.02 + 0.3j, 2.2j, -0.3 + 1.0j, 5.0 + 7.0j])

V0 = 305.0
F104 = dict(
    x_u=-0.0352,
    x_w=32.6342 / V0,
    x_theta=-32.2,
    z_u=-7.016e-4 * V0,
    z_w=-0.44,
    z_q=V0,
    m_u=1.198e-4,
    m_w=-4.6829 / V0,
    m_q=-0.4498,
    z_eta=-0.0725 * V0,
    m_eta=-4.658,
    x_tau=1 / 500.0,
    z_tau=-0.1 / 500.0,
    m_tau=2e-5,
)


def G(model: LinearModel, out: str, inp: str) -> np.ndarray:
    """Frequency response of one channel, straight from the matrices (independent of tf())."""
    i, j = model.output_index(out), model.input_index(inp)
    n = len(model.states)
    return np.array(
        [
            (model.C[i] @ np.linalg.solve(s * np.eye(n) - model.A, model.B[:, j]) + model.D[i, j])
            for s in S
        ]
    )


@pytest.fixture()
def base():
    return from_concise(F104, V0=V0, inputs=("eta", "tau"), name="F-104")


def test_alpha_for_w_scales_w_and_leaves_the_rest(base):
    m = augment.alpha_for_w(base)
    assert m.states == ("u", "alpha", "q", "theta") and m.outputs == m.states
    for out in ("u", "q", "theta"):
        for inp in ("eta", "tau"):
            assert_allclose(G(m, out, inp), G(base, out, inp), rtol=RTOL)
    assert_allclose(G(m, "alpha", "eta"), G(base, "w", "eta") / V0, rtol=RTOL)
    assert m.units["alpha"] == "rad"


def test_alpha_with_trim_incidence_is_the_linearised_arctangent(base):
    ae = math.radians(6.0)
    cond = {**base.condition, "alpha_e": ae}
    m = augment.alpha_for_w(base.replace(condition=cond))
    # α = atan(W/U) − αe; its gradient in (u, w) at (Ue, We)
    Ue, We = V0 * math.cos(ae), V0 * math.sin(ae)
    da_du, da_dw = -We / V0**2, Ue / V0**2
    ref = da_du * G(base, "u", "eta") + da_dw * G(base, "w", "eta")
    assert_allclose(G(m, "alpha", "eta"), ref, rtol=RTOL)


@pytest.mark.parametrize("state", ["w", "alpha"])
@pytest.mark.parametrize("te_deg, ae_deg", [(0.0, 0.0), (5.0, 3.0)])
def test_height_row_is_the_gradient_of_the_nonlinear_climb_rate(base, state, te_deg, ae_deg):
    te, ae = math.radians(te_deg), math.radians(ae_deg)
    m0 = base if state == "w" else augment.alpha_for_w(base, alpha_e=ae)
    m = augment.add_height(m0, theta_e=te, alpha_e=ae)
    Ue, We = V0 * math.cos(ae), V0 * math.sin(ae)

    def hdot(u, x, th):  # ḣ = U sin θ − W cos θ, with x = w or α
        U = Ue + u
        W = We + x if state == "w" else U * math.tan(ae + x)
        return U * math.sin(te + th) - W * math.cos(te + th)

    eps = 1e-6
    grad = [
        (hdot(eps, 0, 0) - hdot(-eps, 0, 0)) / (2 * eps),
        (hdot(0, eps, 0) - hdot(0, -eps, 0)) / (2 * eps),
        (hdot(0, 0, eps) - hdot(0, 0, -eps)) / (2 * eps),
    ]
    row = m.A[m.state_index("h")]
    got = [row[m.state_index("u")], row[m.state_index(state)], row[m.state_index("theta")]]
    assert_allclose(got, grad, rtol=1e-7)
    assert m.states[-1] == "h" and m.outputs[-1] == "h"


@pytest.mark.parametrize("order", list(itertools.permutations(["alpha", "height", "gamma"])))
def test_augmentations_commute_and_keep_original_channels(base, order):
    ops = {"alpha": augment.alpha_for_w, "height": augment.add_height, "gamma": augment.add_gamma}
    m = base
    for op in order:
        m = ops[op](m)
    ref = augment.add_gamma(augment.add_height(augment.alpha_for_w(base)))
    assert set(m.outputs) == {"u", "alpha", "q", "theta", "h", "gamma"}
    for out in m.outputs:
        for inp in m.inputs:
            assert_allclose(G(m, out, inp), G(ref, out, inp), rtol=RTOL, err_msg=f"{order}")
    for out in ("u", "q", "theta"):
        assert_allclose(G(m, out, "eta"), G(base, out, "eta"), rtol=RTOL)
    # ḣ = V0 γ in level flight
    assert_allclose(S * G(m, "h", "eta"), V0 * G(m, "gamma", "eta"), rtol=RTOL)


def test_engine_lag_from_thrust_input(base):
    k, T = 4000.0, 0.6
    m = augment.add_engine_lag(base, k, T)
    assert m.states[-1] == "tau" and m.inputs == ("eta", "epsilon")
    assert m.units["tau"] == "lbf" and m.units["epsilon"] == "1"
    lag = k / (1 + S * T)
    assert_allclose(G(m, "tau", "epsilon"), lag, rtol=RTOL)
    for out in base.outputs:
        assert_allclose(G(m, out, "epsilon"), G(base, out, "tau") * lag, rtol=RTOL)
        assert_allclose(G(m, out, "eta"), G(base, out, "eta"), rtol=RTOL)
    assert np.all(G(m, "tau", "eta") == 0)


def test_engine_lag_from_explicit_derivatives_matches_thrust_input(base):
    no_tau = from_concise({k: v for k, v in F104.items() if not k.endswith("tau")}, V0=V0)
    explicit = augment.add_engine_lag(
        no_tau, 4000.0, 0.6, x_tau=F104["x_tau"], z_tau=F104["z_tau"], m_tau=F104["m_tau"]
    )
    via_input = augment.add_engine_lag(base, 4000.0, 0.6)
    assert_allclose(explicit.A, via_input.A)
    assert_allclose(explicit.B, via_input.B)
    # in α form (α̇ = ẇ / V0 picks up z_tau/V0), in either order
    a1 = augment.add_engine_lag(
        augment.alpha_for_w(no_tau),
        4000.0,
        0.6,
        x_tau=F104["x_tau"],
        z_tau=F104["z_tau"],
        m_tau=F104["m_tau"],
    )
    a2 = augment.alpha_for_w(explicit)
    for out in a1.outputs:
        assert_allclose(G(a1, out, "epsilon"), G(a2, out, "epsilon"), rtol=RTOL)
    with pytest.raises(ModelError, match="x_tau, z_tau, m_tau"):
        augment.add_engine_lag(no_tau, 4000.0, 0.6)


def test_engine_lag_feeds_az_through_wdot():
    am = from_american(
        dict(Xu=-0.02, Zw=-0.6, Mw=-0.01, Mq=-0.5, Zeta=-30.0, Meta=-5.0),
        V0=600.0,
        theta_e=0.0,
        outputs=("u", "w", "q", "theta", "az"),
    )
    m = augment.add_engine_lag(am, 3000.0, 0.5, x_tau=1e-3, z_tau=-2e-4, m_tau=1e-5)
    ref = S * G(m, "w", "epsilon") - 600.0 * G(m, "q", "epsilon")  # a_z = ẇ − Ue q (θe = 0)
    assert_allclose(G(m, "az", "epsilon"), ref, rtol=1e-8)


def test_series_components(base):
    act = control.tf([1.0], [0.08, 1.0])
    m = augment.series_input(base, "eta", act)
    assert m.inputs == ("eta", "tau") and m.states[-1] == "x_eta_1"
    a = 1 / (1 + 0.08 * S)
    for out in base.outputs:
        assert_allclose(G(m, out, "eta"), G(base, out, "eta") * a, rtol=RTOL)
        assert_allclose(G(m, out, "tau"), G(base, out, "tau"), rtol=RTOL)
    sensor = control.ss(control.tf([2.0, 1.0], [0.5, 1.0]))  # lead-lag, with D term
    m2 = augment.series_output(m, "q", sensor, new_output="q_meas")
    assert "q" not in m2.outputs and "q_meas" in m2.outputs
    assert m2.units["q_meas"] == "rad/s"
    sens = (2 * S + 1) / (0.5 * S + 1)
    assert_allclose(G(m2, "q_meas", "eta"), G(base, "q", "eta") * a * sens, rtol=RTOL)
    assert_allclose(G(m2, "theta", "eta"), G(m, "theta", "eta"), rtol=RTOL)
    with pytest.raises(ModelError, match="SISO"):
        augment.series_input(base, "eta", control.ss(-np.eye(2), np.eye(2), np.eye(2), 0))


def test_add_output_by_name(base):
    m = augment.add_output(base, "nz_like", {"w": 2.0, "q": -V0}, {"eta": 1.5}, unit="ft/s^2")
    assert_allclose(
        G(m, "nz_like", "eta"), 2 * G(base, "w", "eta") - V0 * G(base, "q", "eta") + 1.5, rtol=RTOL
    )
    with pytest.raises(ModelError, match="did you mean 'w'"):
        augment.add_output(base, "x", {"wdot": 1.0})


# -- the realised LTI component (no JSBSim) -----------------------------------------------------
def _airframe():
    A = [
        [-0.05, 0.1, -2.0, -32.0],
        [-0.3, -2.7, 160.0, -0.5],
        [0.01, -0.18, -5.0, 0.0],
        [0, 0, 1, 0],
    ]
    B = [[-4.0, 0.017], [-37.0, 0.0], [-24.0, -6e-4], [0, 0]]
    return LinearModel.from_matrices(
        A,
        B,
        states=["u", "w", "q", "theta"],
        inputs=["eta", "tau"],
        condition={"V0": 168.8, "theta_e": 0.0},
    )


def _engine():
    A_e = [[-1.4, 122.0], [-0.0028, -1.0]]
    b = [0.0, 39.5]
    E = [[4.4, 0.0, 4.1, 0.006], [0.0029, 5e-5, 0.0, -5.5e-4]]
    K = [[0.0056, 0.0], [1.2e-6, 0.0], [-2.2e-4, 0.0]]
    c = [0.33, 0.0]
    return A_e, b, E, K, c


def test_engine_states_keep_tau_an_output_and_give_the_engine_dc_gain():
    m = add_height(_airframe())
    A_e, b, E, K, c = _engine()
    aug = add_engine_states(m, ["rpm", "map"], A_e, b, E, K, c, kind="propeller speed")
    assert aug.states == ("u", "w", "q", "theta", "h", "rpm", "map")
    assert aug.inputs == ("eta", "epsilon")
    assert "tau" in aug.outputs and "tau" not in aug.states
    # with the airframe decoupled (E = 0), tau/epsilon is the engine alone, c (sI − A)⁻¹ b
    dec = add_engine_states(m, ["rpm", "map"], A_e, b, np.zeros((2, 4)), K, c)
    for s in (0.01j, 0.3j, 2.0 + 1.0j):
        alone = np.array(c) @ np.linalg.solve(s * np.eye(2) - np.array(A_e), b)
        np.testing.assert_allclose(complex(dec.tf("tau", "epsilon")(s)), alone, rtol=1e-7)
    assert aug.condition["engine_model"] == "propeller speed"


def test_engine_states_that_do_not_feed_the_airframe_leave_its_transfer_functions_alone():
    m = add_height(_airframe())
    A_e, b, E, _, c = _engine()
    aug = add_engine_states(m, ["rpm", "map"], A_e, b, E, np.zeros((3, 2)), c)
    base = m.tf("q", "eta")
    new = aug.tf("q", "eta")
    w = 1j * np.logspace(-2, 1, 7)
    np.testing.assert_allclose(new(w), base(w), rtol=1e-8)


def test_engine_states_refuse_clashes_and_missing_height():
    A_e, b, E, K, c = _engine()
    with pytest.raises(ModelError, match="h"):  # E has an h column but the model has no h
        add_engine_states(_airframe(), ["rpm", "map"], A_e, b, E, K, c)
    m = add_height(_airframe())
    aug = add_engine_states(m, ["rpm", "map"], A_e, b, E, K, c)
    with pytest.raises(ModelError):
        add_engine_states(aug, ["rpm", "map"], A_e, b, E, K, c)


def test_engine_states_act_on_the_rows_named_with_their_direct_terms():
    """K_rows puts each row of K (and of the direct throttle terms) into that state's row,
    as the 6-DoF model needs for the torque reaction; a row the model lacks is refused."""
    from linval.validation.model import with_lateral

    lat = LinearModel.from_matrices(
        -np.eye(4), np.zeros((4, 1)), states=["v", "p", "r", "phi"], inputs=["xi"]
    )
    m = add_height(with_lateral(_airframe(), lat))
    A_e, b, E, K, c = _engine()
    rows = ("u", "v", "w", "p", "q", "r")
    K6 = np.zeros((6, 2))
    K6[[0, 2, 4]] = K
    K6[3] = [1.3e-5, -0.014]  # ṗ per rpm and per inHg
    direct = [0.0, 0.0, 0.0, -3e-8, 0.0, 2e-8]
    aug = add_engine_states(m, ["rpm", "map"], A_e, b, E, K6, c, K_rows=rows, direct=direct)
    ip, imap, j = aug.state_index("p"), aug.state_index("map"), aug.input_index("epsilon")
    assert aug.A[ip, imap] == -0.014 and aug.B[ip, j] == -3e-8
    assert aug.B[aug.state_index("r"), j] == 2e-8 and aug.B[aug.state_index("u"), j] == 0.0
    ref = add_engine_states(m, ["rpm", "map"], A_e, b, E, K, c)  # the u, w, q rows alike
    lon = [aug.state_index(s) for s in ("u", "w", "q")]
    np.testing.assert_array_equal(aug.A[lon], ref.A[lon])
    with pytest.raises(ModelError, match="needs the state 'v'"):
        add_engine_states(add_height(_airframe()), ["rpm", "map"], A_e, b, E, K6, c, K_rows=rows)
