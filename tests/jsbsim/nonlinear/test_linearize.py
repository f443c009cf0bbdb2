"""Linearisation in the book's states (linval.nonlinear.linearize): physical
identities, step independence, FGLinearization.

Every reference here is independent of the finite differences under test: gravity for the θ
column, JSBSim's own ``h-dot`` for the height row, ``atan2`` for the incidence output,
``jsbsim.FGLinearization`` (another linearisation code, in other states) for the eigenvalues and
the elevator column, and the engine geometry against the measured thrust effect.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from linval.cli import main
from linval.condition import FlightCondition
from linval.errors import ConditionError, LinvalError, TrimError
from linval.nonlinear.linearize import (
    CONCISE_UNITS,
    STATES,
    Steps,
    TrimSnapshot,
    augmented_model,
    concise_derivatives,
    fg_linearization,
    linearize,
    scratch_session,
    thrust_derivatives,
)
from linval.nonlinear.session import Session
from linval.nonlinear.trim import reset_to_trim, trim

#: Halving or doubling every step may move an element by this much relative to its row's
#: largest entry (measured: 1.3e-9 halved, 5e-9 doubled, the h² truncation, on A4, 737, B747
#: and c172p; an unconverged α̇ fixed point showed up at 1e-3).
STEP_RTOL = 1e-6
#: FGLinearization eigenvalues against ours (measured: ≤ 1.5e-6 on jets and the turboprop; the
#: two codes use different steps and state sets, so rounding of ~1e-6 is expected).
FGL_RTOL = 2e-5

#: Earth's rotation rate [rad/s] (WGS84), for the centrifugal part of apparent gravity.
EARTH_RATE = 7.292115e-5

CONDITIONS = {
    "A4": FlightCondition("A4", 15000, mach=0.7),
    "737": FlightCondition("737", 30000, mach=0.75),
    "B747": FlightCondition("B747", 35000, mach=0.8),
    "c172p": FlightCondition("c172p", 5000, mach=0.15),
    "t6texan2": FlightCondition("t6texan2", 10000, mach=0.4),
}


@pytest.fixture(scope="module")
def models(trimmed):
    cache = {}

    def get(name):
        if name not in cache:
            s, op = trimmed(CONDITIONS[name])
            cache[name] = linearize(s, op)
        return cache[name]

    return get


def _row_scaled_diff(a, b):
    scale = np.max(np.abs(b), axis=1, keepdims=True)
    return np.max(np.abs(a - b) / scale)


@pytest.mark.parametrize("name", ["A4", "c172p"])
def test_theta_column_is_gravity(models, trimmed, name):
    """x_θ = −g' cos θe, z_θ = −g' sin θe with the apparent gravity g' at the equator: JSBSim's
    gravitational acceleration less the centrifugal Ω²(R + h) of the rotating Earth."""
    s, op = trimmed(CONDITIONS[name])
    m = models(name)
    work = scratch_session(s, op)
    assert abs(work.get("position/lat-geod-rad")) < 1e-12
    radius = work.get("inertial/sea-level-radius_ft") + op.states["h"]
    g = work.get("accelerations/gravity-ft_sec2") - EARTH_RATE**2 * radius
    th = m.state_index("theta")
    c = math.cos(op.states["phi"])  # full trims of propeller aircraft bank a little
    np.testing.assert_allclose(m.A[0, th], -g * math.cos(op.theta_e), rtol=1e-6)
    np.testing.assert_allclose(m.A[1, th], -g * math.sin(op.theta_e) * c, rtol=1e-4)
    assert abs(m.A[2, th]) < 1e-4 * abs(m.A[2, m.state_index("q")])  # gravity makes no moment
    np.testing.assert_array_equal(m.A[3], [0.0, 0.0, 1.0, 0.0])


@pytest.mark.parametrize("name", ["A4", "c172p"])
def test_derivatives_do_not_move_when_the_steps_are_halved_or_doubled(models, trimmed, name):
    s, op = trimmed(CONDITIONS[name])
    m = models(name)
    for factor in (0.5, 2.0):
        other = linearize(s, op, steps=factor)
        assert other.condition["steps"] == Steps.default(op.V0).scaled(factor)
        assert _row_scaled_diff(other.A[:3], m.A[:3]) < STEP_RTOL
        np.testing.assert_allclose(other.B[:, 0], m.B[:, 0], rtol=STEP_RTOL)


def test_result_does_not_depend_on_evaluation_history(trimmed):
    """α̇ is a fixed point over passes: evaluating a big perturbation first changes nothing."""
    s, op = trimmed(CONDITIONS["c172p"])
    work = scratch_session(s, op)
    snap = TrimSnapshot(work)
    first = snap.evaluate({"ic/w-fps": 1e-2})
    snap.evaluate({"ic/w-fps": 5.0})
    again = snap.evaluate({"ic/w-fps": 1e-2})
    np.testing.assert_allclose(again, first, rtol=1e-12, atol=1e-12)
    assert snap.passes_converged


@pytest.mark.slow
@pytest.mark.parametrize("name", ["A4", "737", "B747", "t6texan2"])
def test_eigenvalues_agree_with_fglinearization(models, trimmed, name):
    s, op = trimmed(CONDITIONS[name])
    m = models(name)
    fgl = fg_linearization(s, op.condition)  # in its own trimmed scratch session
    names = list(fgl.x_names)
    idx = [names.index(n) for n in ("Vt", "Alpha", "Q", "Theta")]
    A_va = fgl.A[np.ix_(idx, idx)]
    ours = np.sort_complex(m.poles())
    theirs = np.sort_complex(np.linalg.eigvals(A_va))
    np.testing.assert_allclose(ours, theirs, rtol=FGL_RTOL)
    # the same matrix once its (Vt, alpha) states are turned into (u, w)
    V, a = op.V0, op.alpha_e
    T = np.eye(4)
    T[:2, :2] = [[math.cos(a), -V * math.sin(a)], [math.sin(a), V * math.cos(a)]]
    assert _row_scaled_diff(T @ A_va @ np.linalg.inv(T), m.A) < 1e-5
    # elevator: FGLinearization's DeCmd column is ours times the surface per unit command,
    # one and the same factor in every row
    b_cmd = (T @ fgl.B[np.ix_(idx, [list(fgl.u_names).index("DeCmd")])])[:3, 0]
    ratio = b_cmd / m.B[:3, 0]
    np.testing.assert_allclose(ratio, ratio[0], rtol=1e-4)
    assert 0.1 < ratio[0] < 0.6  # rad of surface per unit command (A4 0.35, B747 0.35, ...)
    # the session itself was not touched: a bit-identical re-trim still works
    reset_to_trim(s, op)
    assert s.fdm.get_delta_t() == s.dt


def test_fglinearization_in_place_restores_dt_and_our_snapshot_restores_the_trim(trimmed):
    s, op = trimmed(CONDITIONS["A4"])
    work = scratch_session(s, op)
    snap = TrimSnapshot(work)
    work.fg_linearization()  # in place: leaves dt=0 unless restored, spoils the IC
    assert work.fdm.get_delta_t() == work.dt
    acc = snap.evaluate()
    want = [op.residuals[k] for k in ("udot", "wdot", "qdot")]
    np.testing.assert_allclose(acc, want, atol=1e-9)
    t0 = work.time
    work.run_frames(3)
    np.testing.assert_allclose(work.time - t0, 3 * work.dt)


@pytest.mark.slow
def test_piston_short_period_agrees_with_fglinearization_but_not_the_phugoid(models, trimmed):
    """FGLinearization re-runs the engine to steady state at each evaluation, so its x_u sees
    the fixed-pitch propeller speed up with airspeed; ours holds the engine state (RPM) as the
    τ model assumes. Short period agrees; the phugoid damping differs (a documented finding)."""
    s, op = trimmed(CONDITIONS["c172p"])
    m = models("c172p")
    fgl = fg_linearization(s, op.condition)
    names = list(fgl.x_names)
    idx = [names.index(n) for n in ("Vt", "Alpha", "Q", "Theta")]
    theirs = np.linalg.eigvals(fgl.A[np.ix_(idx, idx)])
    ours = m.poles()
    sp = lambda z: z[np.argmax(np.abs(z))]  # noqa: E731
    ph = lambda z: z[np.argmin(np.abs(z))]  # noqa: E731
    np.testing.assert_allclose(sp(ours), sp(theirs), rtol=1e-3)
    assert abs(ph(ours).real - ph(theirs).real) > 0.1 * abs(ph(theirs).real)


def test_thrust_derivatives_follow_the_engine_geometry(trimmed):
    s, op = trimmed(CONDITIONS["737"])
    td = thrust_derivatives(s, op)
    np.testing.assert_allclose(td["x_tau"], 1.0 / op.mass_slug, rtol=1e-12)  # thrust along x
    assert td["z_tau"] == 0.0
    # moment arm: mean body z of the thrusters below the c.g. [ft] over Iyy
    z = np.mean([s.engine_arm_ft(i)[2] for i in range(s.n_engines)])
    np.testing.assert_allclose(td["m_tau"], z / op.iyy_slugft2, rtol=1e-12)
    with pytest.raises(LinvalError, match="shares"):
        thrust_derivatives(s, op, weights=(1.0, 1.0))


def test_inclined_thrust_line_gives_z_tau_and_its_moment():
    """A thruster pitched up by κ: z_τ = −sin κ / m, and the moment of its x and z parts."""
    s = Session("A4")
    kappa = 0.1
    s.set("propulsion/engine[0]/pitch-angle-rad", kappa)
    op = trim(s, CONDITIONS["A4"])
    td = thrust_derivatives(s, op)
    np.testing.assert_allclose(td["x_tau"], math.cos(kappa) / op.mass_slug, rtol=1e-12)
    np.testing.assert_allclose(td["z_tau"], -math.sin(kappa) / op.mass_slug, rtol=1e-12)
    x, _, z = s.engine_arm_ft(0)
    np.testing.assert_allclose(
        td["m_tau"], (z * math.cos(kappa) + x * math.sin(kappa)) / op.iyy_slugft2, rtol=1e-12
    )
    # this session was modified after loading, so a scratch copy cannot reproduce it
    with pytest.raises(TrimError, match="in_place"):
        linearize(s, op)
    m = linearize(s, op, in_place=True)
    np.testing.assert_allclose(m.B[:3, 1], [td["x_tau"], td["z_tau"], td["m_tau"]])


def test_model_names_units_condition(models, trimmed):
    _s, op = trimmed(CONDITIONS["A4"])
    m = models("A4")
    assert m.states == STATES and m.inputs == ("eta", "tau") and m.outputs == STATES
    assert m.units["eta"] == "rad" and m.units["tau"] == "lbf" and m.units["q"] == "rad/s"
    for k in (
        "V0",
        "Ue",
        "We",
        "theta_e",
        "alpha_e",
        "gamma_e",
        "altitude_ft",
        "mach",
        "aircraft",
        "mass",
        "Iyy",
        "trim",
    ):
        assert k in m.condition
    assert m.condition["trim"] is op and m.condition["aircraft"] == "A4"
    np.testing.assert_allclose(m.condition["mach"], 0.7, rtol=1e-9)
    cd = concise_derivatives(m)
    assert list(cd) == list(CONCISE_UNITS)
    assert cd["z_q"] == m.A[1, 2] and cd["m_eta"] == m.B[2, 0] and cd["x_tau"] == m.B[0, 1]
    # z_q carries the kinematic Ue (Cook's concise z_q = Z_q/m + Ue): the aerodynamic part is
    # small against it at this speed
    assert abs(cd["z_q"] - op.Ue) < 0.01 * op.Ue


def test_default_linearize_leaves_the_session_alone(trimmed):
    s, op = trimmed(CONDITIONS["B747"])
    before = {k: s.get(p) for k, p in (("u", "velocities/u-fps"), ("ic", "ic/w-fps"))}
    linearize(s, op)
    assert {k: s.get(p) for k, p in (("u", "velocities/u-fps"), ("ic", "ic/w-fps"))} == before
    reset_to_trim(s, op)  # bit-identical re-trim still possible


def test_in_place_linearize_leaves_the_trimmed_airframe(trimmed):
    s, op = trimmed(CONDITIONS["737"])
    linearize(s, op, in_place=True)
    for k, p in (
        ("u", "velocities/u-fps"),
        ("w", "velocities/w-fps"),
        ("theta", "attitude/theta-rad"),
    ):
        np.testing.assert_allclose(s.get(p), op.states[k], rtol=1e-13)
    for k in ("udot", "wdot", "qdot"):
        np.testing.assert_allclose(
            s.get(f"accelerations/{k}-" + ("ft_sec2" if k[0] in "uw" else "rad_sec2")),
            op.residuals[k],
            atol=1e-9,
        )


def test_augmented_model_rows_against_jsbsim_and_geometry(models, trimmed):
    from linval.nonlinear.engine.lag import EngineFit

    s, op = trimmed(CONDITIONS["A4"])
    base = models("A4")
    fit = EngineFit(
        k_tau=8000.0,
        T_tau=0.5,
        delay=0.0,
        rms_residual=0.0,
        fit_percent=100.0,
        step=0.01,
        kind="turbine",
        time=np.zeros(1),
        thrust=np.zeros(1),
    )
    aug = augmented_model(s, op, fit, model=base)
    assert aug.states == ("u", "w", "q", "theta", "h", "tau")
    assert aug.inputs == ("eta", "epsilon")
    assert aug.outputs == ("u", "w", "alpha", "q", "theta", "h", "gamma", "tau")
    A, B, C = aug.A, aug.B, aug.C
    np.testing.assert_array_equal(A[:4, :4], base.A)
    np.testing.assert_array_equal(A[:3, 5], base.B[:3, 1])  # thrust derivatives
    assert A[5, 5] == -1 / 0.5 and B[5, 1] == 8000.0 / 0.5
    # height row against JSBSim's own h-dot for perturbed u, w, theta
    snap = TrimSnapshot(scratch_session(s, op))
    hdot = snap.session.node("velocities/h-dot-fps")
    for j, (key, h) in enumerate(
        (("ic/u-fps", 0.1), ("ic/w-fps", 0.1), (None, 0), ("ic/theta-rad", 1e-4))
    ):
        if key is None:
            continue
        snap.evaluate({key: h})
        up = hdot.get_double_value()
        snap.evaluate({key: -h})
        down = hdot.get_double_value()
        np.testing.assert_allclose(A[4, j], (up - down) / (2 * h), rtol=1e-5, atol=1e-9)
    # incidence output against atan2 of the perturbed velocities; gamma = theta - alpha
    du, dw = 0.3, -0.2
    exact = math.atan2(op.We + dw, op.Ue + du) - math.atan2(op.We, op.Ue)
    ia, ig = aug.output_index("alpha"), aug.output_index("gamma")
    np.testing.assert_allclose(C[ia, 0] * du + C[ia, 1] * dw, exact, rtol=1e-3)
    np.testing.assert_allclose(C[ig], np.eye(6)[3] - C[ia], atol=1e-15)


def test_bad_inputs_give_clear_errors(trimmed):
    s, op = trimmed(CONDITIONS["A4"])
    with pytest.raises(LinvalError, match="did you mean 'theta'"):
        linearize(s, op, steps={"thetta": 1e-4})
    other, _ = trimmed(CONDITIONS["737"])
    for in_place in (False, True):
        with pytest.raises(ConditionError, match="session holds '737'"):
            linearize(other, op, in_place=in_place)


@pytest.mark.slow
def test_cli_linearize_json(capsys):
    assert main(["linearize", "A4", "--altitude", "15000", "--mach", "0.7", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("aircraft", "condition", "trim", "states", "inputs", "A", "B", "modes", "engine"):
        assert key in out
    assert out["states"] == ["u", "w", "q", "theta", "h", "tau"]
    assert out["inputs"] == ["eta", "epsilon"]
    assert out["engine"]["k_tau"] > 0 and out["engine"]["T_tau"] > 0
    eig = np.linalg.eigvals(np.array(out["A"]))
    names = {m["name"]: m for m in out["modes"]}
    sp = names["short period"]
    np.testing.assert_allclose(sp["wn"], np.max(np.abs(eig[np.abs(eig.imag) > 0])), rtol=1e-9)
    assert {"short period", "phugoid", "engine", "height"} <= set(names)
