"""Metrics and tolerances on responses with known answers."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from linval.errors import ConfigError
from linval.judge.compare import compare
from linval.judge.modes import estimate_poles
from linval.judge.sets import get_tolerance
from linval.judge.tolerance import ChannelTolerance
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


def test_matrix_pencil_recovers_damped_oscillation():
    s1, s2 = complex(-0.3, 2.0), complex(-0.02, 0.2)
    y = (np.exp(s1 * T) + 0.5 * np.exp(s2 * T) * 1j).real
    poles = estimate_poles(y[np.newaxis], 0.01, order=4)
    for s in (s1, s2):
        assert np.min(np.abs(poles - s)) < 1e-6 * abs(s) + 1e-8


def test_tolerance_files_and_errors(tmp_path):
    f = tmp_path / "mine.toml"
    f.write_text('based_on = "part60"\n[channels.q]\npeak_deg = 1.0\n')
    tol = get_tolerance(str(f))
    assert tol.name == "mine" and tol.channels["q"] == ChannelTolerance(peak=1.0 * DEG)
    assert tol.channels["theta"].peak == pytest.approx(1.5 * DEG)  # inherited
    f.write_text("[channels.q]\npeak_dge = 1.0\n")
    with pytest.raises(ConfigError, match=r"mine.toml: channels.q.peak_dge: .*peak_deg"):
        get_tolerance(str(f))
    with pytest.raises(ConfigError, match="did you mean 'part60'"):
        get_tolerance("part6")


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


@pytest.mark.parametrize("n", [1, 7, 2401, 4801])
def test_metrics_of_all_channels_at_once_are_those_of_each_channel_to_the_bit(n):
    """compare computes every channel's metrics in one pass; they must be the numbers the
    definitions give for each channel on its own (1-D numpy reductions and norms, as the module
    docstring states them), quiet channels included."""
    from linval.judge.metrics import QUIET_FLOOR, ChannelMetrics, channels_metrics

    def channel_metrics(name, unit, time, y, yhat):  # the definitions, one channel at a time
        e = yhat - y
        k = int(np.argmax(np.abs(e)))
        rms = lambda v: float(np.sqrt(np.mean(v * v)))  # noqa: E731
        rms_e, rms_y, rms_yhat = rms(e), rms(y), rms(yhat)
        excited = rms_y > QUIET_FLOOR.get(name, 1e-9)
        spread = float(np.linalg.norm(y - y.mean()))
        if excited and spread > 0:
            nrmse = float(np.linalg.norm(e)) / spread
            fit, tic = 100.0 * (1.0 - nrmse), rms_e / (rms_y + rms_yhat)
        else:
            nrmse = fit = tic = math.nan
        ky, kh = int(np.argmax(np.abs(y))), int(np.argmax(np.abs(yhat)))
        return ChannelMetrics(
            name=name,
            unit=unit,
            peak_error=float(abs(e[k])),
            t_peak_error=float(time[k]),
            rms_error=rms_e,
            nrmse=nrmse,
            fit_percent=fit,
            tic=tic,
            peak_reference=float(y[ky]),
            peak_prediction=float(yhat[kh]),
            peak_value_error=float(yhat[kh] - y[ky]),
            peak_time_error=float(time[kh] - time[ky]),
            excited=bool(excited),
        )

    rng = np.random.default_rng(n)
    names = ["u", "w", "alpha", "q", "theta", "h", "gamma", "tau", "az"]
    Y = rng.normal(size=(9, n)) * 10.0 ** rng.uniform(-6, 3, size=(9, 1))
    Yhat = Y + rng.normal(size=(9, n)) * 1e-3
    Y[3] = 0.0  # not excited: NaN relative metrics
    t = np.arange(n) / 120.0
    many = channels_metrics(names, ["x"] * 9, t, Y, Yhat)
    for i, name in enumerate(names):
        one = channel_metrics(name, "x", t, Y[i], Yhat[i])
        for key, want in one.__dict__.items():
            got = getattr(many[i], key)
            assert got == want or (math.isnan(want) and math.isnan(got)), (name, key)


@pytest.mark.parametrize(
    "window",
    [
        (1.0, 2.0),
        (0.995 + 1e-10, 1.005 - 1e-10),
        (0.5, 0.5),
        (1.0049, 1.0051),
        (4.0, 9.0),
        (7.0, 9.0),
        (-3.0, 0.3),
        (2.0, 1.0),
        None,
    ],
)
def test_a_rules_record_window_is_the_samples_its_time_mask_selects(window):
    """The windowed peak error reads samples i0..i1-1, found by bisection: the same samples as
    (t >= w0 - 1e-9) & (t <= w1 + 1e-9) on a record grid (edges within rounding, empty and
    out-of-record windows included), and the same peak error, time and basis."""
    from linval.judge.metrics import channel_metrics
    from linval.judge.tolerance import ChannelTolerance, _window_range

    t = np.arange(501) * 0.01  # 0 .. 5 s, with the grid's rounding
    rng = np.random.default_rng(3)
    y, yhat = rng.normal(size=t.size), rng.normal(size=t.size)
    i0, i1 = _window_range(t, window)
    if window is None:
        mask = np.ones(t.size, bool)
    else:
        mask = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
    assert np.array_equal(np.flatnonzero(mask), np.arange(i0, i1))
    m = channel_metrics("q", "rad/s", t, y, yhat)
    j = ChannelTolerance(peak=1.0, window=window).judge(t, y, yhat, m)
    e = np.abs(yhat - y)
    k = int(np.argmax(np.where(mask, e, -1.0)))
    assert j.measured == e[k]
    assert f"t = {t[k]:.2f} s" in j.measured_text
    assert j.passed is bool(e[k] <= 1.0)
    rel = ChannelTolerance(relative=0.5, window=window).judge(t, y, yhat, m)
    assert rel.allowed == (0.5 * np.max(np.abs(y[mask])) if mask.any() else 0.0)
