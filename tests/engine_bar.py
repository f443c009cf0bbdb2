"""The bar of issue 14, measured: model error with the integration error removed.

For an input of amplitude a, JSBSim is flown at +a and −a; the odd part
``(y(a) − y(−a))/2`` is first order in a (plus a³ terms), so ``odd − ŷ`` is the model's
error plus JSBSim's integration error. That error is first order in dt, so flying at dt and
dt/2 and extrapolating, ``e(0) ≈ 2 e(dt/2) − e(dt)`` (Richardson), leaves the model error.
Reported per channel as ``max_t |e(0)| / max_t |ŷ|`` [%] — the sweep's "odd mismatch" with
the integration error taken out.

Run as a script for the table quoted in docs/linearize.md::

    python tests/engine_bar.py c172p 5000 100
"""

from __future__ import annotations

import math
import sys

import numpy as np

#: Channels the bar is stated for.
BAR_CHANNELS = ("u", "h", "theta")


def _validators(dt: float):
    from linval.validation.validator import RECORD_EVERY, Validator

    # same recording grid at dt and dt/2: record every RECORD_EVERY-th step at dt
    return (
        Validator(dt=dt, record_every=RECORD_EVERY),
        Validator(dt=dt / 2, record_every=2 * RECORD_EVERY),
    )


def odd_errors(
    condition, spec: dict, *, dt: float | None = None, channels=BAR_CHANNELS
) -> dict[str, dict[str, float]]:
    """Relative odd mismatch at dt, at dt/2 and extrapolated to dt → 0, per channel [%].

    Parameters
    ----------
    condition : FlightCondition
    spec : dict
        A manoeuvre spec for :func:`linval.validation.validator.manoeuvre_from_spec`
        (amplitude > 0).
    dt : float, optional
        Base time step [s] (default linval's).
    """
    from linval.nonlinear.session import DEFAULT_DT

    dt = dt or DEFAULT_DT
    errs = {}
    pred = None
    for tag, v in zip(("dt", "dt/2"), _validators(dt), strict=True):
        (yp, lp), (ym, _) = _both_signs(v, condition, spec)
        errs[tag] = {c: (yp[c] - ym[c]) / 2 - lp[c] for c in channels}
        if pred is None:
            pred = {c: lp[c] for c in channels}
    out = {}
    for c in channels:
        scale = float(np.max(np.abs(pred[c])))
        e1, e2 = errs["dt"][c], errs["dt/2"][c]
        n = min(e1.size, e2.size)
        e0 = 2 * e2[:n] - e1[:n]
        out[c] = {
            "dt": 100 * float(np.max(np.abs(e1))) / scale,
            "dt/2": 100 * float(np.max(np.abs(e2))) / scale,
            "model": 100 * float(np.max(np.abs(e0))) / scale,
        }
    return out


def fly_both_axes(v, condition, spec: dict):
    """JSBSim's perturbations from the trim with the lateral channels recorded too (a 6-DoF
    model's rows read the lateral states), flown by validator ``v``."""
    from linval.nonlinear.fly import fly
    from linval.validation.validator import manoeuvre_from_spec

    m = manoeuvre_from_spec(spec)
    forced = fly(
        v.session(condition.aircraft),
        v._flight_trim(condition),
        m,
        record_dt=v.record_dt,
        lateral=True,
    )
    assert forced.meta.get("event") is None
    return forced.minus(v.baseline(condition, m.duration, lateral=True))


def _both_signs(v, condition, spec: dict):
    """``((JSBSim, linear) at +a, (JSBSim, linear) at −a)``."""
    from linval.validation.validator import manoeuvre_from_spec

    a = float(spec["amplitude"])
    return tuple(
        v.fly_pair(condition, manoeuvre_from_spec({**spec, "amplitude": sign * a}))[:2]
        for sign in (1.0, -1.0)
    )


def even_parts(condition, spec: dict, *, channels=BAR_CHANNELS) -> dict[str, float]:
    """``max|(y(a) + y(−a))/2| / max|ŷ|`` per channel [%] at linval's dt: the part of JSBSim's
    response no linear model holds. Smooth dynamics make it second order in a (this ratio
    then grows like a); a kink at the trim (a V-shaped table, |β|) makes it first order (the
    ratio stays put)."""
    from linval.validation.validator import Validator

    (yp, lp), (ym, _) = _both_signs(Validator(), condition, spec)
    return {
        c: 100 * float(np.max(np.abs((yp[c] + ym[c]) / 2)) / np.max(np.abs(lp[c])))
        for c in channels
    }


def fits(condition, spec: dict, *, channels=BAR_CHANNELS) -> dict[str, float]:
    """Normalised fit [%] of the linear model to JSBSim's response, per channel, as validate
    computes it (whole record, one flight at +a)."""
    from linval.judge.metrics import channel_metrics
    from linval.validation.validator import Validator, manoeuvre_from_spec

    nl, lin, _ = Validator().fly_pair(condition, manoeuvre_from_spec(spec))
    return {c: channel_metrics(c, "", nl.time, nl[c], lin[c]).fit_percent for c in channels}


def main(argv: list[str]) -> None:
    from linval.condition import FlightCondition

    ac = argv[0] if argv else "c172p"
    alt = float(argv[1]) if len(argv) > 1 else 5000.0
    ktas = float(argv[2]) if len(argv) > 2 else 100.0
    cond = FlightCondition(aircraft=ac, altitude_ft=alt, ktas=ktas)
    cases = {
        "elevator doublet 0.02 deg": {
            "input": "eta",
            "shape": "doublet",
            "amplitude": math.radians(0.02),
        },
        "elevator doublet 0.05 deg": {
            "input": "eta",
            "shape": "doublet",
            "amplitude": math.radians(0.05),
        },
        "throttle step 0.5 %": {"input": "epsilon", "shape": "step", "amplitude": 0.005},
    }
    print(f"{ac} {alt:g} ft {ktas:g} KTAS: odd mismatch max|e|/max|ŷ| [%]")
    for name, spec in cases.items():
        res = odd_errors(cond, spec)
        print(
            f"  {name:28s} "
            + "  ".join(
                f"{c}: dt {r['dt']:.2f} dt/2 {r['dt/2']:.2f} model {r['model']:.2f}"
                for c, r in res.items()
            )
        )
        even, fit = even_parts(cond, spec), fits(cond, spec)
        print(
            f"  {'':28s} "
            + "  ".join(f"{c}: even {even[c]:.2f} fit {fit[c]:.1f}" for c in BAR_CHANNELS)
        )


if __name__ == "__main__":
    main(sys.argv[1:])
