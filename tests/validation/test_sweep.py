"""The sweep's bisection and slope on a system whose error law is known exactly."""

import math

import numpy as np
import pytest

from linval.errors import EnvelopeError
from linval.judge.compare import compare
from linval.judge.tolerance import ChannelTolerance, ToleranceSet
from linval.response import Response
from linval.units import DEG
from linval.validation.sweep import geometric_grid, sweep

T = np.linspace(0, 5, 501)
SHAPE = np.sin(T)


def _evaluate_factory(k2: float, k3: float = 0.0):
    """A 'nonlinear' response y = a·s + k2·a²·s² + k3·a³ against the linear a·s."""

    def evaluate(a):
        y = a * SHAPE + k2 * a * a * SHAPE**2 + k3 * a**3
        yhat = a * SHAPE
        ref = Response(T, y[np.newaxis], ("q",), ("rad/s",), "ref")
        pred = Response(T, yhat[np.newaxis], ("q",), ("rad/s",), "lin")
        return compare(ref, pred, tolerance=TOL)

    return evaluate


TOL = ToleranceSet("t", {"q": ChannelTolerance(peak=1.0 * DEG)})


def test_limit_is_bisected_to_the_exact_crossing():
    k2 = 10.0
    res = sweep(_evaluate_factory(k2), geometric_grid(1e-3, 1.0, 7), channels=["q"], tolerance=TOL)
    exact = math.sqrt(1.0 * DEG / k2)  # peak error k2 a² = tolerance
    lim = res.limits["q"]
    assert lim.bound_positive == "within" and lim.bound_negative == "within"
    assert exact * (1 - 0.021) <= lim.positive <= exact
    assert exact * (1 - 0.021) <= lim.negative <= exact
    assert res.slope["q"] == pytest.approx(2.0, abs=1e-6)
    # relative error k2·a²/(a + k2·a²): slope 1 minus a small k2·a correction at these a
    assert res.slope_relative["q"] == pytest.approx(1.0, abs=0.05)


def test_wrong_linear_model_shows_flat_relative_slope():
    def evaluate(a):  # linear model 5 % off in gain: error ∝ a, relative error constant
        ref = Response(T, (a * SHAPE)[np.newaxis], ("q",), ("rad/s",), "ref")
        pred = Response(T, (1.05 * a * SHAPE)[np.newaxis], ("q",), ("rad/s",), "lin")
        return compare(ref, pred, tolerance=TOL)

    res = sweep(evaluate, geometric_grid(1e-3, 1e-1, 4), channels=["q"], tolerance=TOL)
    assert res.slope["q"] == pytest.approx(1.0, abs=1e-6)
    assert res.slope_relative["q"] == pytest.approx(0.0, abs=1e-6)


def test_envelope_exit_counts_as_failure_and_is_reported():
    ok = _evaluate_factory(0.0)

    def evaluate(a):
        if abs(a) > 0.05:
            raise EnvelopeError("stalled", "stall", 2.5)
        return ok(a)

    res = sweep(evaluate, geometric_grid(1e-3, 1.0, 5), channels=["q"], tolerance=TOL)
    assert 0.05 * 0.97 <= res.limits["q"].limit <= 0.05
    d = res.to_dict()
    assert d["events"] and d["events"][0]["kind"] == "stall"
    assert set(d) >= {"amplitudes", "errors", "validity_limit", "slope"}


def test_even_odd_split_separates_nonlinearity_from_a_linear_mismatch():
    # reference = 1.02·a·s (a 2 % "integration error", odd) + 10·a²·s² (even nonlinearity)
    def evaluate(a):
        ref = Response(
            T, (1.02 * a * SHAPE + 10 * a * a * SHAPE**2)[np.newaxis], ("q",), ("rad/s",), "ref"
        )
        pred = Response(T, (a * SHAPE)[np.newaxis], ("q",), ("rad/s",), "lin")
        return compare(ref, pred, tolerance=TOL)

    res = sweep(evaluate, geometric_grid(1e-7, 1e-3, 5), channels=["q"], tolerance=TOL)
    assert res.slope["q"] == pytest.approx(1.0, abs=0.01)  # the 2 % floor dominates small a
    assert res.slope_even["q"] == pytest.approx(2.0, abs=1e-9)
    assert res.odd_mismatch["q"] == pytest.approx(0.02, rel=1e-9)
    assert res.to_dict()["slope_even"]["q"] == pytest.approx(2.0)


def test_adaptive_sweep_on_a_known_quadratic_law():
    """Peak error k2·a² against 1°: the limit is sqrt(1°/k2) exactly; the adaptive sweep (on
    when a refined flight decomposes the error) brackets it to 2 % with few flights."""
    k2 = 50.0
    calls = []
    evaluate = _evaluate_factory(k2)

    def counted(a):
        calls.append(a)
        return evaluate(a)

    grid = geometric_grid(1e-3, 1.0, 8)
    res = sweep(counted, grid, channels=["q"], tolerance=TOL, refined=evaluate)
    exact = math.sqrt(1.0 * DEG / k2)
    for v in (res.limits["q"].positive, res.limits["q"].negative):
        assert exact / 1.02 <= v <= exact
    assert res.meta["mode"] == "adaptive"
    assert len(calls) <= 4 + 2 * 3  # ±smallest, ±largest, a few per sign
    assert res.model_error_percent["q"] == pytest.approx(0.0, abs=1e-9)
