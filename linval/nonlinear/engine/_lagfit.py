"""Least-squares fit of a first-order lag to a step response, with numpy alone.

``τ(t) = k ε (1 − exp(−t/T))`` is linear in ``k``: for a given ``T`` the best ``k`` is a
projection, so the fit is a one-dimensional search over ``T`` (variable projection). This is
what :func:`linval.nonlinear.engine.lag.fit_first_order` does without a dead time, instead of
``scipy.optimize.least_squares``, whose import (it pulls in scipy.fft, special, spatial for
linprog and shgo) was most of one ``linval validate``'s start-up.
"""

from __future__ import annotations

import math

import numpy as np

#: Points of the coarse logarithmic grid over ``T`` that brackets the minimum.
GRID = 241

#: Relative width in ``T`` at which the golden-section refinement stops.
RTOL = 1e-12


def _sse(t: np.ndarray, y: np.ndarray, step: float, T: float) -> tuple[float, float]:
    """``(sum of squared residuals, best k)`` for lag ``T``."""
    phi = step * -np.expm1(-t / T)
    pp = float(phi @ phi)
    if pp == 0.0:
        return float(y @ y), 0.0
    k = float(phi @ y) / pp
    r = k * phi - y
    return float(r @ r), k


#: Grid points × samples evaluated at once by :func:`_grid_min` (bounds its memory).
_BLOCK_ELEMENTS = 1 << 13
#: A grid point whose SSE, evaluated for the whole grid at once, exceeds the grid's least by
#: more than this fraction of ``y·y`` cannot be the least of :func:`_sse`'s values: the two
#: evaluations differ by rounding alone, at most ~2·n·ε of ``y·y`` (3e-12 for the longest
#: record an engine identification takes, 60 s at 1/240 s).
_CANDIDATE_MARGIN = 1e-9


def _grid_min(t: np.ndarray, y: np.ndarray, step: float, logs: np.ndarray) -> tuple[int, float]:
    """``(i, sse)``: the first grid point of least :func:`_sse` and that SSE, exactly as
    ``np.argmin([_sse(t, y, step, exp(v))[0] for v in logs])`` finds it.

    The grid's SSEs are computed at once, as matrix rows (one call per grid point would
    be a visible share of a condition's preparation), to find the few points within rounding of
    the least;
    only those are evaluated again by :func:`_sse`, whose values decide, so the point and the
    value are the same bits as the point-by-point search.
    """
    n = t.size
    rows = max(1, _BLOCK_ELEMENTS // max(n, 1))
    approx = np.empty(logs.size)
    for r0 in range(0, logs.size, rows):
        # in place in one block-sized array (rounded otherwise than _sse: only to choose)
        phi = np.multiply.outer(-np.exp(-logs[r0 : r0 + rows]), t)
        np.expm1(phi, out=phi)
        phi *= -step
        pp = np.einsum("ij,ij->i", phi, phi)
        with np.errstate(divide="ignore", invalid="ignore"):
            k = np.where(pp == 0.0, 0.0, (phi @ y) / pp)
        phi *= k[:, None]
        phi -= y  # the residuals
        approx[r0 : r0 + rows] = np.where(pp == 0.0, float(y @ y), np.einsum("ij,ij->i", phi, phi))
    least = float(np.min(approx))
    if math.isfinite(least):
        candidates = np.flatnonzero(approx <= least + _CANDIDATE_MARGIN * float(y @ y))
    else:  # NaN or inf in the record: the point-by-point search, whatever it finds
        candidates = np.arange(logs.size)
    exact = [_sse(t, y, step, math.exp(logs[j]))[0] for j in candidates]
    j = int(np.argmin(exact))
    return int(candidates[j]), exact[j]


def fit_lag(t, y, step: float, *, T_min: float, T_max: float | None = None) -> tuple[float, float]:
    """``(k [lbf], T [s])`` minimising ``Σ (k ε (1 − e^{−t/T}) − y)²`` over ``T ≥ T_min``.

    A logarithmic grid from ``T_min`` to ``T_max`` (default 100 × the record length) finds the
    best grid point; golden-section search on ``log T`` between its neighbours refines it to
    :data:`RTOL`. The residual of a first-order fit is unimodal in ``T`` for a monotone step
    response; the grid makes a poor start impossible.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    span = float(t[-1] - t[0]) if t.size > 1 else 1.0
    hi = T_max if T_max is not None else max(100.0 * span, 10.0 * T_min)
    logs = np.linspace(math.log(T_min), math.log(hi), GRID)
    i, sse_i = _grid_min(t, y, step, logs)
    a, b = logs[max(i - 1, 0)], logs[min(i + 1, GRID - 1)]
    g = (math.sqrt(5.0) - 1.0) / 2.0
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = _sse(t, y, step, math.exp(c))[0], _sse(t, y, step, math.exp(d))[0]
    while b - a > RTOL:
        if fc <= fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = _sse(t, y, step, math.exp(c))[0]
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = _sse(t, y, step, math.exp(d))[0]
    best = min((logs[i], sse_i), (c, fc), (d, fd), key=lambda p: p[1])[0]
    T = math.exp(best)
    return _sse(t, y, step, T)[1], T
