"""The error decomposition's algebra and the evidence each diagnosis rests on
(linval.validation.decompose, linval.validation.evidence), on signals built from known parts:
each part comes back exactly, and each cause is told by its own signature."""

import math

import numpy as np
import pytest

from linval.linear.model import LinearModel
from linval.validation.decompose import error_model
from linval.validation.evidence import (
    DIAGNOSES,
    departure,
    diagnose,
    excited_unstable_root,
    measure,
    worst,
)

T = np.linspace(0, 10, 501)
DT = 1 / 240
PEAK = lambda v: float(np.max(np.abs(v)))  # noqa: E731
Y1 = np.sin(T)


def flights(y, yhat, mags=(0.25, 0.5, 1.0), steps=3):
    """The errors a decomposition measures: ``y(a, dt)`` and the linear ``a ŷ1``."""
    odd = {m: (y(m, DT) - m * yhat, y(-m, DT) + m * yhat) for m in mags}
    refined = [y(1.0, DT / 2**k) - yhat for k in range(steps)]
    return odd, refined


def judge(y, yhat, **kw):
    odd, refined = flights(y, yhat, **kw)
    ev, signals = measure(odd, refined, 1.0, yhat, PEAK)
    value, words = diagnose(ev, excited=True, failed=False, threshold=0.03, nonlinear_fraction=0.1)
    return value, words, ev, signals


def test_error_model_recovers_known_parts_exactly():
    """y(a, dt) = a y1 + a² y2 + a³ y3 + a c dt against a ŷ1: each part comes back exactly."""
    y2, y3, c = 0.3 * np.cos(2 * T), -0.05 * T, 0.2 * np.sin(3 * T)
    yhat1 = 0.97 * Y1  # a 3 % model error

    def flight(a, step):
        return {"x": a * Y1 + a * a * y2 + a**3 * y3 + a * c * step}, {"x": a * yhat1}

    a1, a2 = 0.1, 0.2
    em = error_model(
        (a1, flight(a1, DT), flight(-a1, DT)),
        (a2, flight(a2, DT), flight(-a2, DT)),
        (a1, *flight(a1, DT / 2)),
        ["x"],
    )
    np.testing.assert_allclose(em.k_model["x"], Y1 - yhat1, atol=1e-12)
    np.testing.assert_allclose(em.k_integration["x"], c * DT, atol=1e-12)
    np.testing.assert_allclose(em.k_cubic["x"], y3, atol=1e-9)


def test_a_model_error_is_linear_in_a_and_survives_dt4():
    """3 % too small a gain, with a cubic term and first-order integration error on top."""
    y3, c = -0.4 * np.sin(2 * T), 2.0 * np.sin(3 * T)
    yhat = 0.95 * Y1
    value, words, ev, sig = judge(lambda a, dt: a * Y1 + a**3 * y3 + a * c * dt, yhat)
    assert value == "model", words
    assert ev.linear_in_a and ev.converged
    assert ev.model == pytest.approx(PEAK(Y1 - yhat) / PEAK(yhat), rel=1e-9)
    assert ev.integration == pytest.approx(PEAK(c * DT) / PEAK(yhat), rel=1e-9)
    np.testing.assert_allclose(sig["model"], Y1 - yhat, atol=1e-12)
    assert ev.ratio == pytest.approx(2.0, rel=1e-9)
    assert "linear in a" in words and "the linear model itself is off" in words


def test_integration_not_yet_first_order_is_not_a_model_error():
    """A stiff root: the discretisation error is second order at dt and large, so Richardson
    with p = 1 leaves a "model part" that shrinks when it is taken from dt/2, dt/4."""
    yhat = Y1
    g = np.cos(T)
    value, words, ev, _ = judge(lambda a, dt: a * Y1 + a * 6e4 * dt * dt * g, yhat)
    assert value == "integration", words
    assert ev.shrinks_with_dt and ev.converged is False
    assert ev.ratio == pytest.approx(4.0, rel=1e-9)  # second order: successive differences ÷4
    assert "shrinks with the step" in words


def test_higher_order_odd_terms_are_nonlinear_not_model():
    """An a⁵ term: two amplitudes take it for a model part, three show it grows with a."""
    yhat = Y1
    value, words, ev, _ = judge(lambda a, dt: a * Y1 + 0.2 * a**5 * np.sin(2 * T), yhat)
    assert ev.model > 0.03  # what the two largest amplitudes alone would have said
    assert value == "nonlinear", words
    assert ev.variation_order == pytest.approx(4.0, abs=0.2)
    assert "not linear in a" in words


