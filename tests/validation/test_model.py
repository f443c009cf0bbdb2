"""The condition's model for one manoeuvre (linval.validation.model): which manoeuvres are
throttle steps, and the τ state with another time constant, on models made here."""

from __future__ import annotations

import math

import numpy as np
import pytest

from linval.linear.augment import add_engine_lag
from linval.linear.model import LinearModel
from linval.manoeuvres import Doublet, Manoeuvre, Step
from linval.validation.model import throttle_step, with_engine_lag


def test_throttle_step_amplitude():
    assert throttle_step(Manoeuvre({"epsilon": Step(0.05)})) == 0.05
    assert throttle_step(Manoeuvre({"epsilon": Step(0.05)}).scaled(-0.5)) == -0.025
    assert throttle_step(Manoeuvre({"epsilon": Doublet(0.05)})) is None
    assert throttle_step(Manoeuvre({"eta": Step(0.01)})) is None
    assert throttle_step(Manoeuvre({"eta": Step(0.01), "epsilon": Step(0.05)})) is None


def test_with_engine_lag_keeps_the_gain_and_every_other_row():
    A = np.array([[-0.02, 0.05], [-0.3, -1.1]])
    air = LinearModel.from_matrices(
        A,
        np.array([[0.0, 1e-3], [-5.0, -2e-4]]),
        np.eye(2),
        np.zeros((2, 2)),
        states=["u", "w"],
        inputs=["eta", "tau"],
        outputs=["u", "w"],
    )
    m = add_engine_lag(air, 8000.0, 3e-4)
    m2 = with_engine_lag(m, 0.06)
    it, ie = m.state_index("tau"), m.input_index("epsilon")
    assert m2.A[it, it] == pytest.approx(-1 / 0.06) and m2.B[it, ie] == pytest.approx(8000 / 0.06)
    keep = np.ones(m.A.shape, bool)
    keep[it, it] = False
    np.testing.assert_array_equal(m2.A[keep], m.A[keep])
    other = np.ones(m.B.shape, bool)
    other[it, ie] = False
    np.testing.assert_array_equal(m2.B[other], m.B[other])
    np.testing.assert_array_equal(m2.C, m.C)
    np.testing.assert_array_equal(m2.D, m.D)
    # the steady thrust per unit throttle is kτ either way
    dc = lambda mm: -(mm.A[it, it] ** -1) * mm.B[it, ie]  # noqa: E731
    assert dc(m2) == pytest.approx(dc(m)) == pytest.approx(8000.0)
    assert m2.condition["engine_lag_s"] == 0.06 and math.isfinite(m2.A[it, it])
