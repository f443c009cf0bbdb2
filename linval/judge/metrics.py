"""Error metrics of one channel: the reference (JSBSim) against the prediction (linear model).

Metrics per channel (``y`` reference, ``ŷ`` prediction, ``e = ŷ − y``), in
:class:`ChannelMetrics` (:func:`channel_metrics`, or :func:`channels_metrics` for many at once):

* ``peak_error``  max |e| [channel unit], and ``t_peak_error`` when it happens [s];
* ``rms_error``   sqrt(mean e²) [channel unit];
* ``nrmse``       ||e|| / ||y − mean(y)||; ``fit_percent`` = 100 (1 − nrmse) (MATLAB ``compare``);
* ``tic``         Theil's inequality coefficient rms(e) / (rms(y) + rms(ŷ)), 0 (perfect) … 1;
* ``peak_value_error`` and ``peak_time_error``: the signed extreme of ŷ minus that of y, and the
  difference of their times.

Relative metrics are undefined (NaN) for a channel the input hardly excites (its reference is
below :data:`QUIET_FLOOR`, from :mod:`linval.channels`); such a channel is judged on its
absolute error only. Which bounds apply is :mod:`linval.judge.tolerance`'s business.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from linval.channels import QUIET_FLOOR as _QUIET_FLOOR

#: Below these reference RMS levels [channel unit] a channel counts as not excited: relative
#: metrics are then dominated by round-off and drift and are reported as NaN.
QUIET_FLOOR: dict[str, float] = _QUIET_FLOOR


@dataclass(frozen=True)
class ChannelMetrics:
    """Error metrics of one channel (see the module docstring)."""

    name: str
    unit: str
    peak_error: float
    t_peak_error: float
    rms_error: float
    nrmse: float
    fit_percent: float
    tic: float
    peak_reference: float
    peak_prediction: float
    peak_value_error: float
    peak_time_error: float
    excited: bool

    def to_dict(self) -> dict[str, Any]:
        return {k: jsonable(v) for k, v in self.__dict__.items()}


def channel_metrics(
    name: str, unit: str, time: np.ndarray, y: np.ndarray, yhat: np.ndarray
) -> ChannelMetrics:
    """Compute :class:`ChannelMetrics` for reference ``y`` and prediction ``yhat``."""
    return channels_metrics(
        [name], [unit], time, np.reshape(y, (1, -1)), np.reshape(yhat, (1, -1))
    )[0]


def channels_metrics(
    names: Sequence[str], units: Sequence[str], time: np.ndarray, Y: np.ndarray, Yhat: np.ndarray
) -> list[ChannelMetrics]:
    """:class:`ChannelMetrics` of every row of ``Y`` (references) against ``Yhat``, computed
    for all rows at once (each reduction runs along a row as it would along the channel's own
    array, and the norms are its dot products: a row's numbers do not depend on the others),
    at a quarter of the cost of one call per channel."""
    Y = np.ascontiguousarray(Y, dtype=float)
    Yhat = np.ascontiguousarray(Yhat, dtype=float)
    E = Yhat - Y
    k = np.argmax(np.abs(E), axis=1)
    rms_e, rms_y, rms_yhat = (np.sqrt(np.mean(v * v, axis=1)).tolist() for v in (E, Y, Yhat))
    D = Y - Y.mean(axis=1)[:, None]
    ky, kh = np.argmax(np.abs(Y), axis=1), np.argmax(np.abs(Yhat), axis=1)
    rows = np.arange(Y.shape[0])
    peak_e = np.abs(E[rows, k]).tolist()
    t_e, t_y, t_h = time[k].tolist(), time[ky].tolist(), time[kh].tolist()
    py, ph = Y[rows, ky].tolist(), Yhat[rows, kh].tolist()
    out = []
    for i, (name, unit) in enumerate(zip(names, units, strict=True)):
        excited = rms_y[i] > QUIET_FLOOR.get(name, 1e-9)
        spread = math.sqrt(float(D[i].dot(D[i])))
        if excited and spread > 0:
            nrmse = math.sqrt(float(E[i].dot(E[i]))) / spread
            fit = 100.0 * (1.0 - nrmse)
            tic = rms_e[i] / (rms_y[i] + rms_yhat[i])
        else:
            nrmse = fit = tic = math.nan
        out.append(
            ChannelMetrics(
                name=name,
                unit=unit,
                peak_error=peak_e[i],
                t_peak_error=t_e[i],
                rms_error=rms_e[i],
                nrmse=nrmse,
                fit_percent=fit,
                tic=tic,
                peak_reference=py[i],
                peak_prediction=ph[i],
                peak_value_error=ph[i] - py[i],
                peak_time_error=t_h[i] - t_y[i],
                excited=bool(excited),
            )
        )
    return out


def jsonable(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, np.floating | np.integer):
        return jsonable(v.item())
    return v
