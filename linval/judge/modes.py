"""Modes from a free response, next to the linear model's eigenvalues, and their judgement.

:func:`estimate_poles` finds the continuous-time poles of the free response after the input
(the matrix-pencil method, several channels sharing the poles, decimated to
:data:`MODE_SAMPLES`); :func:`estimate_modes` matches them to the named linear poles and judges
the oscillatory ones against a :class:`~linval.judge.tolerance.ToleranceSet`'s mode tolerances
(period, and time to half amplitude or damping ratio, as Part 60 allows); real modes (roll,
spiral) are matched and reported only. Each result is a :class:`ModeEstimate`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from linval.judge.metrics import jsonable
from linval.judge.sets import OWN, P60
from linval.judge.tolerance import ToleranceSet
from linval.response import Response

#: Samples of the free response used to estimate modes (after decimation).
MODE_SAMPLES = 200


# -- modes from a response -------------------------------------------------------------------
@dataclass(frozen=True)
class ModeEstimate:
    """An oscillatory mode: the linear eigenvalue next to the one estimated from JSBSim."""

    name: str
    wn_linear: float
    zeta_linear: float
    wn_nonlinear: float
    zeta_nonlinear: float
    period_linear: float
    period_nonlinear: float
    passed: bool | None
    reasons: tuple[str, ...] = ()
    rule: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {k: jsonable(v) for k, v in self.__dict__.items()}


def estimate_poles(y: np.ndarray, dt: float, order: int) -> np.ndarray:
    """Continuous-time poles of a free response by the matrix-pencil method [1/s].

    ``y`` has shape (nsig, n): several channels of the same free response share its poles,
    which makes the estimate robust. ``order`` is the number of poles sought.
    """
    y = np.atleast_2d(y)
    n = y.shape[1]
    # Pencil parameter: n/3 is the textbook choice, capped because only 2·order + margin
    # columns carry information and the SVD cost grows with the cube of the width.
    L = min(n // 3, max(4 * order, 24))
    if n < 2 * order + 2:
        return np.array([], dtype=complex)
    # Stack the Hankel matrices of every channel (scaled to unit RMS) side by side.
    blocks = []
    for row in y:
        s = np.sqrt(np.mean(row * row))
        if s == 0:
            continue
        r = row / s
        blocks.append(np.lib.stride_tricks.sliding_window_view(r, L + 1))
    if not blocks:
        return np.array([], dtype=complex)
    H = np.vstack(blocks)
    Y0, Y1 = H[:, :-1], H[:, 1:]
    from linval._blas import single_thread

    with single_thread():  # a tall, thin SVD: threads only spin on it (linval._blas)
        U, sv, Vt = np.linalg.svd(Y0, full_matrices=False)
    order = min(order, int(np.sum(sv > sv[0] * 1e-10)))
    if order == 0:
        return np.array([], dtype=complex)
    Ur, Sr, Vr = U[:, :order], sv[:order], Vt[:order].T
    Z = np.diag(1 / Sr) @ Ur.T @ Y1 @ Vr
    z = np.linalg.eigvals(Z)
    z = z[np.abs(z) > 0]
    return np.log(z.astype(complex)) / dt


def estimate_modes(
    reference: Response,
    linear_poles: Sequence[tuple[str, complex]],
    t_start: float,
    tolerance: ToleranceSet,
    channels: Iterable[str] = ("u", "alpha", "q", "theta"),
    judge: Iterable[str] | None = None,
    judged_only: bool = False,
) -> list[ModeEstimate]:
    """Estimate the modes of the free response after ``t_start`` and match them.

    Oscillatory linear poles are judged against the tolerance; real ones (given by a lateral
    case: roll, spiral) are matched to the nearest real estimate and reported only.

    Parameters
    ----------
    reference : Response
        The nonlinear response (perturbations).
    linear_poles : sequence of (name, pole)
        Named oscillatory linear poles (upper half-plane) to look for [1/s].
    t_start : float
        When the input has ended and the response is free [s].

    A mode is only estimated when the free window holds at least one of its periods. With
    ``judged_only``, the modes outside ``judge`` are left out (and nothing is estimated when
    no judged mode remains); those estimated are the same as without.
    """
    mask = reference.time >= t_start
    window = reference.time[mask]
    chans = [c for c in channels if c in reference]
    if window.size < 20 or not chans:
        return []
    span = float(window[-1] - window[0])
    # the pencil's order follows every mode asked for (so that an estimate does not depend on
    # which of them the window can show) ...
    order = min(2 * len(linear_poles) + 4, 12)
    # ... but only the modes the window can show (one period, or one time constant) are
    # matched below, and without any the estimate is not made at all
    linear_poles = [(n, p) for n, p in linear_poles if p.real != 0 or p.imag != 0]
    linear_poles = [
        (n, p)
        for n, p in linear_poles
        if (2 * math.pi / abs(p.imag) if p.imag else 1.0 / abs(p.real)) <= span
    ]
    if judged_only and judge is not None:
        linear_poles = [(n, p) for n, p in linear_poles if n in judge]
    if not linear_poles:
        return []
    # Decimate so the window holds about MODE_SAMPLES samples: the pencil's cost grows fast
    # with n, and 200 samples still resolve a short period over a 20 s window.
    step = max(1, window.size // MODE_SAMPLES)
    y = np.array([reference[c][mask][::step] for c in chans])
    dt = reference.dt * step
    poles = estimate_poles(y, dt, order=order)
    out = []
    for name, p in linear_poles:
        if p.imag == 0:  # a real mode (roll subsidence, spiral): reported, not judged
            est = _real_mode(name, complex(p), poles, span)
            if est is not None:
                out.append(est)
            continue
        wn_l = abs(p)
        zeta_l = -p.real / wn_l if wn_l else math.nan
        period_l = 2 * math.pi / abs(p.imag) if p.imag else math.inf
        if period_l > span or poles.size == 0:
            continue
        cand = poles[poles.imag > 0]
        if cand.size == 0:
            continue
        q = cand[np.argmin(np.abs(cand - p))]
        wn_n = float(abs(q))
        zeta_n = float(-q.real / wn_n)
        period_n = float(2 * math.pi / abs(q.imag))
        passed, why, used = _judge_mode(tolerance, p, q, name)
        rule = _mode_rule(tolerance, name, used)
        if judge is not None and name not in judge:
            by = tolerance.test or tolerance.name
            passed, why, rule = None, (), f"reported, not judged by {by}"
        out.append(
            ModeEstimate(name, wn_l, zeta_l, wn_n, zeta_n, period_l, period_n, passed, why, rule)
        )
    return out


#: A real estimated pole further than this fraction of |λ| from the linear root is not taken
#: as its estimate (the mode was not excited enough to be resolved).
REAL_MODE_MATCH_REL = 0.5


def _real_mode(name: str, p: complex, poles: np.ndarray, span: float) -> ModeEstimate | None:
    """The estimated real pole nearest the linear real pole ``p``, if the window holds one of
    its time constants. ``wn`` is |λ| and ``zeta`` is +1 for a decaying root, −1 for a
    diverging one (so that :func:`linval.report.figures.poles.pole` gives the root back)."""
    if p.real == 0 or 1.0 / abs(p.real) > span or poles.size == 0:
        return None
    real = poles[np.abs(poles.imag) <= 1e-6 * np.abs(poles) + 1e-12].real
    if real.size == 0:
        return None
    q = float(real[np.argmin(np.abs(real - p.real))])
    if abs(q - p.real) > REAL_MODE_MATCH_REL * abs(p.real):
        return None  # nothing near it: a weakly excited mode, not a measurement
    sign = lambda x: 1.0 if x < 0 else -1.0  # noqa: E731
    return ModeEstimate(
        name,
        abs(p.real),
        sign(p.real),
        abs(q),
        sign(q),
        math.inf,
        math.inf,
        None,
        (),
        "reported, not judged (a real mode: Part 60 judges roll and spiral through p and φ)",
    )


def _mode_rule(tol: ToleranceSet, name: str, used: str) -> str:
    """``"part60 2.c.9: period ±10 %, and time to ½ amplitude ±10 % or ζ ±0.02 (ζ used)"``."""
    if tol.mode_period_rel is None:
        return f"not judged: {tol.name} has no mode bounds"
    if tol.name in (P60, "linval") and name == "phugoid":
        src = f"{P60} 2.c.9"
    elif tol.name == "linval":
        src = f"{OWN}, 2.c.9's bounds"
    else:
        src = tol.name
    parts = [f"period ±{100 * tol.mode_period_rel:g} %"]
    if name in tol.mode_period_abs:
        parts = [
            f"period ±{tol.mode_period_abs[name]:g} s or ±{100 * tol.mode_period_rel:g} "
            "%, the larger"
        ]
    alts = []
    if tol.mode_t_half_rel is not None:
        alts.append(f"time to half amplitude ±{100 * tol.mode_t_half_rel:g} %")
    if tol.mode_zeta_abs is not None:
        alts.append(f"damping ratio ±{tol.mode_zeta_abs:g}")
    if alts:
        parts.append(" or ".join(alts))
    return f"{src}: " + ", and ".join(parts) + (f" ({used})" if used else "")


def _judge_mode(
    tol: ToleranceSet, p: complex, q: complex, name: str = ""
) -> tuple[bool | None, tuple[str, ...], str]:
    """The verdict on one estimated mode, why not, and which damping alternative held."""
    if tol.mode_period_rel is None:
        return None, (), ""
    why = []
    per_l, per_n = 2 * math.pi / abs(p.imag), 2 * math.pi / abs(q.imag)
    allowed = tol.mode_period_rel * per_l
    bound = f"±{100 * tol.mode_period_rel:g} %"
    if name in tol.mode_period_abs and tol.mode_period_abs[name] > allowed:
        allowed = tol.mode_period_abs[name]  # the less restrictive alternative
        bound = f"±{allowed:g} s, the larger of ±{allowed:g} s and {bound}"
    if abs(per_n - per_l) > allowed:
        why.append(f"period {per_n:.2f} s vs linear {per_l:.2f} s ({bound})")
    ok_half = ok_zeta = False
    if tol.mode_t_half_rel is not None and p.real != 0 and q.real != 0:
        th_l, th_n = math.log(2) / abs(p.real), math.log(2) / abs(q.real)
        ok_half = abs(th_n - th_l) <= tol.mode_t_half_rel * th_l and (p.real < 0) == (q.real < 0)
    if tol.mode_zeta_abs is not None:
        ok_zeta = abs(-q.real / abs(q) + p.real / abs(p)) <= tol.mode_zeta_abs
    if not (ok_half or ok_zeta):
        why.append(
            f"damping ζ {-q.real / abs(q):.3f} vs linear {-p.real / abs(p):.3f}: "
            "neither its time to half amplitude nor its damping ratio holds"
        )
    used = (
        "time to half amplitude holds"
        if ok_half
        else "the damping-ratio alternative was used"
        if ok_zeta
        else ""
    )
    return (not why), tuple(why), used
