"""Channel metrics (linval.judge.metrics): all channels at once are each channel's own."""

import math

import numpy as np
import pytest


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
