"""The engine-lag fit itself (linval.nonlinear.engine.lag), on records made here."""

from __future__ import annotations

import numpy as np
import pytest

from linval.nonlinear.engine.lag import EngineFit, fit_first_order


def test_fit_recovers_a_known_first_order_lag_with_and_without_delay():
    t = np.arange(0, 8, 1 / 240)
    k, T, d, eps = 1234.0, 0.7, 0.25, 0.02
    y = k * eps * -np.expm1(-np.clip(t - d, 0, None) / T)
    kf, Tf, df, rms, fit = fit_first_order(t, y, eps, delay=True)
    np.testing.assert_allclose([kf, Tf, df], [k, T, d], rtol=1e-6)
    assert rms < 1e-6 and fit > 99.999
    # without the delay term the same data is fitted worse, never better
    _, _, d0, rms0, fit0 = fit_first_order(t, y, eps)
    assert d0 == 0.0 and rms0 > 100 * rms and fit0 < fit


def test_a_response_the_lag_cannot_describe_is_flagged():
    t = np.arange(0, 10, 0.01)
    y = 100 * (1 - np.exp(-t / 2)) - 300 * t * np.exp(-t)  # dips first, then recovers
    k, T, d, rms, fit = fit_first_order(t, y, 0.01)
    f = EngineFit(k, T, d, rms, fit, 0.01, "turboprop", t, y)
    assert not f.adequate


def test_fit_refuses_a_step_that_did_nothing():
    with pytest.raises(Exception, match="did not change"):
        fit_first_order(np.arange(5.0), np.zeros(5), 0.01)
