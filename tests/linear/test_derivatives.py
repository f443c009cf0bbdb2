"""Derivative builders: concise (Cook 4.67) and American descriptor form (docs/theory.md §1)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from linval.errors import ModelError
from linval.linear import augment
from linval.linear.derivatives import AMERICAN_KEYS, from_american, from_concise

V0, G = 800.0, 32.174

#: Agreement of two double-precision formulations of the same 5x5 system.
RTOL = 1e-12


#: A plausible jet at V0 = 800 ft/s (values only need to be physical in sign and size).
AM = dict(
    Xu=-0.012,
    Xw=0.035,
    Xq=0.0,
    Zu=-0.08,
    Zw=-1.05,
    Zq=-4.2,
    Mu=2.0e-4,
    Mw=-0.012,
    Mq=-0.95,
    Xeta=2.1,
    Zeta=-65.0,
    Meta=-14.0,
)
DOTS = dict(Xudot=-0.002, Xwdot=0.0015, Zwdot=-0.03, Mwdot=-9.0e-4)


def _hand_concise(d: dict, theta_e: float, V0: float = V0, g: float = G) -> dict:
    """Cook's elimination of u̇ and ẇ by hand, for Zu̇ = Mu̇ = 0 (the common data-set case).

    ẇ (1 − Zẇ) = Z row  ⇒  z_k = Z_k/(1 − Zẇ);
    u̇ (1 − Xu̇) = X row + Xẇ ẇ  ⇒  x_k = (X_k + Xẇ z_k)/(1 − Xu̇);
    q̇ = M row + Mẇ ẇ  ⇒  m_k = M_k + Mẇ z_k.
    """
    dd = {k: d.get(k, 0.0) for k in AMERICAN_KEYS}
    ae = theta_e  # level flight: γe = 0
    Ue, We = V0 * math.cos(ae), V0 * math.sin(ae)
    Z = dict(u=dd["Zu"], w=dd["Zw"], q=dd["Zq"] + Ue, theta=-g * math.sin(theta_e), eta=dd["Zeta"])
    X = dict(u=dd["Xu"], w=dd["Xw"], q=dd["Xq"] - We, theta=-g * math.cos(theta_e), eta=dd["Xeta"])
    M = dict(u=dd["Mu"], w=dd["Mw"], q=dd["Mq"], theta=0.0, eta=dd["Meta"])
    out = {}
    for k in Z:
        z = Z[k] / (1 - dd["Zwdot"])
        out[f"z_{k}"] = z
        out[f"x_{k}"] = (X[k] + dd["Xwdot"] * z) / (1 - dd["Xudot"])
        out[f"m_{k}"] = M[k] + dd["Mwdot"] * z
    return out


@pytest.mark.parametrize("theta_e_deg", [0.0, 4.0])
def test_descriptor_form_equals_hand_derived_concise_form(theta_e_deg):
    te = math.radians(theta_e_deg)
    am = from_american({**AM, **DOTS}, V0=V0, theta_e=te, outputs=("u", "w", "q", "theta"))
    conc = from_concise(_hand_concise({**AM, **DOTS}, te), V0=V0, theta_e=te)
    assert_allclose(am.A[:4, :4], conc.A, rtol=RTOL, atol=1e-15)
    assert_allclose(am.B[:4], conc.B, rtol=RTOL, atol=1e-15)
    assert_allclose(am.C[:, :4], np.eye(4))
    # the remaining height row is body-axis kinematics (u sin θe − w cos θe + V0 cos γe θ)
    assert_allclose(am.A[4], [math.sin(te), -math.cos(te), 0, V0, 0], rtol=RTOL, atol=1e-15)
    assert_allclose(am.A[:, 4], 0.0)


def test_descriptor_satisfies_the_written_equations_with_all_acceleration_derivatives():
    """The five equations of docs/theory.md §1 hold for ẋ = A x + B η, all six dot terms on."""
    d = {**AM, **DOTS, "Zudot": 0.004, "Mudot": 1.0e-5}
    te, ge = math.radians(3.0), math.radians(1.0)
    m = from_american(d, V0=V0, theta_e=te, gamma_e=ge, outputs=("u", "w", "q", "theta", "h", "az"))
    ae = te - ge
    Ue, We = V0 * math.cos(ae), V0 * math.sin(ae)
    rng = np.random.default_rng(1)
    for _ in range(3):
        x, eta = rng.standard_normal(5), rng.standard_normal()
        u, w, q, th, _h = x
        ud, wd, qd, thd, hd = m.A @ x + m.B[:, 0] * eta
        assert (1 - d["Xudot"]) * ud - d["Xu"] * u - d["Xwdot"] * wd - d["Xw"] * w + (
            -d["Xq"] + We
        ) * q + G * math.cos(te) * th == pytest.approx(d["Xeta"] * eta)
        assert -d["Zudot"] * ud - d["Zu"] * u + (1 - d["Zwdot"]) * wd - d["Zw"] * w + (
            -d["Zq"] - Ue
        ) * q + G * math.sin(te) * th == pytest.approx(d["Zeta"] * eta)
        assert -d["Mudot"] * ud - d["Mu"] * u - d["Mwdot"] * wd - d["Mw"] * w + qd - d[
            "Mq"
        ] * q == pytest.approx(d["Meta"] * eta)
        assert thd == pytest.approx(q)
        assert hd == pytest.approx(
            -w * math.cos(te) + u * math.sin(te) + (Ue * math.cos(te) + We * math.sin(te)) * th
        )
        az = m.C[5] @ x + m.D[5, 0] * eta
        assert az == pytest.approx(wd - Ue * q + G * math.sin(te) * th)
    assert m.D[5, 0] != 0  # a_z needs the feed-through from η through ẇ
    assert m.condition["alpha_e"] == pytest.approx(ae)


def test_identity_mass_matrix_reduces_to_plain_form():
    m = from_american(AM, V0=V0, theta_e=0.0)
    expected = np.array(
        [
            [AM["Xu"], AM["Xw"], AM["Xq"], -G, 0],
            [AM["Zu"], AM["Zw"], AM["Zq"] + V0, 0, 0],
            [AM["Mu"], AM["Mw"], AM["Mq"], 0, 0],
            [0, 0, 1, 0, 0],
            [0, -1, 0, V0, 0],
        ]
    )
    assert_allclose(m.A, expected, rtol=RTOL, atol=1e-15)
    assert_allclose(m.B[:, 0], [AM["Xeta"], AM["Zeta"], AM["Meta"], 0, 0], rtol=RTOL)
    assert m.states == ("u", "w", "q", "theta", "h")


def test_american_f104_reproduces_example58_matrix():
    """Example 5.8 in American derivatives gives its (5.136) matrix after α-for-w."""
    d = dict(
        Xu=-0.0352,
        Xw=32.6342 / 305,
        Zu=-7.016e-4 * 305,
        Zw=-0.44,
        Mu=1.198e-4,
        Mw=-4.6829 / 305,
        Mq=-0.4498,
        Zeta=-0.0725 * 305,
        Meta=-4.658,
    )
    m = augment.alpha_for_w(from_american(d, V0=305.0, theta_e=0.0, g=32.2))
    A58 = np.array(
        [
            [-0.0352, 32.6342, 0, -32.2, 0],
            [-7.016e-4, -0.44, 1, 0, 0],
            [1.198e-4, -4.6829, -0.4498, 0, 0],
            [0, 0, 1, 0, 0],
            [0, -305, 0, 305, 0],
        ]
    )
    assert_allclose(m.A, A58, rtol=1e-12, atol=1e-15)
    assert_allclose(m.B[:, 0], [0, -0.0725, -4.658, 0, 0], rtol=1e-12)


def test_concise_builder_layout_and_inputs():
    m = from_concise(
        {"x_u": -0.1, "z_w": -0.5, "m_q": -1.0, "x_tau": 3e-5, "m_eta": -4.0},
        V0=300.0,
        inputs=("eta", "tau"),
    )
    assert m.states == ("u", "w", "q", "theta") and m.inputs == ("eta", "tau")
    assert m.A[3].tolist() == [0, 0, 1, 0]
    assert m.A[0, 0] == -0.1 and m.A[1, 1] == -0.5 and m.A[2, 2] == -1.0
    assert m.B[0, 1] == 3e-5 and m.B[2, 0] == -4.0
    assert m.condition["V0"] == 300.0


def test_bad_derivatives_raise_model_errors():
    with pytest.raises(ModelError, match="did you mean 'Mwdot'"):
        from_american({"Mwdt": 1.0}, V0=V0, theta_e=0.0)
    with pytest.raises(ModelError, match="singular") as exc:
        from_american({"Zwdot": 1.0}, V0=V0, theta_e=0.0)
    assert exc.value.key == "Zwdot"
    with pytest.raises(ModelError, match="unknown output"):
        from_american(AM, V0=V0, theta_e=0.0, outputs=("u", "nz"))
    with pytest.raises(ModelError, match="number"):
        from_concise({"x_u": "fast"}, V0=V0)
