"""Flights of the engine alone: the airframe frozen at the trim, so thrust answers the throttle.

:data:`FREEZE` (``simulation/models/FGPropagate/enabled = 0``) stops the states moving while
every other model still runs, so the engines keep seeing the trim airspeed and altitude
(``forces/hold-down`` would zero the airspeed); :data:`FUEL_FREEZE` keeps the mass. What the
engine models (:mod:`.lag`, :mod:`.propeller`, :mod:`.spool`) share:

* the throttles and the thrust read (:func:`throttle_nodes`, :func:`thrust_reader`,
  :func:`thrust_props`), and frames flown through the flights' own recording loop
  (:func:`fly_reads`, :func:`fly_frames`);
* :func:`run_until_settled` — record a thrust change until it has settled
  (:data:`SETTLE_RTOL` over :data:`SETTLE_WINDOW`, at least :data:`TAIL_FACTOR` rise times),
  or back to the trim throttle (:data:`RESTORE_RTOL`);
* :class:`EngineModelError` — linval has no honest linear model of this engine.
"""

from __future__ import annotations

import math

import numpy as np

from linval.errors import LinvalError
from linval.nonlinear.session import Session

#: Without a given duration, record until the thrust has changed by less than
#: SETTLE_RTOL·|Δτ| over the last SETTLE_WINDOW seconds (at least MIN_DURATION, at most
#: MAX_DURATION). 1e-4 of the change is far below any fit residual seen (≥ 0.1 %); the window
#: is a third of the slowest lag seen (c172p, 1.5 s), whose change over it is then ~0.3 of
#: what is left, so stopping leaves < 3e-4 of Δτ unrecorded.
SETTLE_RTOL: float = 1e-4
SETTLE_WINDOW: float = 0.5
#: ... and at least TAIL_FACTOR times the time the thrust took to reach 63 % of its current
#: change: a first-order lag seen for 10 T is within e⁻¹⁰ of its final value, and the fit
#: then weighs rise and tail as for a lag (a shorter tail let the c172p's S-shaped response
#: pull k_tau 9 % above the settled change; at 10·t63 it is within 2 %).
TAIL_FACTOR: float = 10.0
MIN_DURATION: float = 1.0
MAX_DURATION: float = 60.0
#: Settling tolerance when stepping back to the trim throttle: tighter, because what is left
#: of the step stays in the trim (piston lag: ~1e-7 of Δτ costs ~20 s of simulated time and
#: leaves u̇ within ~1e-8 ft/s² of the trim's).
RESTORE_RTOL: float = 1e-7

#: Frames run at the trim throttle, airframe frozen, before the step. Measured trap: in the
#: first frame after a trim (or run_ic) JSBSim's turbines still jump straight to the N2 of the
#: commanded throttle (their trim behaviour), so a step in that frame looks instantaneous
#: (A4: Tτ = 0.0004 s instead of 0.1 s for a 10 % step). One frame clears it; 2 for margin.
PRE_FRAMES: int = 2

FREEZE = "simulation/models/FGPropagate/enabled"
FUEL_FREEZE = "propulsion/fuel_freeze"


def engine_kind(session: Session) -> str:
    kinds = sorted({e.kind for e in session.engines})
    return "+".join(kinds) if kinds else "none"


def throttle_nodes(session: Session) -> list:
    return [session.node(f"fcs/throttle-cmd-norm[{i}]") for i in range(session.n_engines)]


def thrust_props(session: Session) -> list[str]:
    return [f"propulsion/engine[{i}]/thrust-lbs" for i in range(session.n_engines)]


def thrust_reader(session: Session):
    nodes = [session.node(p) for p in thrust_props(session)]
    return lambda: sum(n.get_double_value() for n in nodes)


def fly_reads(session: Session, props: list[str], n: int) -> np.ndarray:
    """Run ``n`` frames and read ``props`` after each: an array ``(n, len(props))``.

    The frames are flown by the flights' recording loop (:func:`linval.nonlinear.fly.stepper`),
    not by a Python loop around ``run()`` and the reads: the same calls and values, in less
    time a frame.
    """
    from linval.nonlinear.fly import stepper

    if n <= 0:
        return np.zeros((0, len(props)))
    buf = bytearray(8 * len(props) * (n + 1))  # sample r (after r frames) at row r
    stepper(session, (), props, 1, True)(1, n + 1, buf)
    return np.frombuffer(buf, dtype=np.float64).reshape(n + 1, len(props))[1:]


def thrust_sum(reads: np.ndarray) -> np.ndarray:
    """The engines' thrusts (columns, in engine order) summed as :func:`thrust_reader`'s
    ``sum()`` sums them: from the integer 0 (so -0.0 becomes 0.0), left to right."""
    total = np.zeros(reads.shape[0])
    for j in range(reads.shape[1]):
        total = total + reads[:, j]
    return total


def fly_frames(session: Session, n: int) -> np.ndarray:
    """Run ``n`` frames: the total thrust after each [lbf], as :func:`thrust_reader` sums it
    (the same bits), flown by the recording loop (:func:`fly_reads`; without engines the
    frames still run, and the thrust is 0)."""
    return thrust_sum(fly_reads(session, thrust_props(session), n))


def run_until_settled(
    session: Session,
    thrust,
    base: float,
    duration: float | None,
    scale: float = 0.0,
    rtol: float = SETTLE_RTOL,
    min_duration: float = MIN_DURATION,
) -> np.ndarray:
    """Run frames recording ``thrust() − base`` until settled (or for ``duration`` [s]).

    Settled: the last :data:`SETTLE_WINDOW` changed it by at most
    ``rtol · max(scale, max |thrust − base|)`` [lbf].
    """
    dt = session.dt
    window = max(round(SETTLE_WINDOW / dt), 1)
    if duration is not None:
        n_max = n_min = round(duration / dt)
    else:
        n_min, n_max = round(min_duration / dt), round(MAX_DURATION / dt)
    y = np.empty(n_max + 1)
    y[0] = thrust() - base
    peak = abs(float(y[0]))
    k = 0
    while k < n_max:
        # the frames up to the next settling check (a whole number of windows) or the end
        end = min(n_max, (k // window + 1) * window)
        part = fly_frames(session, end - k) - base
        y[k + 1 : end + 1] = part
        # the running maximum, NaN skipped as max(peak, nan) skips it
        peak = max(peak, float(np.fmax.reduce(np.abs(part))))
        k = end
        if duration is None and k >= n_min and k % window == 0:
            change = abs(y[k] - y[k - window])
            if change <= rtol * max(scale, peak, 1e-9) and k >= TAIL_FACTOR * _k63(y[: k + 1]):
                break
    return y[: k + 1].copy()


def _k63(y: list[float]) -> int:
    """Frames the record took to first cover 63 % of its change so far."""
    arr = np.abs(np.asarray(y) - y[0])
    if arr[-1] == 0:
        return 0
    return int(np.argmax(arr >= (1 - math.exp(-1)) * arr[-1]))


class EngineModelError(LinvalError):
    """linval has no honest linear model of this engine (the reason says why)."""
