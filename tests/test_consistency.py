"""The linearisation is consistent on several aircraft: errors shrink like amplitude².

JSBSim's integration error is linear in the amplitude and would mask the test (the total
error's slope tends to 1 at small amplitude), so each amplitude is flown at both signs: the
even part (y(+a) + y(−a))/2 holds only the nonlinearity (slope 2 when the model is smooth at
the trim) and the odd mismatch is the linear model's disagreement with JSBSim's linear part
(about 1 % here: JSBSim's own integration error at dt = 1/240 s, which shrinks with dt).
"""

import math

import pytest

from linval.condition import FlightCondition
from linval.validation.sweep import geometric_grid
from linval.validation.validator import Validator

pytestmark = [pytest.mark.jsbsim, pytest.mark.slow]

#: Odd mismatch allowed at small amplitude: JSBSim's integration error is ≤ 2.1 % of the
#: peak at dt = 1/240 s on these aircraft (A4 q 1.2 %; the DHC6, before linval refused it,
#: q and α 2.0-2.1 %); a wrong derivative gives tens of per cent (c172p u before the
#: measured m_τ: 177 %).
ODD_MISMATCH_MAX = 0.025
#: How far from 2 the even part's slope may be: between table breakpoints the nonlinearity
#: is analytic, and the fit over 0.02°-0.1° is exact to ~1e-2 (B747 rounds a little more).
EVEN_SLOPE_TOL = 0.1

#: Aircraft smooth at their trim. Not here, and why (docs: README "What the slopes say"):
#: B747 at M0.8/35000 ft and the bundled f104 at M0.6/10000 ft have aerodynamic-table
#: breakpoints at or near the trim, so their even part grows like |a| (f104: slope 1.04-1.09)
#: or wanders (B747: 1.7-2.5): piecewise-linear tables have no tangent there. The DHC6's
#: governed propellers have no linear engine model, and linval refuses it
#: (tests/test_engine_models.py); the c172p and J3Cub have breakpoints at their trims.
AIRCRAFT = [
    FlightCondition("A4", 15000.0, mach=0.7),
    FlightCondition("737", 30000.0, mach=0.75),
    FlightCondition("A320", 30000.0, mach=0.75),
    FlightCondition("cook_f104", 5000.0, ktas=305.0 / 1.6878099),
]


@pytest.mark.parametrize("condition", AIRCRAFT, ids=lambda c: c.aircraft)
def test_elevator_doublet_error_is_quadratic(condition):
    v = Validator()
    amps = geometric_grid(math.radians(0.025), math.radians(0.1), 3)
    res = v.sweep(condition, "elevator", "doublet", amps, channels=["q", "theta", "alpha"])
    for ch in ("q", "theta", "alpha"):
        assert res.odd_mismatch[ch] < ODD_MISMATCH_MAX, (ch, res.odd_mismatch[ch])
        assert res.slope_even[ch] == pytest.approx(2.0, abs=EVEN_SLOPE_TOL), ch


def test_throttle_step_error_is_quadratic_with_the_tangent_engine_model():
    """With the engine fitted at a 0.1 % step (the tangent), even the total error of u and h
    falls like a² on the rate-limited A4 turbine: the throttle model is consistent."""
    v = Validator()
    res = v.sweep(
        AIRCRAFT[0],
        "throttle",
        "step",
        geometric_grid(0.002, 0.008, 3),
        channels=["u", "h", "theta"],
    )
    for ch in ("u", "h", "theta"):
        assert res.slope[ch] == pytest.approx(2.0, abs=0.15), ch
        assert res.odd_mismatch[ch] < ODD_MISMATCH_MAX, ch


def test_odd_mismatch_is_integration_error_it_halves_with_dt():
    """Halving dt halves the odd mismatch: it is JSBSim's first-order integration error, not
    a wrong derivative (which would not move)."""
    amps = [math.radians(0.05), -math.radians(0.05)]
    mm = {}
    for dt in (1 / 240, 1 / 480):
        res = Validator(dt=dt).sweep(AIRCRAFT[0], "elevator", "doublet", amps, channels=["q"])
        mm[dt] = res.odd_mismatch["q"]
    assert mm[1 / 480] == pytest.approx(mm[1 / 240] / 2, rel=0.15)
