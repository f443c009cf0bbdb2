"""The side of a breakpoint at the trim where the flights sit: the u, w, h columns taken there.

A round trim can sit on a breakpoint of JSBSim's piecewise-linear tables (the MD11 at M0.8 /
30000 ft on its CF6-80C2 thrust tables' Mach 0.8 and 30000 ft density altitude), where the
central differences of the linearisation are the mean of two slopes and no tangent exists. The
unforced flight drifts off the trim (rotating Earth) and a small input's flight follows it, so
the flights feel the slopes of one side. :func:`linval.validation.model.validation_model` takes
the breaking columns (:func:`drift_breakpoints` of the linearisation's breakpoint records,
:mod:`linval.nonlinear.breakpoints`) there (:func:`drift_side`, :func:`with_drift_side`), the
drift being :func:`drift_offsets` of the unforced flight (:data:`DRIFT_PROBE_S`), which the
:class:`~linval.validation.validator.Validator` flies only for a trim on a breakpoint.
Measured: docs/validation.md ("a table breakpoint at the trim").
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from linval.linear.model import LinearModel

#: States whose columns a table breakpoint at the trim can break: they move the Mach number and
#: the density altitude, the tables' usual arguments (q and θ do not; the derivatives in the
#: elevator and throttle stay continuous across a breakpoint of a table in Mach).
DRIFT_STATES: tuple[str, ...] = ("u", "w", "h")
_DRIFT_IC = {"u": "ic/u-fps", "w": "ic/w-fps", "h": "ic/h-sl-ft"}
#: Length of the unforced flight whose mean drift says on which side of a breakpoint the
#: flights sit [s] (the default throttle flight, so that its baseline is reused).
DRIFT_PROBE_S: float = 60.0
#: How far from the trim the columns of a breakpoint's side are taken: the drift's direction
#: scaled so that its largest component is this many finite-difference steps.
DRIFT_PROBE_STEPS: float = 4.0
#: The evaluation point is clear of the breakpoint when the row that breaks the most jumps by
#: less than this fraction of its jump at the trim (a breakpoint inside the steps leaves a jump
#: of up to its own; MD11 and 737 at the probe: 4e-6 to 1e-2 of it).
DRIFT_PROBE_CLEAR: float = 0.1
#: Times the drift offset may be doubled to get the evaluation point clear of the breakpoint.
DRIFT_PROBE_DOUBLINGS: int = 6


#: The rows of :func:`drift_columns`, by their names in the breakpoint records.
_DRIFT_ROWS = {"udot": 0, "wdot": 1, "qdot": 2, "thrust": 3}


def drift_breakpoints(found) -> dict[str, tuple[int, float]]:
    """The breakpoint records (``condition["breakpoints"]``, :mod:`linval.nonlinear.breakpoints`)
    in the columns u, w, h: for each such column, the row of :func:`drift_columns` (0-3: u̇,
    ẇ, q̇, T) that breaks the most (largest ``relative_difference``: there the slope jump
    dwarfs the curvature) and its jump ``|forward − backward|``."""
    out: dict[str, tuple[int, float]] = {}
    best: dict[str, float] = {}
    for rec in found or ():
        col, row = rec.get("column"), rec.get("row")
        if col in DRIFT_STATES and row in _DRIFT_ROWS:
            rel = float(rec.get("relative_difference", 0.0))
            if rel > best.get(col, -1.0):
                best[col] = rel
                out[col] = (_DRIFT_ROWS[row], abs(float(rec["forward"]) - float(rec["backward"])))
    return out


def drift_columns(
    session, op, at: Mapping[str, float], steps: Mapping[str, float]
) -> dict[str, dict[str, np.ndarray]]:
    """∂(u̇, ẇ, q̇, T)/∂(u, w, h) by forward, backward and central differences about the trim
    plus the offsets ``at`` (state → [ft/s, ft]), with ``steps`` (state → [ft/s, ft]: those
    of :func:`~linval.validation.model.atmosphere_coupling`);
    T is the total thrust [lbf] at fixed throttle and spool speed. Returns ``{state:
    {"forward", "backward", "central": array [u̇, ẇ, q̇, T]}}``; the session is left at the
    trim."""
    from linval.nonlinear.linearize import TrimSnapshot, ensure_at_trim

    ensure_at_trim(session, op)
    snap = TrimSnapshot(session)
    thrust = [session.node(f"propulsion/engine[{i}]/thrust-lbs") for i in range(session.n_engines)]
    base = {_DRIFT_IC[k]: float(v) for k, v in at.items()}

    def value(state: str | None = None, step: float = 0.0) -> np.ndarray:
        offsets = dict(base)
        if state is not None:
            offsets[_DRIFT_IC[state]] = offsets.get(_DRIFT_IC[state], 0.0) + step
        acc = snap.evaluate(offsets)
        return np.append(acc, sum(n.get_double_value() for n in thrust))

    out = {}
    try:
        mid = value()
        for state in DRIFT_STATES:
            h = float(steps[state])
            plus, minus = value(state, h), value(state, -h)
            out[state] = {
                "forward": (plus - mid) / h,
                "backward": (mid - minus) / h,
                "central": (plus - minus) / (2 * h),
            }
    finally:
        snap.restore()
    return out


def drift_offsets(baseline) -> dict[str, float]:
    """Where the unforced flight sits on average: the time-mean of its ``u, w, h``
    perturbations [ft/s, ft] (a :class:`~linval.response.Response` from the trim)."""
    return {s: float(np.mean(baseline[s])) for s in DRIFT_STATES}


def drift_side(
    session,
    op,
    drift: Mapping[str, float],
    kinked: Mapping[str, tuple[int, float]],
    steps: Mapping[str, float],
) -> dict[str, Any]:
    """The u, w, h columns on the side of the trim's breakpoints where the flights sit.

    A round trim can sit on a table breakpoint (the MD11 at M0.8 / 30000 ft: its engines'
    thrust tables break at Mach 0.8 and at 30000 ft density altitude), where no tangent exists
    and the central difference is the mean of the two slopes. A flight from such a trim does
    not straddle the breakpoint: the unforced flight drifts off the trim (rotating Earth) and a
    small input's flight follows it, so it feels one slope for most of the flight. The columns
    that break (``kinked``, :func:`drift_breakpoints`) are therefore taken by central
    differences about the trim moved along the mean drift ``drift`` (:func:`drift_offsets`),
    scaled to :data:`DRIFT_PROBE_STEPS` of the finite-difference ``steps`` and doubled until
    the differences there are clear of the breakpoint (in each column, the row that breaks the
    most jumps by less than :data:`DRIFT_PROBE_CLEAR` of its jump at the trim).

    Returns ``{"columns": {state: [u̇, ẇ, q̇, T]}, "at": offsets}`` (``columns`` empty and
    ``at`` None when no point clear of the breakpoint was found, or there is no drift).
    """
    at = {s: float(drift.get(s, 0.0)) for s in DRIFT_STATES}
    out: dict[str, Any] = {"columns": {}, "at": None}
    if not kinked or not any(at.values()):
        return out
    # scaling the offset keeps the sign of every quantity linear in u, w, h (Mach, density),
    # so the side of each breakpoint; staying close keeps the slopes the trim's (the curvature
    # over the mean drift itself, 4.8 ft/s and 128 ft on the 737 at M0.75 / 30000 ft, is not
    # negligible)
    scale = DRIFT_PROBE_STEPS / max(abs(at[s]) / steps[s] for s in DRIFT_STATES)
    for _ in range(DRIFT_PROBE_DOUBLINGS + 1):
        point = {s: v * scale for s, v in at.items()}
        cols = drift_columns(session, op, point, steps)
        if all(
            abs(cols[s]["forward"][i] - cols[s]["backward"][i]) <= DRIFT_PROBE_CLEAR * jump
            for s, (i, jump) in kinked.items()
        ):
            out["columns"] = {s: cols[s]["central"] for s in kinked}
            out["at"] = point
            return out
        scale *= 2.0
    return out


def with_drift_side(model: LinearModel, side: Mapping[str, Any]) -> LinearModel:
    """``model`` with the ``u, w, h`` columns of ``u̇, ẇ, q̇`` and of the thrust output ``tau``
    replaced by those of :func:`drift_side` (no change when it found none)."""
    cols = side.get("columns") or {}
    cond = {"drift_side": side.get("at")}
    if not cols:
        return model.with_matrices(condition=cond)
    A, C = model.A, model.C
    rows = [model.state_index(r) for r in ("u", "w", "q")]
    for s, col in cols.items():
        if s not in model.states:
            continue
        j = model.state_index(s)
        A[rows, j] = col[:3]
        if "tau" in model.outputs:
            C[model.output_index("tau"), j] = col[3]
    return model.with_matrices(A=A, C=C, condition=cond)
