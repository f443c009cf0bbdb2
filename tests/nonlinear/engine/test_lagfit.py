"""The lag fit without scipy.optimize (linval.nonlinear.engine._lagfit): a known
lag recovered, least squares matched, the grid's minimum to the bit.
"""

from __future__ import annotations

import pytest


# -- the engine lag fit without scipy.optimize ---------------------------------------------------
@pytest.mark.usefixtures("no_user_aircraft")
def test_lag_fit_recovers_a_known_lag_and_beats_or_equals_least_squares():
    import numpy as np
    from scipy.optimize import least_squares

    from linval.nonlinear.engine._lagfit import fit_lag

    t = np.arange(0, 60, 1 / 120)
    for k, T in ((8400.0, 0.35), (903.0, 1.48), (-250.0, 12.0)):
        y = 0.01 * k * -np.expm1(-t / T)
        kf, Tf = fit_lag(t, y, 0.01, T_min=1e-5)
        assert kf == pytest.approx(k, rel=1e-9) and Tf == pytest.approx(T, rel=1e-9)
    # noisy, not exactly first order: the residual is at most least_squares' own
    rng = np.random.default_rng(3)
    y = 0.01 * 8000.0 * -np.expm1(-np.clip(t - 0.2, 0, None) / 0.8) + rng.normal(0, 0.5, t.size)
    kf, Tf = fit_lag(t, y, 0.01, T_min=1e-5)

    def res(p):
        return 0.01 * p[0] * -np.expm1(-t / p[1]) - y

    ref = least_squares(res, [y[-1] / 0.01, 1.0], bounds=([-np.inf, 1e-5], [np.inf, np.inf]))
    assert (res([kf, Tf]) ** 2).sum() <= (res(ref.x) ** 2).sum() * (1 + 1e-12)
    assert Tf == pytest.approx(ref.x[1], rel=1e-4)


@pytest.mark.usefixtures("no_user_aircraft")
@pytest.mark.parametrize("n", [3, 300, pytest.param(14401, marks=pytest.mark.slow)])
def test_lag_fit_grid_finds_the_point_by_point_minimum_to_the_bit(n):
    """The grid of the lag fit, evaluated as matrix rows to choose its candidates, ends on the
    same grid point and the same SSE bits as evaluating every point with ``_sse``: on clean,
    noisy and quantised lags, a step within a frame, a flat record and one holding a NaN."""
    import math

    import numpy as np

    from linval.nonlinear.engine import _lagfit

    rng = np.random.default_rng(n)
    t = np.arange(n) / 240
    records = []
    for T in (3e-5, 0.004, 0.05, 0.8, 15.0):
        clean = 0.01 * 8400.0 * -np.expm1(-t / T)
        records += [clean, clean + rng.normal(0, 0.3, n), np.round(clean, 1)]
    records += [np.where(t > 0, 84.0, 0.0), np.zeros(n), np.where(t > 0.5 * t[-1], np.nan, t)]
    for y in records:
        logs = np.linspace(math.log(1e-5), math.log(max(100 * t[-1], 1e-4)), _lagfit.GRID)
        each = [_lagfit._sse(t, y, 0.01, math.exp(v))[0] for v in logs]
        i = int(np.argmin(each))
        got_i, got_sse = _lagfit._grid_min(t, y, 0.01, logs)
        assert got_i == i
        assert np.array([got_sse]).tobytes() == np.array([each[i]]).tobytes()
