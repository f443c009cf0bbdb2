"""The propeller's torque couples the axes: linval's 6-DoF model with the propeller-speed
engine (docs/linearize.md, "The propeller's torque couples the axes").

JSBSim's FGPropeller puts the torque reaction ``−sense·P/Ω`` on the body x axis, a gyroscopic
moment ``(p, q, r) × I_p Ω`` and the P-factor's shift of the thrust line on the airframe. The
engine's lateral rows (``PropellerSpeedFit.K6``) come from the same frozen-airframe regression
as its longitudinal ones; the gyroscopic and P-factor terms at fixed propeller speed are in the
6-DoF airframe derivatives. These tests check the lateral rows against the torque balance the
rpm row measures, the modes against the separate longitudinal and lateral models, and that
aircraft without a turning propeller keep the longitudinal model.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from linval.condition import FlightCondition

C172 = FlightCondition("c172p", 5000, ktas=100)
J3 = FlightCondition("J3Cub", 3000, ktas=65)


@pytest.fixture(scope="module")
def models():
    """Per aircraft: the coupled condition model, and the longitudinal-only and lateral-only
    condition models linval would use without the coupling."""
    from linval.nonlinear.engine import model as engine
    from linval.validation.validator import Validator

    out = {}
    for cond in (C172, J3):
        v = Validator()
        coupled = v.prepare(cond)
        keep = engine.torque_couples_axes
        engine.torque_couples_axes = lambda session, eng: False
        try:
            w = Validator()
            lon, lat = w.prepare(cond), w.prepare(cond, axis="lateral")
        finally:
            engine.torque_couples_axes = keep
        out[cond.aircraft] = (v, coupled, lon, lat)
    return out


def _propeller_ixx(session) -> float:
    from pathlib import Path

    from linval.nonlinear.catalogue import find_file, search_dirs

    eng = session.engines[0]
    path = find_file(
        eng.thruster,
        search_dirs(Path(session.info.path), session.info.based_on, "Engines", "engine"),
    )
    return float(ET.parse(path).getroot().findtext("ixx"))


@pytest.mark.jsbsim
@pytest.mark.parametrize("ac", ["c172p", "J3Cub"])
def test_manifold_pressure_rolls_the_aeroplane_by_the_torque_balance(models, ac):
    """Two rows regressed separately agree with FGPropeller's physics: the rpm row gives
    ∂P/∂map through ``I_p Ω̇ = (P − P_req)/Ω``, and the torque reaction ``L = −sense·P/Ω``
    then predicts the ṗ, ṙ columns of map through the inverse inertia (pure rolling moment:
    ṙ/ṗ is J⁻¹'s ratio)."""
    from linval.nonlinear.lateral import inverse_inertia
    from linval.nonlinear.trim import trim

    v, cm, _, _ = models[ac]
    p = cm.engine.propeller
    s = v.analysis_session(ac)
    trim(s, {"c172p": C172, "J3Cub": J3}[ac])  # the inertia of the trimmed mass
    sense = s.get("propulsion/engine[0]/propeller-sense")
    ip = _propeller_ixx(s)
    dP_over_omega = p.A[0, 1] * 2 * math.pi / 60 * ip  # [lbf·ft per inHg]
    pdot, rdot = inverse_inertia(s) @ np.array([-sense * dP_over_omega, 0.0])
    K = p.K6
    np.testing.assert_allclose([K[3, 1], K[5, 1]], [pdot, rdot], rtol=2e-3)
    assert K[3, 1] == pytest.approx({"c172p": -0.0140, "J3Cub": -0.0132}[ac], abs=1e-4)
    assert K[3, 1] < 0  # more power, more reaction: rolls left for a right-hand propeller


@pytest.mark.jsbsim
@pytest.mark.parametrize("ac", ["c172p", "J3Cub"])
def test_coupled_model_has_the_book_modes_of_both_axes(models, ac):
    """Short period, phugoid, Dutch roll and roll of the coupled model are those of the
    separate models within 0.4 % (measured ≤ 0.33 %). The slow lateral roots feel the Earth's
    rotation, which the 6-DoF model's ψ column carries: the c172p's spiral (−0.0190 alone)
    is −0.0196 and its heading root +4e-5 1/s (hours); the J3Cub's spiral (−0.0012 alone) and
    heading root couple into a pair −0.00055 ± 0.00144j (period 70 min)."""
    _, cm, lon, lat = models[ac]
    got = {m.name: m for m in cm.modes}
    assert {"short period", "phugoid", "dutch roll", "roll", "engine", "height"} <= set(got)
    ref = {**{m.name: m for m in lat.modes}, **{m.name: m for m in lon.modes}}
    for name in ("short period", "phugoid", "dutch roll", "roll"):
        a, b = complex(got[name].eigenvalues[0]), complex(ref[name].eigenvalues[0])
        assert abs(a - b) <= 4e-3 * abs(b), (name, a, b)
    alone = complex(ref["spiral"].eigenvalues[0]).real
    if ac == "c172p":
        np.testing.assert_allclose(
            [complex(got["spiral"].eigenvalues[0]).real, alone], [-0.0196, -0.0190], atol=5e-5
        )
        assert abs(complex(got["heading"].eigenvalues[0])) < 1e-4
        docs = {"phugoid": -0.0250 + 0.2506j, "dutch roll": -0.423 + 2.242j, "roll": -6.25}
        for name, want in docs.items():  # docs/linearize.md
            z = max(got[name].eigenvalues, key=lambda z: complex(z).imag)
            assert abs(complex(z) - want) < 6e-4 * max(1.0, abs(want)), name
    else:
        assert "spiral" not in got and "heading" not in got
        pair = complex(max(got["oscillatory (phi)"].eigenvalues, key=lambda z: complex(z).imag))
        np.testing.assert_allclose(
            [pair.real, pair.imag, alone], [-0.00055, 0.00144, -0.00118], atol=3e-5
        )
    assert all(complex(z).real < 1e-4 for m in cm.modes for z in m.eigenvalues)


@pytest.mark.jsbsim
def test_kinematics_at_the_trims_bank_and_the_heading_column(models):
    """The c172p's full trim banks it 0.043°: θ̇ = cos φe q − sin φe r, which an aileron
    doublet in JSBSim confirms (θ̇ regressed on q and r: r's coefficient within 3 % of
    −sin φe); and ψ moves the Coriolis acceleration, ẇ by about −2 Ω V0 per radian at the
    equator heading north (measured 1.3 % below it)."""
    from engine_bar import fly_both_axes

    v, cm, _, _ = models["c172p"]
    m, phi_e = cm.model, cm.op.states["phi"]
    assert m.A[m.state_index("theta"), m.state_index("r")] == pytest.approx(-math.sin(phi_e))
    np.testing.assert_allclose(
        m.A[m.state_index("w"), m.state_index("psi")], -2 * 7.292115e-5 * cm.op.V0, rtol=0.02
    )
    odd = [
        fly_both_axes(
            v, C172, {"input": "xi", "shape": "doublet", "amplitude": sign * math.radians(0.2)}
        )
        for sign in (1, -1)
    ]
    part = {c: (odd[0][c] - odd[1][c]) / 2 for c in ("theta", "q", "r")}
    k = slice(10, 1200)
    rate = np.gradient(part["theta"], odd[0].time)[k]
    coef = np.linalg.lstsq(np.column_stack([part["q"][k], part["r"][k]]), rate, rcond=None)[0]
    assert coef[0] == pytest.approx(math.cos(phi_e), rel=1e-3)
    assert coef[1] == pytest.approx(-math.sin(phi_e), rel=0.03)


@pytest.mark.jsbsim
def test_gyroscopic_terms_are_in_the_airframe_derivatives(models):
    """At fixed propeller speed the gyroscopic moment ``(p, q, r) × (I_p Ω, 0, 0)`` gives
    ``M = r H``, ``N = −q H``: q̇ per r is ``H/I_yy`` to 1 % (c172p 0.272 against 0.274 1/s)
    and ṙ per q is the gyroscopic −0.150 plus 0.016 of the other terms (−0.134)."""
    from linval.nonlinear.lateral import inverse_inertia
    from linval.nonlinear.trim import trim

    v, cm, _, _ = models["c172p"]
    s = v.analysis_session("c172p")
    trim(s, C172)
    H = _propeller_ixx(s) * s.get("propulsion/engine[0]/propeller-rpm") * 2 * math.pi / 60
    A, m = cm.model.A, cm.model
    q, r = m.state_index("q"), m.state_index("r")
    np.testing.assert_allclose(A[q, r], H / s.get("inertia/iyy-slugs_ft2"), rtol=0.01)
    gyro_r = (inverse_inertia(s) @ np.array([0.0, -H]))[1]
    assert abs(A[r, q] - gyro_r) < 0.02
    np.testing.assert_allclose(
        [H / s.get("inertia/iyy-slugs_ft2"), gyro_r], [0.274, -0.150], atol=1e-3
    )
    np.testing.assert_allclose([A[q, r], A[r, q]], [0.272, -0.134], atol=1e-3)


@pytest.mark.jsbsim
def test_lateral_validation_of_a_propeller_aircraft_uses_the_same_model(models):
    v, cm, _, _ = models["c172p"]
    assert v.prepare(C172, axis="lateral") is cm
    assert "torque couples the axes" in cm.model.name
    assert cm.summary()["axes_coupled"] is True


@pytest.mark.jsbsim
def test_jets_keep_the_longitudinal_model_and_uncoupled_axes():
    """No propeller: nothing couples at a symmetric trim, the longitudinal validation model
    has no lateral states and the lateral one is block-diagonal (exact zeros)."""
    from linval.nonlinear.engine import model as engine
    from linval.validation.validator import Validator

    cond = FlightCondition("A4", 15000, mach=0.7)
    v = Validator()
    cm = v.prepare(cond)
    assert not engine.torque_couples_axes(v.session("A4"), cm.engine)
    assert "p" not in cm.model.states and cm.summary()["axes_coupled"] is False
    both = v.prepare(cond, axis="lateral").model
    lon = [both.state_index(s) for s in cm.model.states]
    lat = [i for i in range(len(both.states)) if i not in lon]
    assert not np.any(both.A[np.ix_(lon, lat)]) and not np.any(both.A[np.ix_(lat, lon)])


@pytest.mark.jsbsim
def test_without_a_6dof_model_the_longitudinal_one_is_used_and_said(monkeypatch):
    """A turning propeller on an aircraft whose 6-DoF model cannot be built (no aileron or
    rudder linval can move): validation goes on with the longitudinal model, and says that
    the torque coupling is left out (before: the case failed with the surface's error)."""
    from linval.errors import LinvalError
    from linval.nonlinear import lateral
    from linval.report.text import describe
    from linval.validation.validator import Validator, manoeuvre_from_spec

    def no_surfaces(*args, **kw):
        raise LinvalError("c172p: aileron: the surface does not move when commanded")

    monkeypatch.setattr(lateral, "linearize_axis", no_surfaces)
    r = Validator().validate(
        C172, manoeuvre_from_spec({"input": "throttle", "shape": "step", "amplitude": 0.005}, 30.0)
    )
    assert "p" not in r.condition_model.model.states
    note = r.condition_model.model.condition["axes_note"]
    assert "longitudinal model is used" in note and "does not move" in note
    assert "WARNING: the propeller's torque couples the axes" in describe(r)
    assert r.comparison.channel("u").metrics.fit_percent > 50  # a real comparison, not empty
