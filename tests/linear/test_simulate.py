"""The exact zero-order-hold simulation against a tightly integrated continuous solution."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from linval.linear.model import LinearModel
from linval.linear.simulate import DiscreteSimulator, simulate
from linval.manoeuvres import Doublet

# Cook Example 5.8 (docs/theory.md §3): [u, alpha, q, theta, h], input eta.
A = [
    [-0.0352, 32.6342, 0, -32.2, 0],
    [-7.016e-4, -0.4400, 1, 0, 0],
    [1.198e-4, -4.6829, -0.4498, 0, 0],
    [0, 0, 1, 0, 0],
    [0, -305, 0, 305, 0],
]
B = [[0], [-0.0725], [-4.6580], [0], [0]]
# The reference integrator runs at rtol 1e-11, far tighter than the 1e-8 we check to.
RTOL = 1e-8


@pytest.fixture
def f104():
    return LinearModel.from_matrices(A, B, states=["u", "alpha", "q", "theta", "h"], inputs=["eta"])


def _reference(A, B, t, u):
    A, B = np.array(A, float), np.array(B, float)[:, 0]
    x, out = np.zeros(A.shape[0]), []
    for k in range(t.size):
        out.append(x)
        if k + 1 < t.size:
            sol = solve_ivp(
                lambda _, x, uk=u[k]: A @ x + B * uk,
                (t[k], t[k + 1]),
                x,
                method="DOP853",
                rtol=1e-11,
                atol=1e-14,
            )
            x = sol.y[:, -1]
    return np.array(out).T


def test_zoh_is_exact_for_held_inputs(f104):
    t = np.arange(0, 12, 1 / 30)
    u = Doublet(0.01, start=1.0, width=1.0)(t)
    r = simulate(f104, t, {"eta": u})
    ref = _reference(A, B, t, u)
    for i, name in enumerate(f104.outputs):
        assert_allclose(r[name], ref[i], rtol=0, atol=RTOL * np.max(np.abs(ref[i])))
    assert_allclose(r["eta"], u)  # the input is recorded alongside


def test_modal_and_state_recursion_agree(f104):
    t = np.arange(0, 20, 1 / 60)
    u = Doublet(0.02, start=0.5, width=0.7)(t)[np.newaxis]
    sim = DiscreteSimulator(f104, 1 / 60)
    y_modal, _ = sim.run(u)
    sim._modal = False
    y_loop, _ = sim.run(u)
    # The modal path rounds through V and V⁻¹ (cond(V) ~ 1e3 here): agree to 1e-9 of each peak.
    for a, b in zip(y_modal, y_loop, strict=True):
        assert_allclose(a, b, rtol=0, atol=1e-9 * np.max(np.abs(b)))


def test_initial_condition_free_response_decays_like_eigenvalues(f104):
    # A free response from x0 equals expm(A t) x0 — a second, independent formula.
    from scipy.linalg import expm

    t = np.arange(0, 5, 0.1)
    x0 = np.array([1.0, 0.01, 0.0, 0.0, 0.0])
    r = simulate(f104, t, {}, x0=x0)
    ref = np.array([expm(np.array(A) * tk) @ x0 for tk in t]).T
    assert_allclose(r.values[:5], ref, rtol=1e-9, atol=1e-12)


def test_superposed_step_responses_equal_the_recursion():
    """A few-edged input (a doublet and a throttle step together) superposed from cached step
    responses gives the recursion's outputs and states to round-off; a dense input (noise)
    takes the recursion itself."""
    from linval.linear.model import LinearModel
    from linval.linear.simulate import MAX_SUPERPOSED_CHANGES, DiscreteSimulator

    A = np.array(
        [
            [-0.0352, 32.63, 0, -32.2, 0],
            [-7.0e-4, -0.44, 1, 0, 0],
            [1.2e-4, -4.68, -0.45, 0, 0],
            [0, 0, 1, 0, 0],
            [0, -305, 0, 305, 0],
        ]
    )
    B = np.array([[0, 1.0], [-0.0725, 0], [-4.658, 0.01], [0, 0], [0, 0]])
    m = LinearModel.from_matrices(
        A, B, states=["u", "alpha", "q", "theta", "h"], inputs=["eta", "epsilon"]
    )
    sim = DiscreteSimulator(m, 1 / 240)
    n = 4801
    u = np.zeros((2, n))
    u[0, 240:480], u[0, 480:720], u[1, 300:] = 0.01, -0.01, 0.002
    y, x = sim.run(u)
    y_ref, x_ref = sim._recursion(u, None)
    np.testing.assert_allclose(y, y_ref, rtol=0, atol=1e-12 * np.max(np.abs(y_ref)))
    np.testing.assert_allclose(x, x_ref, rtol=0, atol=1e-12 * np.max(np.abs(x_ref)))
    noise = np.random.default_rng(1).normal(size=(2, 200))
    assert np.count_nonzero(np.diff(noise, axis=1, prepend=0.0)) > MAX_SUPERPOSED_CHANGES
    np.testing.assert_array_equal(sim.run(noise)[0], sim._recursion(noise, None)[0])


@pytest.mark.parametrize("every", [1, 2, 3])
def test_outputs_at_the_recorded_samples_are_those_of_the_whole_run(every):
    """What a validation keeps — every ``every``-th sample, the thrust row one sample later
    with the last one held — is what the whole run gives at those samples, to the last bit,
    for a few-edged input (superposed at the kept samples only, changes at odd and even fine
    samples) and for a dense one (the recursion)."""
    A = np.array(
        [
            [-0.02, 30.0, 0, -32.2, 0.5],
            [-7.0e-4, -0.44, 1, 0, 0],
            [1.2e-4, -4.68, -0.45, 0, 0],
            [0, 0, 1, 0, 0],
            [0, 0, 0, 0, -2.0],
        ]
    )
    B = np.array([[0, 0.0], [-0.0725, 0], [-4.658, 0.0], [0, 0], [0, 2.0]])
    m = LinearModel.from_matrices(
        A, B, states=["u", "alpha", "q", "theta", "tau"], inputs=["eta", "epsilon"]
    )
    sim = DiscreteSimulator(m, 1 / 240)
    n = 1201 - (1200 % every)  # ends on a kept sample, as a recorded flight does
    u = np.zeros((2, n))
    u[0, 241:480], u[0, 480:721], u[1, 301:] = 0.01, -0.01, 0.002
    lead = (m.outputs.index("tau"),)
    for inputs in (u, np.random.default_rng(2).normal(size=(2, n))):
        y = sim.run(inputs)[0]
        want = y[:, ::every].copy()
        want[lead[0]] = y[lead[0], np.minimum(np.arange(0, n, every) + 1, n - 1)]
        np.testing.assert_array_equal(sim.outputs(inputs, every, lead), want)
    # the step responses and their kept samples are reused: a shorter flight after, then a
    # longer one (the responses are computed again, longer) give the whole run's samples too
    for n2 in (n - 240 * every, n + 480 * every):
        u2 = np.zeros((2, n2))
        u2[0, 241:480], u2[1, 301:] = 0.02, -0.001
        y = sim.run(u2)[0]
        want = y[:, ::every].copy()
        want[lead[0]] = y[lead[0], np.minimum(np.arange(0, n2, every) + 1, n2 - 1)]
        np.testing.assert_array_equal(sim.outputs(u2, every, lead), want)
    r = simulate(m, np.arange(n) / 240, {"eta": u[0], "epsilon": u[1]}, every=every, lead=("tau",))
    assert r.values.shape == (len(m.outputs) + 2, len(range(0, n, every)))
    np.testing.assert_array_equal(r.time, (np.arange(n) / 240)[::every])
    np.testing.assert_array_equal(r["epsilon"], u[1, ::every])


def test_input_changes_are_numpys_diff_and_nonzero_bit_for_bit():
    """The superposition's input steps: np.diff(prepend=0) to the bit, and np.nonzero's
    (input, sample) pairs in its order, with NaN a change and -0.0 none."""
    from linval.linear.simulate import _changes

    rng = np.random.default_rng(7)
    u = np.round(rng.normal(size=(3, 400)), 1)
    u[:, 50:120] = 0.0
    u[1, 200] = np.nan
    u[2, 300:310] = -0.0
    u[0, :] = 0.25  # constant: a change at sample 0 only
    changes, (rows, cols) = _changes(u)
    ref = np.diff(u, axis=1, prepend=0.0)
    assert changes.tobytes() == ref.tobytes()
    r, c = np.nonzero(ref)
    assert rows == r.tolist() and cols == c.tolist()
    assert (0, 0) in zip(rows, cols, strict=True) and sum(1 for j in rows if j == 0) == 1