def test_a_kink_at_the_trim_is_a_breakpoint():
    """y = a y1 + |a| k(t) (slopes either side differ) and an a|a| odd term: the even part is
    first order in a, and the model part per unit amplitude changes like |a|."""
    yhat = Y1
    k = 0.5 * np.cos(T)
    value, words, ev, _ = judge(
        lambda a, dt: a * Y1 + abs(a) * k + 0.3 * a * abs(a) * np.sin(2 * T), yhat
    )
    assert value == "breakpoint", words
    assert ev.even_order == pytest.approx(1.0, abs=1e-9)
    assert ev.variation_order == pytest.approx(1.0, abs=1e-9)
    # and a smooth quadratic is nonlinear, not a breakpoint
    value, words, ev, _ = judge(lambda a, dt: a * Y1 + 3 * a * a * np.cos(T), yhat)
    assert ev.even_order == pytest.approx(2.0, abs=1e-9)
    assert value == "nonlinear", words


def test_an_error_of_fixed_size_is_a_breakpoint_not_a_model_error():
    """An offset that does not grow with a (a trim just off a breakpoint): per unit amplitude
    it halves as a doubles — no model error can."""
    yhat = Y1
    value, words, ev, _ = judge(lambda a, dt: a * Y1 + 0.04 * math.copysign(1, a) * np.sin(T), yhat)
    per = [ev.per_unit[m] for m in sorted(ev.per_unit)]
    assert per[0] == pytest.approx(2 * per[1]) and per[1] == pytest.approx(2 * per[2])
    assert value == "breakpoint", words
    assert "does not shrink with the amplitude" in words


def test_unstable_root_excited_and_departure_compared():
    A = np.array([[0.85, 1.0], [0.0, -2.0]])
    B = np.array([[0.0], [1.0]])
    m = LinearModel.from_matrices(A, B, states=("x", "y"), inputs=("u",))
    assert excited_unstable_root(m, ["u"], "x") == pytest.approx(0.85)
    # y does not see the unstable root (its residue there is nil)
    assert excited_unstable_root(m, ["u"], "y") is None
    t = np.linspace(0, 8, 801)
    pred = np.exp(0.85 * t) - 1
    dep = departure(m, ["u"], "x", t, 0.005 * pred, pred, 1.0, 0.1)
    assert dep.time_to_double == pytest.approx(math.log(2) / 0.85)
    assert dep.until == pytest.approx(1.0 + 3 * math.log(2) / 0.85)
    assert dep.predicts and dep.error_percent == pytest.approx(0.5)
    value, words = diagnose(None, excited=True, failed=True, threshold=0.03, nonlinear_fraction=0.1)
    assert value == "not excited"
    _, _, ev, _ = judge(lambda a, dt: a * Y1, Y1)
    value, words = diagnose(
        ev, excited=True, failed=True, threshold=0.03, nonlinear_fraction=0.1, departure=dep
    )
    assert value == "unstable" and "predicts the departure" in words


def test_holds_and_the_order_of_severity():
    value, words, ev, _ = judge(lambda a, dt: a * Y1 + 0.01 * a * a * np.cos(T), Y1)
    assert value == "holds", words
    assert diagnose(ev, excited=False, failed=True, threshold=0.03, nonlinear_fraction=0.1)[0] == (
        "not excited"
    )
    assert worst(["holds", "nonlinear", "not excited"]) == "nonlinear"
    assert worst(["holds", "model", "breakpoint"]) == "model"
    assert worst(["unstable", "integration"]) == "integration"
    assert worst([]) == "not excited"
    assert set(DIAGNOSES) == {
        "holds", "nonlinear", "model", "integration", "breakpoint", "unstable", "not excited"
    }  # fmt: skip


def test_a_kink_the_linearisation_found_is_weighed_against_the_even_part():
    """Forward and backward differences that disagree make a failing channel a breakpoint
    unless its even part plainly grows like a² (then the failure is smooth nonlinearity)."""
    kinks = ["udot/u (J33 thrust table)"]
    odd, refined = flights(lambda a, dt: a * Y1 + 3 * a * a * np.cos(T), Y1)
    ev, _ = measure(odd, refined, 1.0, Y1, PEAK)
    kw = {"excited": True, "failed": True, "threshold": 0.03, "nonlinear_fraction": 0.1}
    assert diagnose(ev, **kw, kinks=kinks)[0] == "nonlinear"
    # an odd-only failure (no even part to weigh) on an axis with a kink: the kink explains it
    odd, refined = flights(lambda a, dt: a * Y1 + 0.2 * a**3 * np.cos(T), Y1)
    ev, _ = measure(odd, refined, 1.0, Y1, PEAK)
    value, words = diagnose(ev, **kw, kinks=kinks)
    assert value == "breakpoint" and "J33 thrust table" in words
    assert diagnose(ev, **kw)[0] == "nonlinear"
