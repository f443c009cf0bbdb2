"""Flying manoeuvres in JSBSim (linval.nonlinear.fly): inputs in radians, time
alignment, determinism, envelope.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from linval.condition import FlightCondition
from linval.errors import ConfigError
from linval.manoeuvres import Doublet, Manoeuvre, Step
from linval.nonlinear.fly import CHANNELS, fly
from linval.nonlinear.session import Session
from linval.nonlinear.surfaces import elevator_map
from linval.nonlinear.trim import trim
from linval.response import CHANNEL_UNITS

#: Round-off allowed between requested and recorded surface angle [rad]: the map is
#: piecewise linear with every kink probed, so only interpolation round-off remains.
ETA_ROUND_OFF = 1e-12


def test_recorded_elevator_equals_requested_radians_across_the_kink(a4_trim):
    s, op = a4_trim
    amp = math.radians(1.0)
    # the trim surface is -0.74 deg, so +1 deg crosses the FCS's asymmetric-scale corner at 0
    assert op.controls["elevator_rad"] < 0 < op.controls["elevator_rad"] + amp
    m = Manoeuvre({"eta": Doublet(amp, 1.0, 0.5)}, 3.0)
    r = fly(s, op, m)
    want = m.sample(r.time)["eta"]
    want[0] = 0.0  # nothing can move the surface before the first frame
    np.testing.assert_allclose(r["eta"], want, rtol=0, atol=ETA_ROUND_OFF)
    assert np.abs(r["eta"]).max() == pytest.approx(amp, abs=ETA_ROUND_OFF)


def test_elevator_map_has_the_two_gains_of_the_asymmetric_scale(a4_trim):
    s, op = a4_trim
    emap = elevator_map(s, op)
    # A4: positive side 0.30 rad per unit command, negative side 0.35 (JSBSIM_NOTES)
    k = -op.controls["pitch_trim_cmd_norm"]  # command that zeroes the trim sum
    up = emap.command_for(np.array([0.01]))[0] - k
    down = emap.command_for(np.array([-0.01]))[0] - k
    np.testing.assert_allclose([0.01 / up, -0.01 / down], [0.30, 0.35], rtol=1e-9)


def test_response_has_the_standard_channels_and_trim_values(a4_trim):
    s, op = a4_trim
    r = fly(s, op, Manoeuvre({"eta": Step(0.001, 0.5)}, 1.0), record_dt=4 * s.dt)
    assert r.names == CHANNELS
    assert r.units == tuple(CHANNEL_UNITS[c] for c in CHANNELS)
    assert r.source == "jsbsim" and r.meta["event"] is None
    np.testing.assert_allclose(r.dt, 4 * s.dt)
    assert np.all(r.values[:, 0] == 0.0)  # sample 0 is the trim
    trim_abs = r.meta["trim"]
    assert trim_abs["u"] == op.states["u"] and trim_abs["theta"] == op.theta_e
    np.testing.assert_allclose(trim_abs["tau"], sum(op.controls["thrust_lbf"]), rtol=1e-12)
    # level trim: the specific force at the c.g. carries the weight (≈ -g, down positive)
    assert -33.0 < trim_abs["az"] < -31.0


def test_one_frame_delay_surface_at_t_n_states_at_t_n_plus_1(a4_trim):
    s, op = a4_trim
    start = 240 * s.dt  # on the grid
    m = Manoeuvre({"eta": Step(0.002, start)}, 2.0)
    r = fly(s, op, m)
    b = fly(s, op, m, baseline=True)
    n = round(start / s.dt)
    assert r["eta"][n - 1] == 0.0 and r["eta"][n] == pytest.approx(0.002, abs=ETA_ROUND_OFF)
    dq = r["q"] - b["q"]
    assert np.all(dq[: n + 1] == 0.0)  # the surface acts from t_n, the states move after it
    assert dq[n + 1] < 0.0  # trailing edge down: nose-down pitch acceleration


def test_reset_and_fly_twice_is_bit_identical(a4_trim):
    s, op = a4_trim
    m = Manoeuvre({"eta": Doublet(math.radians(0.5), 0.5, 0.5)}, 3.0)
    first = fly(s, op, m)
    fly(s, op, Manoeuvre({"epsilon": Step(0.1, 0.2)}, 1.0))  # something else in between
    second = fly(s, op, m)
    assert np.array_equal(first.values, second.values)
    assert np.array_equal(first.time, second.time)


def test_unforced_baseline_is_flat_against_a_forced_flight(a4_trim):
    s, op = a4_trim
    m = Manoeuvre({"eta": Doublet(math.radians(0.5), 1.0, 0.5)}, 10.0)
    forced = fly(s, op, m)
    base = fly(s, op, m, baseline=True)
    assert base.source == "baseline" and base.n == forced.n
    assert np.all(base["eta"] == 0.0) and np.all(base["epsilon"] == 0.0)
    for ch in ("q", "alpha", "az", "w"):
        assert np.abs(base[ch]).max() < 1e-3 * np.abs(forced[ch]).max(), ch
    # theta does drift: the trim holds q = 0 while the local horizon turns under the aircraft
    # at V0/R over the round Earth, so theta grows by about V0 t / R (3.5e-4 rad in 10 s)
    r_earth = s.get("inertial/sea-level-radius_ft") + op.states["h"]
    curvature = op.V0 * base.time[-1] / r_earth
    assert 0.5 * curvature < base["theta"][-1] < 1.5 * curvature
    assert base["theta"][-1] < 0.05 * np.abs(forced["theta"]).max()


def test_throttle_perturbation_is_added_to_every_engine_and_recorded(a4_trim):
    s, op = a4_trim
    m = Manoeuvre({"epsilon": Step(0.05, 0.5)}, 3.0)
    r = fly(s, op, m, record_dt=0.05)
    np.testing.assert_allclose(r["epsilon"], np.where(r.time >= 0.5, 0.05, 0.0), atol=1e-15)
    assert r["tau"][-1] > 100.0  # lbf: more thrust
    assert np.all(r["eta"] == 0.0)
    # the command is restored afterwards
    assert s.get("fcs/throttle-cmd-norm[0]") == op.controls["throttle"][0]


def test_record_dt_must_be_a_multiple_of_dt(a4_trim):
    s, op = a4_trim
    with pytest.raises(ConfigError, match="record_dt"):
        fly(s, op, Manoeuvre({"eta": Step(0.001)}, 1.0), record_dt=1.5 * s.dt)


def test_stall_is_reported_with_its_time_and_the_response_is_truncated():
    s = Session("c172p")
    op = trim(s, FlightCondition("c172p", 5000, ktas=90))
    r = fly(s, op, Manoeuvre({"eta": Step(math.radians(-20), 1.0)}, 20.0))
    ev = r.meta["event"]
    assert ev["kind"] == "stall" and 1.0 < ev["time"] < 10.0
    assert r.time[-1] == ev["time"] and "stall" in ev["message"]
    alpha = r["alpha"] + r.meta["trim"]["alpha"]
    assert alpha[-1] > r.meta["envelope"]["alpha_max"] >= alpha[-2]


@pytest.mark.slow
def test_ground_contact_is_reported(a4_trim):
    s, op = a4_trim
    r = fly(s, op, Manoeuvre({"eta": Step(math.radians(4), 1.0)}, 120.0), record_dt=0.05)
    ev = r.meta["event"]
    assert ev["kind"] == "ground" and 5.0 < ev["time"] < 60.0
    h = r["h"] + r.meta["trim"]["h"]
    assert h[-1] < 50.0 <= h[-2]


def test_model_whose_fcs_does_not_drive_elevator_pos_rad_is_refused():
    from linval.errors import PropertyError

    s = Session("T38")  # drives fcs/elevator-pos-norm only
    op = trim(s, FlightCondition("T38", 25000, mach=0.8))
    with pytest.raises(PropertyError, match="direct"):
        fly(s, op, Manoeuvre({"eta": Step(0.001)}, 1.0))


def test_cached_baseline_equals_one_flown_in_a_fresh_session(a4_trim):
    s, op = a4_trim
    m = Manoeuvre({"eta": Step(0.001, 0.5)}, 2.0)
    first = fly(s, op, m, baseline=True)
    first.values[0, 0] = 123.0  # a caller scribbling on its copy must not reach the cache
    again = fly(s, op, m, baseline=True)
    fresh_s = Session("A4")
    fresh = fly(fresh_s, trim(fresh_s, op.condition), m, baseline=True)
    assert again.values[0, 0] == 0.0
    assert np.array_equal(again.values, fresh.values)


def test_time_convention_a_linear_model_stepped_like_jsbsim_needs_no_shift(a4_trim):
    """The recorded eta[k] drives the derivative at t_k: stepping the linearised A4 with
    JSBSim's own AB2 recurrence and the recorded input matches with no shift, and a shift of
    one sample either way is an order of magnitude worse."""
    from linval.nonlinear.linearize import linearize

    s, op = a4_trim
    model = linearize(s, op)
    A, B = model.A, model.B[:, model.inputs.index("eta")]
    m = Manoeuvre({"eta": Doublet(1e-5, 0.5, 0.5)}, 3.0)
    r = fly(s, op, m).minus(fly(s, op, m, baseline=True))
    u = np.concatenate([[0.0], r["eta"], [r["eta"][-1]]])

    def stepped(shift):
        x, f_prev, out = np.zeros(4), np.zeros(4), [np.zeros(4)]
        for k in range(r.n - 1):
            f = A @ x + B * u[1 + k + shift]
            x = x + s.dt * (1.5 * f - 0.5 * f_prev)
            f_prev = f
            out.append(x)
        return np.array(out).T

    def err(x):
        return max(
            np.abs(r[c] - x[i]).max() / np.abs(r[c]).max()
            for i, c in enumerate(("u", "w", "q", "theta"))
        )

    aligned = err(stepped(0))
    assert aligned < 1e-2  # what is left is the linearisation itself (α̇ effects, steps)
    assert err(stepped(-1)) > 5 * aligned and err(stepped(1)) > 5 * aligned


def test_a_transient_excursion_mid_block_truncates_at_its_first_sample(a4_trim):
    """The envelope is checked on the last sample of each 1 s block and over the whole record
    at the end: an excursion that is over before its block ends still truncates the flight at
    its first sample outside (here a pitch-rate limit below the doublet's peak)."""
    from dataclasses import replace

    from linval.nonlinear.envelope import envelope

    s, op = a4_trim
    man = Manoeuvre({"eta": Doublet(math.radians(1.0), 1.1, 0.1)}, 3.0)  # inside block 2
    free = fly(s, op, man)
    q = np.abs(free["q"])
    ends = np.arange(round(1.0 / s.dt), free.n, round(1.0 / s.dt))  # where blocks end
    limit = 1.01 * q[ends].max()  # every block ends inside the limit ...
    assert q.max() > 1.2 * limit  # ... and the doublet's peak is well outside it
    first = int(np.flatnonzero(q > limit)[0])
    key = ("envelope", op.condition)
    env = envelope(s, op)
    s.cache[key] = replace(env, q_max=limit + abs(op.states["q"]))
    try:
        cut = fly(s, op, man)
    finally:
        s.cache[key] = env
    assert cut.meta["event"]["kind"] == "diverged"
    assert cut.n == first + 1
    np.testing.assert_array_equal(cut.values, free.values[:, : first + 1])


def test_total_thrust_of_a_four_engine_jet_is_the_sum_of_its_engines():
    """On the B747 (four engines, no thrust angles) fly reads forces/fbx-prop-lbs alone; tau
    must equal the sum of the four thrust-lbs read after every frame, bit for bit."""
    from linval.nonlinear.fly import _thrust_reads
    from linval.nonlinear.trim import restore_trim

    s = Session("B747")
    op = trim(s, FlightCondition("B747", 35000, kcas=280))
    man = Manoeuvre({"epsilon": Step(0.05, 0.2)}, 1.0)
    r = fly(s, op, man)
    assert _thrust_reads(s) == ["forces/fbx-prop-lbs"]
    restore_trim(s, op)
    thr = [min(1.0, t + 0.05) for t in op.controls["throttle"]]
    total = []
    for k in range(r.n):
        if k:
            for i, t in enumerate(thr if k * s.dt >= 0.2 - 1e-12 else op.controls["throttle"]):
                s.set(f"fcs/throttle-cmd-norm[{i}]", t)
            s.fdm.run()
        acc = 0.0
        for i in range(4):
            acc += s.get(f"propulsion/engine[{i}]/thrust-lbs")
        total.append(acc)
    total = np.array(total)
    assert np.ptp(total) > 100.0  # the step moved the thrust
    np.testing.assert_array_equal(r["tau"], total - total[0])


def test_dense_commands_recorded_every_other_step_match_a_plain_loop(a4_trim):
    """A ramp changes the command at every step, so fly writes it before every run (the dense
    generated loop) and records every second step: the same bits as the plainest loop."""
    from linval.manoeuvres import Ramp

    s, op = a4_trim
    m = Manoeuvre({"eta": Ramp(math.radians(0.5), start=0.2, duration=1.0)}, 1.5)
    r = fly(s, op, m, record_dt=2 * s.dt)
    _assert_plain_loop_bits(s, op, m, r, 2)
    assert np.ptp(r["eta"]) > math.radians(0.4)  # the ramp was flown


def _assert_plain_loop_bits(s, op, m, r, every):
    """``r``, fly's recording of ``m`` every ``every`` steps, is what the plainest loop records:
    the elevator command written before every run, the state read after every ``every``-th.
    Returns the commands."""
    from linval.nonlinear.trim import restore_trim

    n = (r.n - 1) * every
    sig = m.sample(np.round(np.arange(1, n + 1) * s.dt, 12))
    e_cmd = elevator_map(s, op).command_for(op.controls["elevator_rad"] + sig["eta"])
    restore_trim(s, op)
    props = [
        "velocities/u-fps",
        "velocities/q-rad_sec",
        "attitude/theta-rad",
        "position/h-sl-ft",
        "fcs/elevator-pos-rad",
    ]
    rec = [[s.get(p) for p in props]]
    for k in range(n):
        s.fdm["fcs/elevator-cmd-norm"] = float(e_cmd[k])
        s.fdm.run()
        if k % every == every - 1:
            rec.append([s.get(p) for p in props])
    rec = np.array(rec).T
    for name, row in zip(("u", "q", "theta", "h", "eta"), rec, strict=True):
        np.testing.assert_array_equal(r[name], row - row[0], err_msg=name)
    return e_cmd


@pytest.mark.parametrize("every", [2, 3])
def test_commands_changing_inside_a_recorded_sample_match_a_plain_loop(a4_trim, monkeypatch, every):
    """With one frame of lead, a doublet on whole seconds changes the command on an odd run:
    inside a sample recorded every second (or third) step. fly writes the commands only where
    they change, flying those samples run by run, and gets the bits of the plainest loop,
    which writes before every run."""
    import importlib

    flymod = importlib.import_module("linval.nonlinear.fly")
    s, op = a4_trim
    m = Manoeuvre({"eta": Doublet(math.radians(0.5), 1.0, 1.0)}, 4.0)
    used = []
    made = flymod.stepper
    monkeypatch.setattr(flymod, "stepper", lambda *a: used.append(a[-1]) or made(*a))
    r = fly(s, op, m, record_dt=every * s.dt)
    assert used == [True]  # the sparse loop, not every step
    e_cmd = _assert_plain_loop_bits(s, op, m, r, every)
    assert any(k % every for k in np.flatnonzero(np.diff(e_cmd)) + 1)  # inside a sample


def test_a_command_written_by_the_model_makes_fly_write_every_step(a4_trim, monkeypatch):
    """Commands are written only where they change; if something in the model writes one in
    between (an autopilot), fly notices after the block, restores the trim and flies again
    writing before every step. Simulated here by overwriting the elevator command once."""
    import importlib

    flymod = importlib.import_module("linval.nonlinear.fly")  # the package's `fly` is the function
    s, op = a4_trim
    m = Manoeuvre({"eta": Doublet(math.radians(0.5), 0.5, 0.5)}, 3.0)
    clean = fly(s, op, m, record_dt=2 * s.dt)
    made = flymod.stepper
    calls = {"sparse": 0, "dense": 0}

    def meddling(session, setter_names, getter_names, every, sparse):
        step = made(session, setter_names, getter_names, every, sparse)
        if not sparse:
            calls["dense"] += 1
            return step

        def step_and_overwrite(r0, r1, buf):
            step(r0, r1, buf)
            if calls["sparse"] == 0:
                session.node("fcs/elevator-cmd-norm").set_double_value(0.123)
            calls["sparse"] += 1

        return step_and_overwrite

    monkeypatch.setattr(flymod, "stepper", meddling)
    again = fly(s, op, m, record_dt=2 * s.dt)
    assert calls["sparse"] >= 1  # first flown writing only where the commands change
    assert calls["dense"] == 1  # flown again, writing every step
    np.testing.assert_array_equal(again.values, clean.values)
