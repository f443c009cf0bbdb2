"""The equal-area lag of a sampled step (linval.nonlinear.engine.spool.area_lag) and what a
step's equivalent lag reports (EquivalentLag), on records made here."""

from __future__ import annotations

import math

import numpy as np
import pytest

from linval.nonlinear.engine.lag import EngineFit, fit_first_order
from linval.nonlinear.engine.spool import EquivalentLag, area_lag

DT = 1 / 240


@pytest.mark.parametrize("T", [0.003, 0.06, 1.5])
def test_area_lag_recovers_a_discretised_lag_exactly(T):
    # the zero-order-hold discretisation linval flies: y_k = 1 − e^{−k dt/T}, settled
    k = np.arange(round(40 * T / DT) + 10)
    y = 250.0 * -np.expm1(-k * DT / T)
    assert area_lag(k * DT, y) == pytest.approx(T, rel=1e-9)


def test_area_lag_of_a_rate_limited_ramp_is_half_its_duration():
    # a linear ramp of duration t_r, sampled as JSBSim records a spool (y_k after k frames):
    # the describing function of docs/theory.md, T_eq = t_r / 2
    t_r = 0.12
    t = np.arange(0, 1.0, DT)
    y = 700.0 * np.clip(t / t_r, 0.0, 1.0)
    assert area_lag(t, y) == pytest.approx(t_r / 2, rel=2e-3)
    # complete within the first frame: no lag at this dt; never settles: undefined
    assert area_lag(t, np.where(t > 0, 1.0, 0.0)) == 0.0
    assert math.isnan(area_lag(t, np.zeros_like(t)))


def test_equivalent_lag_reports_what_its_record_shows():
    t_r, k_tau, step = 0.12, 14000.0, 0.05
    t = np.arange(0, 1.0, DT)
    y = 1.035 * k_tau * step * np.clip(t / t_r, 0.0, 1.0)  # 3.5 % above the tangent's gain
    kf, Tf, d, rms, fit = fit_first_order(t, y, step)
    rec = EngineFit(kf, Tf, d, rms, fit, step, "turbine", t, y, dt=DT)
    e = EquivalentLag(step, area_lag(t, y), k_tau * step / (2 * 7000.0), 3e-4, k_tau, rec)
    assert e.T_model == pytest.approx(t_r / 2, rel=2e-3) and e.resolved
    assert e.steady_ratio == pytest.approx(1.035, rel=1e-12)
    assert e.ramp_rise == pytest.approx(0.8 * t_r, abs=DT)
    assert e.lag_rise == pytest.approx(math.log(9) * t_r / 2, rel=2e-3)
    # the best first-order fit of a ramp (~78-80 % for JSBSim's spools) beats the equal-area one
    assert 70 < e.first_order_fit_percent < 90 and e.lag_fit_percent < e.first_order_fit_percent
    d = e.to_dict()
    assert d["T_eq"] == e.T_model and d["first_order_fit_percent"] == fit
    assert "the lag with the spool ramp's area, T_eq 60 ms" in e.describe()
    # a step whose ramp ends within a frame keeps the small-signal lag: a static gain still
    y1 = np.where(t > 0, k_tau * 0.001, 0.0)
    rec1 = EngineFit(k_tau, 1e-4, 0.0, 0.0, 100.0, 0.001, "turbine", t, y1, dt=DT)
    e1 = EquivalentLag(0.001, area_lag(t, y1), math.nan, 3e-4, k_tau, rec1)
    assert e1.T_model == 3e-4 and not e1.resolved and "static gain still" in e1.describe()
