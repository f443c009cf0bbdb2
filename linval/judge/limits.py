"""The validity limit and the small-amplitude slope, as pure numbers (no JSBSim, no flights).

One definition, used by the amplitude sweep (:mod:`linval.validation.sweep`, which then
bisects inside the bracket it finds by flying more amplitudes) and by the report (which reads
the limit off the amplitudes a campaign flew, from their stored margins):

* per sign, over the magnitudes flown in ascending order with their margins (measured over
  allowed: ≤ 1 passes; NaN: not judged; ``inf``: the flight left the envelope), the limit is
  the largest magnitude below the first failing one (:func:`grid_bracket`,
  :func:`side_limit`): ``"within"``; every magnitude passed: the largest, ``"above"``; even
  the smallest failed: no value, ``"below"``; the smallest not judged (or none flown):
  ``"none"``;
* the two signs together: the smaller of the two values
  (:attr:`linval.validation.sweep.ValidityLimit.limit`), bounded as :func:`limit_bound` says.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np


def grid_bracket(margins: Sequence[float]) -> tuple[str, int]:
    """Where one sign's limit lies among the magnitudes flown (ascending, with ``margins``).

    Returns
    -------
    (bound, j)
        ``("none", -1)``: nothing flown, or the smallest not judged (NaN); ``("above", n-1)``:
        every magnitude passed; ``("below", 0)``: the smallest failed; ``("within", j)``: the
        magnitudes before ``j`` pass and ``j`` is the first that fails (NaN fails too).
    """
    if not len(margins) or math.isnan(margins[0]):
        return "none", -1
    for j, m in enumerate(margins):
        if not m <= 1.0:
            return ("below", 0) if j == 0 else ("within", j)
    return "above", len(margins) - 1


def side_limit(magnitudes: Sequence[float], margins: Sequence[float]) -> tuple[float | None, str]:
    """One sign's validity limit read off the magnitudes flown (ascending) and their margins:
    the sweep's own (:func:`grid_bracket`) before it bisects."""
    bound, j = grid_bracket(margins)
    if bound == "within":
        return float(magnitudes[j - 1]), "within"
    if bound == "above":
        return float(magnitudes[-1]), "above"
    return None, bound


def limit_bound(bounds: Iterable[str], limit: float | None) -> str:
    """How the limit of both signs (``limit``, the smaller side value) is bounded, from each
    side's bound: ``"above"`` when every side judged passed everything flown, ``"below"`` when
    no side has a value and one failed even its smallest, ``"none"`` when no side has a value
    otherwise, else ``"within"``. A side not flown or not judged (``"none"``) does not count."""
    judged = {b for b in bounds if b and b != "none"}
    if limit is None:
        return "below" if "below" in judged else "none"
    return "above" if judged == {"above"} else "within"


def limit_from_margins(
    amplitudes: Sequence[float], margins: Sequence[float | None]
) -> tuple[float | None, str]:
    """The validity limit of signed amplitudes flown and their margins (≤ 1 passes; ``None``
    or NaN: not judged; ``inf``: left the envelope), as the sweep defines it (module
    docstring): per sign :func:`side_limit`, then the smaller value, bounded by
    :func:`limit_bound`. Zero amplitudes are left out (they have no sign).

    Returns
    -------
    (limit, bound)
        ``limit`` [input unit] or ``None``, and ``"within"``, ``"above"`` (every amplitude
        passed: at least the largest), ``"below"`` (even the smallest failed: less than it)
        or ``"none"``.
    """
    sides = []
    for sign in (1.0, -1.0):
        pts = sorted(
            (abs(a), math.nan if m is None else float(m))
            for a, m in zip(amplitudes, margins, strict=True)
            if a * sign > 0
        )
        sides.append(side_limit([p[0] for p in pts], [p[1] for p in pts]))
    values = [v for v, _ in sides if v is not None]
    limit = min(values) if values else None
    return limit, limit_bound([b for _, b in sides], limit)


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
