"""The generated aircraft in JSBSim (linval.generate): the loop it closes, longitudinal
and lateral.

References are independent of the generator: the linear model from the same table, JSBSim's
own linearisation of the generated aircraft, the exact first-order step response of the engine,
and two physical identities of a mirror-symmetric aircraft: its lateral channels are odd in a
lateral input (so the even part of their error is zero), and breaking the symmetry with the
Earth's rotation makes that even part grow like the square of the amplitude.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from linval.generate import load_spec, write_aircraft
from linval.linear.derivatives import from_american
from tests.helpers.generate import F104, NAVION, NAVION_LATERAL, _spec

#: Earth's rotation rate [rad/s] (WGS84), for the symmetry-breaking variant.
EARTH_RATE = 7.292115e-5
#: The aerodynamics are linear in v, p, r, ξ, ζ, so JSBSim's central differences return the
#: table at the trim actually reached up to one term: gravity's g cos θ sin φ differenced over
#: ±h (h = THETA_STEP = 1e-4 rad) gives g (1 − h²/6), 5.4e-8 ft/s² short of g (1.7e-9
#: relative), which moves the spiral root by 1.6e-9 relative and the others by ≤ 5e-11.
#: With that term corrected, every entry agrees to 3e-14 and the roots to 6e-15 (rounding).
ROW_RTOL = 1e-12
ROOT_RTOL = 1e-13
#: The roots of the uncorrected table model: the spiral's 1.6e-9 with a margin.
ROOT_RTOL_TABLE = 1e-8


# -- through JSBSim -----------------------------------------------------------------------------
def _generated(tmp_path, name, **changes):
    """A variant of the Navion written under tmp_path (the shipped one for no changes)."""
    from linval.condition import FlightCondition
    from linval.nonlinear.session import Session
    from linval.nonlinear.trim import trim
    from linval.paths import add_aircraft_path

    spec = _spec(**changes)
    if changes:
        spec = write_aircraft(dataclasses.replace(spec, name=name), tmp_path / name).spec
        add_aircraft_path([tmp_path])
    s = Session(spec.name)
    op = trim(s, FlightCondition(spec.name, spec.altitude_ft, ktas=spec.ktas, gamma_deg=0.0))
    return spec, s, op


@pytest.mark.parametrize("ixz", [0.0, 200.0], ids=["shipped", "ixz200"])
def test_lateral_linearisation_is_the_table(tmp_path, monkeypatch, ixz):
    """linval's JSBSim lateral model of the generated aircraft is the table's lateral model
    at the trim reached, with and without a product of inertia (which also checks that the
    generator writes JSBSim's <ixz> as −Ixz)."""
    from linval.nonlinear.lateral import linearize_axis
    from linval.nonlinear.linearize import THETA_STEP

    monkeypatch.delenv("LINVAL_AIRCRAFT_PATH", raising=False)
    spec, s, op = _generated(tmp_path, "navixz", **({"Ixz": ixz} if ixz else {}))
    assert s.get("inertia/ixz-slugs_ft2") == -ixz
    lm = linearize_axis(s, op, "lateral")
    ref = spec.lateral_model(V0=op.V0, theta_e=op.theta_e, gamma_e=op.gamma_e)
    assert lm.states == ref.states and lm.inputs == ref.inputs
    ours = np.sort_complex(np.linalg.eigvals(lm.A))
    theirs = np.sort_complex(np.linalg.eigvals(ref.A))
    assert_allclose(ours, theirs, rtol=ROOT_RTOL_TABLE)
    rel = np.abs(ours - theirs) / np.abs(theirs)
    spiral = np.argmin(np.abs(theirs))
    assert 1e-9 < rel[spiral] < 3e-9  # the g h²/6 below, on the root most sensitive to it
    assert np.max(np.delete(rel, spiral)) < 1e-10
    # the one difference: the finite-difference truncation of sin φ in the gravity term
    truncation = ref.A[0, 3] * THETA_STEP**2 / 6
    assert ref.A[0, 3] - lm.A[0, 3] == pytest.approx(truncation, rel=1e-3)
    exact = ref.A.copy()
    exact[0, 3] -= truncation
    scale = np.abs(ref.A[:3]).max(axis=1, keepdims=True)
    assert_allclose(lm.A[:3] / scale, exact[:3] / scale, atol=ROW_RTOL)
    assert_allclose(lm.A[3], ref.A[3], atol=1e-15)
    assert_allclose(lm.B, ref.B, rtol=ROW_RTOL, atol=1e-12)
    assert_allclose(ours, np.sort_complex(np.linalg.eigvals(exact)), rtol=ROOT_RTOL)
    if ixz:  # the product of inertia matters: 0.3-2.1 % on the roots
        plain = dataclasses.replace(spec, Ixz=0.0).lateral_model()
        moved = np.abs(np.sort_complex(np.linalg.eigvals(plain.A)) - theirs) / np.abs(theirs)
        assert 0.002 < moved.min() and moved.max() < 0.03


@pytest.mark.parametrize("inp", ["xi", "zeta"])
def test_lateral_doublets_fit_and_are_exactly_odd(inp):
    """0.2° aileron and rudder doublets fit p, r, φ, β ≥ 95 % (the issue's bar), and the
    lateral response of the mirror-symmetric aircraft is exactly odd: flying −a gives minus
    the +a response to the last bit, so the even part of every lateral error is zero."""
    from linval.condition import FlightCondition
    from linval.validation.validator import Validator, manoeuvre_from_spec

    spec = _spec()
    cond = FlightCondition(spec.name, spec.altitude_ft, ktas=spec.ktas, gamma_deg=0.0)
    v = Validator()
    runs = {}
    for sign in (1.0, -1.0):
        m = manoeuvre_from_spec(
            {"input": inp, "shape": "doublet", "amplitude": sign * math.radians(0.2)}
        )
        runs[sign] = v.validate(cond, m)
    r = runs[1.0]
    fits = {ch.name: ch.metrics.fit_percent for ch in r.comparison.channels}
    for ch in ("beta", "p", "r", "phi"):
        assert fits[ch] >= 95.0, (ch, fits[ch])
    assert r.passed
    for ch in ("beta", "p", "r", "phi", "ay"):
        yp, ym = r.comparison.reference[ch], runs[-1.0].comparison.reference[ch]
        assert np.max(np.abs(yp + ym)) == 0.0, ch


@pytest.mark.parametrize("inp", ["aileron", "rudder"])
def test_even_part_is_second_order_once_the_symmetry_is_broken(tmp_path, monkeypatch, capsys, inp):
    """The sweep's decomposition on the smooth aircraft: on the shipped (non-rotating) Navion
    the lateral channels' even part is zero (no slope: there is nothing to fit); on the same
    aircraft over a planet rotating at the Earth's rate, Coriolis terms couple the
    longitudinal response — even in the input and, the aerodynamics being smooth, quadratic in
    it — back into the lateral channels, and their even part has slope 2 (measured 1.995-2.000;
    the jets, whose tables are V-shaped at β = 0, show about 1)."""
    from linval.cli import main

    monkeypatch.delenv("LINVAL_AIRCRAFT_PATH", raising=False)
    spec = _spec()
    args = [
        "sweep",
        spec.name,
        "--altitude",
        "5000",
        "--ktas",
        f"{spec.ktas:.4f}",
        "--input",
        inp,
        "--json",
    ]
    assert main(args) in (0, 1)
    flat = json.loads(capsys.readouterr().out)
    for ch in ("beta", "p", "r", "phi", "ay"):  # even part exactly zero: nothing to fit
        assert flat["slope_even"][ch] is None, (ch, flat["slope_even"][ch])
    psi = flat["slope_even"]["psi"]  # a constant round-off offset of the heading, if any
    assert psi is None or abs(psi) < 0.1
    write_aircraft(
        dataclasses.replace(spec, name="navrot", planet_rotation_rad_s=EARTH_RATE),
        tmp_path / "navrot",
    )
    args[1] = "navrot"
    assert main([*args, "--aircraft-path", str(tmp_path)]) in (0, 1)
    rot = json.loads(capsys.readouterr().out)
    for ch in ("beta", "p", "r", "phi", "psi", "ay"):
        assert 1.98 <= rot["slope_even"][ch] <= 2.02, (ch, rot["slope_even"][ch])


@pytest.mark.slow
@pytest.mark.parametrize("inp", ["aileron", "rudder"])
def test_cli_lateral_json_channels_on_the_generated_aircraft(capsys, inp):
    """The contract as a new user meets it: validate, sweep and freq --input aileron|rudder
    --json give the channels beta, p, r, phi, psi, ay (freq: its four defaults, all six with
    --outputs)."""
    from linval.cli import main

    spec = _spec()
    where = [spec.name, "--altitude", "5000", "--ktas", f"{spec.ktas:.4f}", "--input", inp]
    lateral = ["beta", "p", "r", "phi", "psi", "ay"]
    assert main(["validate", *where, "--amplitude", "0.2deg", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [c["name"] for c in out["channels"]] == lateral and out["pass"] is True
    dutch = next(m for m in out["estimated_modes"] if m["name"] == "dutch roll")
    assert dutch["passed"] and "period ±0.5 s or ±10 %, the larger" in dutch["rule"]
    assert dutch["period_nonlinear"] == pytest.approx(dutch["period_linear"], rel=1e-3)
    assert main(["sweep", *where, "--json"]) in (0, 1)
    out = json.loads(capsys.readouterr().out)
    assert list(out["errors"]) == lateral and list(out["validity_limits"]) == lateral
    band = ["--band", "0.5,10"]  # a shorter excitation (20 periods of 0.5 rad/s)
    assert main(["freq", *where, *band, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert sorted(r["output"] for r in out["responses"]) == ["beta", "p", "phi", "r"]
    assert main(["freq", *where, *band, "--outputs", ",".join(lateral), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [r["output"] for r in out["responses"]] == lateral and out["pass"] is True


@pytest.mark.parametrize("inp", ["aileron", "rudder"])
def test_lateral_nonlinear_part_is_cubic(capsys, inp):
    """With the even part zero by symmetry, what small-perturbation theory neglects in the
    lateral channels is the odd cubic term: the decomposition's nonlinear part grows like a³
    (slope 3; measured 2.990-2.999 on every lateral channel from 1° to 2° and 2° to 4° aileron)."""
    from linval.cli import main

    spec = _spec()
    parts = []
    for a in ("1deg", "2deg"):
        code = main(
            [
                "validate",
                spec.name,
                "--altitude",
                "5000",
                "--ktas",
                f"{spec.ktas:.4f}",
                "--input",
                inp,
                "--amplitude",
                a,
                "--decompose",
                "--json",
            ]
        )
        assert code in (0, 1)
        out = json.loads(capsys.readouterr().out)
        parts.append({c["name"]: c["error_parts"]["nonlinear"] for c in out["channels"]})
    for ch in ("beta", "p", "r", "phi", "psi", "ay"):
        slope = math.log2(parts[1][ch] / parts[0][ch])
        assert 2.95 <= slope <= 3.05, (ch, slope)


@pytest.mark.parametrize("inp", ["xi", "zeta"])
def test_longitudinal_response_to_a_lateral_input_is_even_and_quadratic(inp):
    """Where the even part of a lateral input's response lives on the symmetric aircraft: the
    longitudinal channels, exactly even (−a gives the +a response to the last bit) and, the
    aircraft being smooth, quadratic (slope 2; measured 1.9998-2.0000 on u, α, q, θ, h)."""
    from linval.manoeuvres import Doublet, Manoeuvre
    from linval.nonlinear.fly import fly

    _, s, op = _generated(None, "")
    base = fly(s, op, Manoeuvre({}, 10.0), record_dt=2 * s.dt, baseline=True, lateral=True)
    runs = {
        a: fly(
            s, op, Manoeuvre({inp: Doublet(math.radians(a), 1.0, 1.0)}, 10.0), record_dt=2 * s.dt
        )
        for a in (0.2, -0.2, 0.4)
    }
    for ch in ("u", "alpha", "q", "theta", "h"):
        y = {a: r[ch] - base[ch] for a, r in runs.items()}
        assert np.max(np.abs(y[0.2] - y[-0.2])) == 0.0, ch
        slope = math.log2(np.max(np.abs(y[0.4])) / np.max(np.abs(y[0.2])))
        assert 1.99 <= slope <= 2.01, (ch, slope)


def test_the_lateral_table_itself_as_the_model(capsys):
    """The book's data against JSBSim's flight, with no linearisation in between: Nelson's
    lateral table as --model fits a rudder doublet like linval's own model (≥ 99 %), and shows
    its aileron sign convention as a fit of −100 % — which Part 60's absolute bounds (±2°/s,
    ±2°) still pass at 0.2°."""
    from linval.cli import main

    spec = _spec()
    fits = {}
    for inp in ("rudder", "aileron"):
        code = main(
            [
                "validate",
                spec.name,
                "--altitude",
                "5000",
                "--ktas",
                f"{spec.ktas:.4f}",
                "--input",
                inp,
                "--amplitude",
                "0.2deg",
                "--model",
                str(NAVION_LATERAL),
                "--json",
            ]
        )
        out = json.loads(capsys.readouterr().out)
        assert code == 0 and out["pass"] is True
        fits[inp] = {c["name"]: c["fit_percent"] for c in out["channels"]}
    assert min(fits["rudder"][ch] for ch in ("beta", "p", "r", "phi")) >= 99.0
    assert max(fits["aileron"][ch] for ch in ("beta", "p", "r", "phi")) < -99.0


def test_six_dof_model_is_block_diagonal_but_for_the_earths_rotation(tmp_path, monkeypatch):
    """--axis both on the generated Navion: over the non-rotating planet the coupling blocks
    vanish (lateral rows from longitudinal states exactly, the other block to round-off); over a
    planet rotating at Ω the Coriolis term appears exactly: ∂v̇/∂θ = −2ΩV0 and ∂v̇/∂w = 2Ω
    (flying north on the equator) — the path by which the quadratic longitudinal response
    reaches the lateral channels as their slope-2 even part."""
    from linval.nonlinear.lateral import linearize_axis

    monkeypatch.delenv("LINVAL_AIRCRAFT_PATH", raising=False)
    for rate in (0.0, EARTH_RATE):
        changes = {"planet_rotation_rad_s": rate} if rate else {}
        _, s, op = _generated(tmp_path, "navrot6", **changes)
        lm = linearize_axis(s, op, "both")
        lon = [lm.states.index(x) for x in ("u", "w", "q", "theta")]
        lat = [lm.states.index(x) for x in ("v", "p", "r", "phi")]
        A = lm.A
        if not rate:
            assert np.max(np.abs(A[np.ix_(lat, lon)])) == 0.0
            assert np.max(np.abs(A[np.ix_(lon, lat)])) < 1e-11 * np.max(np.abs(A))
        else:
            assert s.get("position/lat-geod-deg") == 0.0 and s.get("attitude/psi-deg") == 0.0
            v, w, theta = (lm.states.index(x) for x in ("v", "w", "theta"))
            assert A[v, theta] == pytest.approx(-2 * rate * op.V0, rel=1e-6)
            assert A[v, w] == pytest.approx(2 * rate, rel=1e-6)


#: Trim tolerance of JSBSim's trim on ẇ is 1e-3 ft/s²; with |Z_w| ≈ 0.4/s that leaves the trim
#: up to ~3e-3 ft/s away from the design w, i.e. ~1e-5 rad of incidence at 300 ft/s.
DESIGN_ALPHA_TOL = 2e-5
#: The aerodynamics are linear, so central differences are exact up to rounding (~1e-12
#: relative measured); 1e-8 leaves room for the difference-step truncation of the kinematics.
LINEARISATION_RTOL = 1e-8
#: Pitch-rate/incidence integration error of JSBSim at dt = 1/240 s against the exact ZOH
#: linear model: measured 1.4 % (0.35 % at 1/960 s: first order in dt), not an amplitude effect.
INTEGRATION_RTOL = 0.02


# -- through JSBSim -----------------------------------------------------------------------------
def _trimmed(table: Path, dt: float | None = None):
    from linval.condition import FlightCondition
    from linval.nonlinear.session import Session
    from linval.nonlinear.trim import trim

    spec = load_spec(table)
    s = Session(spec.name) if dt is None else Session(spec.name, dt=dt)
    cond = FlightCondition(spec.name, spec.altitude_ft, ktas=spec.ktas, gamma_deg=0.0)
    return spec, s, cond, trim(s, cond)


@pytest.mark.parametrize("table", [F104, NAVION], ids=["cook_f104", "nelson_navion"])
def test_trims_at_design_and_linearises_to_its_table(table):
    from linval.nonlinear.linearize import linearize

    spec, s, _cond, op = _trimmed(table)
    assert op.alpha_e == pytest.approx(spec.alpha_e, abs=DESIGN_ALPHA_TOL)
    assert op.V0 == pytest.approx(spec.V0, rel=1e-6)
    # the throttle may sit off by what the trim's u̇ tolerance (1e-3 ft/s²) is worth in thrust
    thr_tol = 2 * 1e-3 * spec.mass_slug / spec.engine.k_tau
    assert op.controls["throttle"][0] == pytest.approx(spec.engine.trim_throttle, abs=thr_tol)
    assert op.controls["elevator_rad"] == pytest.approx(0.0, abs=1e-6)  # design trim at η = 0
    assert s.get("accelerations/gravity-ft_sec2") == pytest.approx(spec.g, rel=1e-9)

    lm = linearize(s, op)
    # the table's model at the trim JSBSim actually reached (θe, αe within DESIGN_ALPHA_TOL)
    ref = from_american(
        spec.derivatives,
        V0=op.V0,
        theta_e=op.theta_e,
        gamma_e=op.gamma_e,
        g=spec.g,
        outputs=("u", "w", "q", "theta"),
    )
    scale = np.abs(ref.A[:3, :4]).max(axis=1, keepdims=True)
    assert_allclose(lm.A[:3, :4] / scale, ref.A[:3, :4] / scale, atol=LINEARISATION_RTOL)
    bscale = np.abs(ref.B[:3, 0]).max()
    assert_allclose(lm.B[:3, 0] / bscale, ref.B[:3, 0] / bscale, atol=LINEARISATION_RTOL)
    td = spec.thrust_derivatives()
    assert_allclose(lm.B[:3, 1], [td["x_tau"], td["z_tau"], td["m_tau"]], atol=1e-12)
    assert_allclose(
        np.sort_complex(lm.poles()), np.sort_complex(np.linalg.eigvals(ref.A[:4, :4])), rtol=1e-7
    )


def test_engine_thrust_is_an_exact_first_order_lag_without_a_jump():
    spec, s, _cond, op = _trimmed(F104)
    T0 = op.controls["thrust_lbf"][0]
    s.run_frames(24)  # unforced: no jump, no drift of the lag state after trim
    assert s.get("propulsion/engine[0]/thrust-lbs") == pytest.approx(T0, rel=1e-12)
    s.set("simulation/models/FGPropagate/enabled", 0)  # freeze the airframe, keep the engine
    step = 0.05
    s.set("fcs/throttle-cmd-norm[0]", op.controls["throttle"][0] + step)
    n = 480
    thrust = np.empty(n)
    for k in range(n):
        s.fdm.run()
        thrust[k] = s.get("propulsion/engine[0]/thrust-lbs")
    t = (np.arange(n) + 1) * s.dt  # the command moves the lag state in the frame it is written
    want = T0 + spec.engine.k_tau * step * (1.0 - np.exp(-t / spec.engine.T_tau))
    assert_allclose(thrust, want, rtol=1e-10)


@pytest.mark.slow
def test_nonlinear_minus_linear_is_second_order_in_amplitude():
    """Elevator doublets of ±a and ±a/2 on the generated F-104.

    The even part (y(a) + y(−a))/2 of the baseline-subtracted response is the nonlinear
    remainder: it must scale like a² (ratio 4 when a halves). The odd part must be the table's
    linear response, up to JSBSim's integration error (first order in dt, INTEGRATION_RTOL).
    """
    from linval.linear.simulate import simulate

    spec, s, cond, op = _trimmed(F104)
    from linval.nonlinear.trim import trim

    dt, duration = s.dt, 8.0
    n = round(duration / dt)
    t = np.arange(n + 1) * dt
    props = ("velocities/w-fps", "velocities/q-rad_sec", "attitude/theta-rad")
    nodes = [s.node(p) for p in props]
    cmd = s.node("fcs/elevator-cmd-norm")

    def doublet(a):
        return np.where((t >= 1) & (t < 2), a, np.where((t >= 2) & (t < 3), -a, 0.0))

    def fly(a):
        trim(s, cond)
        x0 = np.array([nd.get_double_value() for nd in nodes])
        c0, u = cmd.get_double_value(), doublet(a)
        y = np.zeros((len(nodes), n + 1))
        for k in range(n):
            cmd.set_double_value(c0 + u[k] / spec.elevator_gain_rad)
            s.fdm.run()
            y[:, k + 1] = [nd.get_double_value() for nd in nodes]
        return y - x0[:, None]

    lm = from_american(
        spec.derivatives,
        V0=op.V0,
        theta_e=op.theta_e,
        gamma_e=op.gamma_e,
        g=spec.g,
        outputs=("u", "w", "q", "theta"),
    )
    base = fly(0.0)
    even, odd_err = [], []
    for a in (math.radians(2.0), math.radians(1.0)):
        yp, ym = fly(a) - base, fly(-a) - base
        # states answer one frame after the command (JSBSim's input timing)
        lin = simulate(lm, t, {"eta": np.concatenate([[0.0], doublet(a)[:-1]])})
        L = np.array([lin[k] for k in ("w", "q", "theta")])
        peak = np.abs(L).max(axis=1)
        even.append(np.abs((yp + ym) / 2).max(axis=1) / peak)
        odd_err.append(np.abs((yp - ym) / 2 - L).max(axis=1) / peak)
    # relative even part ∝ a: halving a halves it (the absolute remainder quarters)
    assert_allclose(even[0] / even[1], 2.0, rtol=0.05)
    assert np.all(np.array(odd_err) < INTEGRATION_RTOL)
