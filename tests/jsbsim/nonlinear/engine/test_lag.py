"""Engine-lag identification in JSBSim (linval.nonlinear.engine.lag): turbines
(rate-limited ramps), pistons (lags), the session left alone.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from linval.condition import FlightCondition
from linval.errors import ConfigError
from linval.nonlinear.engine.lag import EngineFit, engine_sweep, identify_engine
from linval.nonlinear.linearize import thrust_derivatives
from linval.nonlinear.session import Session
from linval.nonlinear.trim import reset_to_trim, trim


@pytest.fixture(scope="module")
def c172p():
    s = Session("c172p")
    return s, trim(s, FlightCondition("c172p", 5000, mach=0.15))


def _time_to_63(fit: EngineFit) -> float:
    y = fit.thrust / fit.thrust[-1]
    return float(fit.time[np.argmax(y >= 1 - math.exp(-1))])


def test_piston_engine_is_a_lag_and_the_fit_describes_it(c172p):
    s, op = c172p
    fit = identify_engine(s, op, step=0.01)
    assert fit.kind == "piston" and fit.resolved
    # k_tau * step is the settled thrust change (to 3 %: a first-order curve fitted to an
    # S-shaped rise trades a little gain for shape)
    np.testing.assert_allclose(fit.k_tau * fit.step, fit.thrust[-1], rtol=0.03)
    # a first-order lag reaches 63 % at T: the data's own 63 % time is close to the fitted T
    np.testing.assert_allclose(_time_to_63(fit), fit.T_tau, rtol=0.25)
    assert 0.5 < fit.T_tau < 5.0  # seconds, not frames: a genuine lag (notes: ~1.6 s)
    assert fit.adequate
    delayed = identify_engine(s, op, step=0.01, delay=True)
    assert delayed.delay > 0.1 and delayed.rms_residual < 0.5 * fit.rms_residual
    # the lag hardly depends on the step size for this engine (unlike the turbines below)
    small = identify_engine(s, op, step=0.005)
    np.testing.assert_allclose(small.T_tau, fit.T_tau, rtol=0.02)


def test_turbine_lag_is_amplitude_dependent_because_n2_is_rate_limited(a4_trim):
    """N2 ramps at a fixed rate, so the apparent T_tau grows in proportion to the step while
    the largest thrust rate stays put, and spooling down is faster than up."""
    s, op = a4_trim
    fits = {f.step: f for f in engine_sweep(s, op, steps=(0.02, 0.05, 0.1, -0.1))}
    assert set(fits) == {0.02, 0.05, 0.1, -0.1}
    assert all(f.kind == "turbine" for f in fits.values())
    np.testing.assert_allclose(fits[0.1].T_tau / fits[0.02].T_tau, 5.0, rtol=0.3)
    np.testing.assert_allclose(fits[0.1].max_rate / fits[0.05].max_rate, 1.0, rtol=0.25)
    assert fits[0.1].T_tau > 2.0 * fits[-0.1].T_tau
    for f in fits.values():  # gain still close to the settled thrust change
        np.testing.assert_allclose(f.k_tau * f.step, f.thrust[-1], rtol=0.03)


def test_first_frame_after_trim_does_not_fake_an_instant_engine(a4_trim):
    """JSBSim jumps turbines to the commanded N2 in the first frame after a trim; the
    identification steps only after warm-up frames, so a 10 % step takes many frames."""
    s, op = a4_trim
    fit = identify_engine(s, op, step=0.1)
    assert _time_to_63(fit) > 10 * s.dt


def test_measured_thrust_effect_matches_the_geometry(a4_trim):
    s, op = a4_trim
    fit = identify_engine(s, op, step=0.02)
    geo = thrust_derivatives(s, op)
    np.testing.assert_allclose(fit.accel_per_lbf["x_tau"], geo["x_tau"], rtol=1e-9)
    assert fit.accel_per_lbf["z_tau"] == geo["z_tau"] == 0.0
    # pitch: 3e-4 apart on the A4 (measured); the arm is a few inches
    np.testing.assert_allclose(fit.accel_per_lbf["m_tau"], geo["m_tau"], rtol=1e-3)


def test_default_identification_leaves_the_session_alone(a4_trim):
    s, op = a4_trim
    t0 = s.time
    identify_engine(s, op)
    assert s.time == t0
    reset_to_trim(s, op)  # still bit-identical


def test_in_place_identification_restores_engine_and_airframe(a4_trim):
    s, op = a4_trim
    identify_engine(s, op, step=0.05, in_place=True)
    assert s.get("simulation/models/FGPropagate/enabled") == 1.0
    np.testing.assert_allclose(
        s.get("propulsion/engine[0]/thrust-lbs"), op.controls["thrust_lbf"][0], rtol=1e-12
    )
    assert s.get("fcs/throttle-cmd-norm[0]") == op.controls["throttle"][0]
    for k in ("u", "w", "theta", "h"):
        p = {
            "u": "velocities/u-fps",
            "w": "velocities/w-fps",
            "theta": "attitude/theta-rad",
            "h": "position/h-sl-ft",
        }[k]
        assert s.get(p) == op.states[k]  # the frozen airframe did not move at all
    fuel = s.get("propulsion/total-fuel-lbs")
    s.run_frames(240)  # fuel freeze is still on (its property always reads 0: watch the fuel)
    assert s.get("propulsion/total-fuel-lbs") == fuel
    reset_to_trim(s, op)


def test_steps_outside_the_throttle_range_are_refused_or_skipped(a4_trim):
    s, op = a4_trim
    th = op.controls["throttle"][0]
    with pytest.raises(ConfigError, match=r"step 0.5 does not fit"):
        identify_engine(s, op, step=0.5)
    with pytest.raises(ConfigError, match="non-zero"):
        identify_engine(s, op, step=0.0)
    assert th + 0.5 > 1.0
    fits = engine_sweep(s, op, steps=(0.5, 0.01))
    assert [f.step for f in fits] == [0.01]
