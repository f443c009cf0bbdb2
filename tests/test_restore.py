"""restore_trim: where every flight starts (issue 8: the fast restore instead of a re-trim).

The restored state is a function of the operating point alone — bit-identical after any
flight, in any session — and within RESTORE_TOL of the trim itself; a trim after restores
(which write non-canonical initial conditions) is still bit-identical to a fresh session's.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from linval.condition import FlightCondition
from linval.manoeuvres import Doublet, Manoeuvre, Step
from linval.nonlinear.fly import fly
from linval.nonlinear.session import Session
from linval.nonlinear.trim import RESTORE_TOL, reset_to_trim, restore_trim, trim

pytestmark = pytest.mark.jsbsim

A4 = FlightCondition("A4", 15000, mach=0.7)  # longitudinal trim
C172 = FlightCondition("c172p", 5000, ktas=100)  # full trim: bank, sideslip, aileron, rudder
#: What a flight depends on: the airframe state, the engine, the FCS and the accelerations.
STATE = (
    "velocities/u-fps",
    "velocities/v-fps",
    "velocities/w-fps",
    "velocities/p-rad_sec",
    "velocities/q-rad_sec",
    "velocities/r-rad_sec",
    "attitude/phi-rad",
    "attitude/theta-rad",
    "attitude/psi-rad",
    "position/h-sl-ft",
    "propulsion/engine[0]/thrust-lbs",
    "fcs/elevator-pos-rad",
    "accelerations/udot-ft_sec2",
    "accelerations/wdot-ft_sec2",
    "accelerations/qdot-rad_sec2",
    "accelerations/pdot-rad_sec2",
    "accelerations/rdot-rad_sec2",
    "aero/alphadot-rad_sec",
)


def _state(s):
    return [s.get(p) for p in STATE]


def _unforced(s, seconds=5.0):
    s.run_frames(round(seconds / s.dt))
    return _state(s)


@pytest.mark.parametrize("cond", [A4, C172], ids=["A4", "c172p"])
def test_restore_is_the_same_state_whatever_was_flown_before(cond):
    s = Session(cond.aircraft)
    op = trim(s, cond)
    assert restore_trim(s, op) == "restore"
    start, after = _state(s), _unforced(s)
    flights = [
        Manoeuvre({"epsilon": Step(0.2, 0.5)}, 3.0),  # engine far from its trim speed
        Manoeuvre({"eta": Doublet(math.radians(2.0), 0.5, 0.5)}, 3.0),
        Manoeuvre({"eta": Step(math.radians(-20.0), 0.2)}, 8.0),  # stalls: truncated flight
    ]
    for man in flights:
        fly(s, op, man)
        restore_trim(s, op)
        assert _state(s) == start, man
        assert _unforced(s) == after, man
    # another session of the same aircraft lands on the same bits
    other = Session(cond.aircraft)
    restore_trim(other, trim(other, cond))
    assert _state(other) == start


@pytest.mark.parametrize("cond, tol", [(A4, 1e-9), (C172, 1e-6)], ids=["A4", "c172p"])
def test_restored_state_is_the_trim_to_round_off(cond, tol):
    """Against the re-trimmed state: the start within RESTORE_TOL, and 5 s of unforced flight
    from each within ``tol`` (ft/s, rad, ft: 1e-12 on jets, 1e-8 on the c172p measured)."""
    s = Session(cond.aircraft)
    op = trim(s, cond)
    trimmed, trimmed_after = _state(s), _unforced(s)
    restore_trim(s, op)
    restored = _state(s)
    V0 = op.V0
    for k, i in (("u", 0), ("w", 2)):
        assert abs(restored[i] - trimmed[i]) <= RESTORE_TOL["velocity"] * V0, k
    assert abs(restored[7] - trimmed[7]) <= RESTORE_TOL["angle"]  # theta
    assert abs(restored[9] - trimmed[9]) <= RESTORE_TOL["h"]
    after = _unforced(s)
    for name, a, b in zip(STATE[:10], after[:10], trimmed_after[:10], strict=True):
        d = math.remainder(a - b, 2 * math.pi) if name == "attitude/psi-rad" else a - b
        assert abs(d) <= tol, (name, d)
    # and the unforced flight itself stays trimmed: it drifts by far less than a perturbation
    assert abs(after[0] - restored[0]) < 1e-3 * V0


def test_trims_after_restores_are_bit_identical_to_a_fresh_session():
    """A restore writes the trimmed attitude into ``ic/``, which no ``ic/`` write fully clears
    (a 1e-14 ft/s vertical IC wind remains, and the next trim in that instance lands 11 ft/s
    off on the B747); the next trim reloads the model first."""
    s = Session("A4")
    op = trim(s, A4)
    fly(s, op, Manoeuvre({"eta": Doublet(0.01, 0.5, 0.5)}, 2.0))
    assert s.ic_owner is not None
    other_cond = FlightCondition("A4", 10000, mach=0.6)
    other = trim(s, other_cond)
    assert s.ic_owner is None  # reloaded
    fresh = trim(Session("A4"), other_cond)
    assert other.states == fresh.states and other.controls == fresh.controls
    reset_to_trim(s, op)  # and the first trim is still reproduced exactly
    assert s.get("velocities/u-fps") == op.states["u"]
    assert s.integrators == Session("A4").integrators  # the reload kept the integrators


def test_interleaved_conditions_fly_the_same_bits_as_alone():
    """What a campaign worker does: conditions A, B, A in one flight session."""
    man = Manoeuvre({"eta": Doublet(0.01, 0.5, 0.5)}, 2.0)
    b_cond = FlightCondition("A4", 10000, mach=0.6)
    s = Session("A4")
    a = trim(s, A4)
    first = fly(s, a, man)
    fly(s, trim(s, b_cond), man)
    again = fly(s, a, man)
    np.testing.assert_array_equal(again.values, first.values)
    alone = Session("A4")
    np.testing.assert_array_equal(fly(alone, trim(alone, A4), man).values, first.values)


def test_a_restore_that_misses_the_trim_falls_back_to_retrimming():
    """The first restore of a trim in a session is checked against it; a miss (here: a wrong
    incidence in the restore point) is not trusted, and that trim is re-trimmed instead."""
    s = Session("A4")
    op = trim(s, A4)
    point = {
        "ic": {"ic/alpha-rad": op.states["alpha"] + 0.01},
        "commands": dict(op.restore_point["commands"]),
    }
    bad = replace(op, restore_point=point)
    assert restore_trim(s, bad) == "re-trim"
    assert s.get("velocities/u-fps") == op.states["u"]  # the exact trim
    r = fly(s, bad, Manoeuvre({"eta": Doublet(0.01, 0.5, 0.5)}, 1.0))
    assert r.meta["start"] == "re-trim"
    fresh = Session("A4")
    assert fly(fresh, trim(fresh, A4), Manoeuvre({}, 0.5)).meta["start"] == "restore"


def test_governed_propellers_are_restored_since_the_engines_start_at_the_trim_throttle():
    """The c310's governed propellers came back from a reset ~290 lbf off their trimmed
    thrust when JSBSim's full-throttle steady state ran first (the governor's blade pitch
    depends on the path), and every flight of the trim re-trimmed. Started without it, the
    restore reproduces the trim's thrust and flies what a re-trim flies (the c310's trim is
    not steady in flight: 130 lbf of thrust go in the first second, either way)."""
    from linval.nonlinear import trim as trim_mod

    s = Session("c310")
    op = trim(s, FlightCondition("c310", 8000, ktas=180))
    assert restore_trim(s, op) == "restore"
    assert abs(s.get("propulsion/engine[0]/thrust-lbs") - op.controls["thrust_lbf"][0]) < 1e-9
    restored = fly(s, op, Manoeuvre({}, 5.0))
    s.cache[("restore_by_retrim", trim_mod._restore_key(op))] = "test"  # force re-trims
    retrimmed = fly(s, op, Manoeuvre({}, 5.0))
    assert (restored.meta["start"], retrimmed.meta["start"]) == ("restore", "re-trim")
    np.testing.assert_allclose(restored["u"], retrimmed["u"], rtol=0, atol=1e-6)
    assert retrimmed["u"][-1] < -8.0  # the drift is the c310's own


@pytest.mark.slow
@pytest.mark.parametrize(
    "cond", [A4, C172, FlightCondition("DHC6", 8000, ktas=150)], ids=["A4", "c172p", "DHC6"]
)
def test_restore_without_the_full_throttle_steady_state_flies_the_same_bits(cond, monkeypatch):
    # restore_trim starts the engines without JSBSim's full-throttle steady state (1.87 ms on
    # the DHC6's governed turboprops) and finds the steady state at the trimmed throttle: the
    # same state, to the bit, as with the full-throttle iteration first
    man = Manoeuvre({"eta": Doublet(math.radians(0.3), 1.0, 1.0), "epsilon": Step(0.02, 2.0)}, 10.0)
    s = Session(cond.aircraft)
    op = trim(s, cond)
    fast = fly(s, op, man)
    full = Session.reset
    monkeypatch.setattr(Session, "reset", lambda self, steady=True: full(self, True))
    s2 = Session(cond.aircraft)
    op2 = trim(s2, cond)
    assert op2.states == op.states
    slow = fly(s2, op2, man)
    np.testing.assert_array_equal(fast.values, slow.values)
    assert np.ptp(fast["tau"]) > 1.0  # the throttle step moved the engine
