"""Comparing responses (linval.judge.compare) with known answers."""

import math

import numpy as np
from numpy.testing import assert_allclose

from linval.judge.compare import compare
from linval.response import Response
from linval.units import DEG

T = np.arange(0, 10, 0.01)


def _resp(**signals):
    names = tuple(signals)
    units = tuple({"q": "rad/s", "theta": "rad", "u": "ft/s"}[n] for n in names)
    return Response(T, np.array([signals[n] for n in names]), names, units, "test")


def test_identical_responses_are_perfect():
    y = np.sin(T) * 0.01
    c = compare(_resp(q=y), _resp(q=y))
    m = c.channel("q").metrics
    assert m.peak_error == 0 and m.rms_error == 0 and m.tic == 0
    assert m.fit_percent == 100
    assert c.passed


def test_scaled_prediction_has_known_metrics():
    y = np.sin(2 * math.pi * T)  # zero-mean over whole periods
    c = compare(_resp(q=y), _resp(q=1.1 * y), tolerance="fit95")
    m = c.channel("q").metrics
    assert_allclose(m.nrmse, 0.1, rtol=1e-9)
    assert_allclose(m.fit_percent, 90.0, rtol=1e-9)
    assert_allclose(m.tic, 0.1 / 2.1, rtol=1e-9)  # rms(0.1y)/(rms y + rms 1.1y)
    assert_allclose(m.peak_error, 0.1, rtol=1e-4)
    assert c.channel("q").passed is False  # fit 90 % < 95 %
    assert "fit 90.0 %" in c.channel("q").reasons[0]


def test_opposite_sign_gives_tic_one():
    y = np.sin(T)
    m = compare(_resp(u=y), _resp(u=-y)).channel("u").metrics
    assert_allclose(m.tic, 1.0)


def test_part60_pitch_rate_bound_in_degrees():
    y = np.zeros_like(T)
    yhat = np.where(T >= 5 - 1e-9, 2.5 * DEG, 0.0)  # 2.5 deg/s error > 2 deg/s
    c = compare(_resp(q=y), _resp(q=yhat))
    r = c.channel("q")
    assert r.passed is False and not c.passed
    assert "2.5 deg/s" in r.reasons[0] and "t = 5.00" in r.reasons[0]
    assert r.metrics.excited is False and math.isnan(r.metrics.fit_percent)
    assert "q" in c.table() and "FAIL" in c.table()


def test_peak_value_and_time_errors():
    y = np.exp(-((T - 3) ** 2))
    yhat = 1.2 * np.exp(-((T - 3.5) ** 2))
    m = compare(_resp(theta=y), _resp(theta=yhat)).channel("theta").metrics
    assert_allclose(m.peak_value_error, 0.2, atol=1e-6)
    assert_allclose(m.peak_time_error, 0.5, atol=0.011)


def _two_mode_flight():
    """A free response holding a 'short period' (1 s period) and a 'fast' mode (0.5 s), both
    recovered by the pencil, after an input that ends at t = 1 s."""
    sp, fast = complex(-0.6, 2 * math.pi), complex(-0.9, 4 * math.pi)
    s = np.clip(T - 1.0, 0.0, None)
    y = (
        np.exp(sp.real * s) * np.sin(sp.imag * s)
        + 0.5 * np.exp(fast.real * s) * np.sin(fast.imag * s + 0.3)
    ) * (T > 1.0)
    r = _resp(q=0.01 * y, theta=0.004 * np.gradient(y, T), u=0.3 * y)
    return r, [("short period", sp), ("fast", fast), ("phugoid", complex(-0.01, 0.05))]


def test_modes_reported_not_judged_are_left_out_when_not_asked_for():
    r, poles = _two_mode_flight()
    kw = dict(
        channels=["q"],
        tolerance="part60",
        linear_poles=poles,
        free_from=1.0,
        mode_channels=["q", "theta", "u"],
    )
    everything = compare(r, r, judge_modes={"short period"}, **kw)
    # the phugoid's 126 s period does not fit the 9 s window: never estimated
    assert [m.name for m in everything.modes] == ["short period", "fast"]
    sp = everything.modes[0]
    assert sp.passed is True and everything.modes[1].passed is None  # reported only
    assert abs(sp.wn_nonlinear - abs(poles[0][1])) < 1e-3 * abs(poles[0][1])
    judged = compare(r, r, judge_modes={"short period"}, report_modes=False, **kw)
    assert [m.name for m in judged.modes] == ["short period"]
    assert judged.modes[0] == sp  # the same estimate: the pencil's order is kept
    assert judged.passed == everything.passed
    none = compare(r, r, judge_modes=set(), report_modes=False, **kw)
    assert none.modes == ()
