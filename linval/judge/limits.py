"""A validity limit and a small-amplitude slope, read off per-amplitude results (pure numpy).

* :func:`limit_from_margins` — the largest amplitude whose margin (measured over allowed) is
  still ≤ 1, interpolated in log-log between the last passing and the first failing magnitude,
  and how it is bounded (``"within"``, ``"above"``, ``"below"``, ``"none"``);
* :func:`fit_slope` — the log-log slope of peak error against amplitude over the smallest
  magnitudes: about 2 when the linear model is the nonlinear one's tangent, about 1 when they
  disagree even in the limit.

For results that can no longer fly: the report draws limits and slopes from a store's margins
with these, so it needs no validation import. A live sweep refines its limits by bisection,
flying more amplitudes (:mod:`linval.validation.sweep`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def limit_from_margins(
    amplitudes: Sequence[float], margins: Sequence[float | None]
) -> tuple[float | None, str]:
    """The validity limit interpolated from per-amplitude margins (≤ 1 passes).

    Between the largest passing and the smallest failing magnitude the crossing of margin 1 is
    interpolated in log-log (the error grows like a power of the amplitude).

    Returns
    -------
    (limit, bound)
        ``limit`` [input unit] and ``"within"``, ``"above"`` (every amplitude passed: at least
        the largest), ``"below"`` (even the smallest failed: less than it) or ``"none"``.
    """
    pts = sorted(
        (abs(a), m)
        for a, m in zip(amplitudes, margins, strict=True)
        if m is not None and math.isfinite(m) and a != 0
    )
    if not pts:
        return None, "none"
    a = np.array([p[0] for p in pts])
    m = np.array([p[1] for p in pts])
    fail = np.nonzero(m > 1.0)[0]
    if fail.size == 0:
        return float(a[-1]), "above"
    j = int(fail[0])
    if j == 0:
        return float(a[0]), "below"
    a0, a1, m0, m1 = a[j - 1], a[j], max(m[j - 1], 1e-300), m[j]
    if a1 == a0 or m0 <= 0:
        return float(a0), "within"
    x = math.log(a0) + (math.log(a1) - math.log(a0)) * (0 - math.log(m0)) / (
        math.log(m1) - math.log(m0)
    )
    return float(math.exp(x)), "within"


def fit_slope(amplitudes: Sequence[float], errors: Sequence[float], points: int = 3) -> float:
    """Log-log slope of peak error against |amplitude| over the smallest ``points`` magnitudes
    (both signs pooled); NaN with fewer than two distinct magnitudes."""
    pts = sorted(
        (abs(a), e)
        for a, e in zip(amplitudes, errors, strict=True)
        if a != 0 and e is not None and math.isfinite(e) and e > 0
    )
    mags = sorted({p[0] for p in pts})[:points]
    sel = [p for p in pts if p[0] in mags]
    if len(mags) < 2:
        return math.nan
    x = np.log([p[0] for p in sel])
    y = np.log([p[1] for p in sel])
    return float(np.polyfit(x, y, 1)[0])
