"""When a constant-speed propeller's governor can act (linval.nonlinear.engine.propeller.
GovernorState), from the state JSBSim's FGPropeller has at a trim."""

from __future__ import annotations

from dataclasses import replace

from linval.nonlinear.engine.propeller import GovernorState

# the c182 at 120 KTAS, 5000 ft, as trimmed (advance 0: the governor seeks 900 rpm)
C182 = GovernorState(0, "prop_81in2v", 31.8, 17.0, 31.8, 1963.8, 900.0, 0.0)


def test_a_blade_on_the_stop_the_governor_pushes_it_onto_is_fixed_pitch():
    assert C182.stop == "maximum" and not C182.acts and C182.margin_rpm == 1963.8 - 900.0
    assert C182.describe() == (
        "constant-speed, on its maximum-pitch stop at the trim (blade angle 31.8° = max; "
        "1964 rpm, 1064 above the governor's 900 rpm): modelled as fixed pitch"
    )
    low = replace(C182, blade_deg=17.0, rpm=1500.0, rpm_set=2250.0)
    assert low.stop == "minimum" and not low.acts and "minimum-pitch stop" in low.describe()
    # below 200 rpm JSBSim's governor does not move the blade; without constant-speed mode
    # the blade is held where it is set
    assert not replace(C182, blade_deg=24.0, rpm=150.0).acts
    assert not replace(C182, blade_deg=24.0, constant_speed=False).acts


def test_a_governor_that_acts_is_named_with_what_was_measured():
    between = replace(C182, blade_deg=24.25, rpm=2025.0, rpm_set=2025.0, advance=0.75)
    assert between.acts and between.stop is None
    assert "blade angle 24.25° between its stops 17..31.8°" in between.observed()
    # on the minimum-pitch stop but faster than the governor's speed: it pulls the blade off
    off = replace(C182, blade_deg=17.0, rpm=2472.0, rpm_set=2250.0, advance=0.9)
    assert off.acts and off.observed() == (
        "blade angle 17° on its minimum-pitch stop; the propeller at 2472 rpm, 222 rpm above "
        "the 2250 rpm the governor seeks (advance 0.9): the governor moves the blade up off "
        "the stop"
    )
    assert replace(C182, rpm=890.0).acts  # on the maximum stop but slower: it moves down
