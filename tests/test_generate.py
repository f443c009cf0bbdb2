"""The generated aircraft (linval.generate): its XML, and the loop it closes through JSBSim.

References are independent of the generator: the linear model is built by
:func:`linval.linear.derivatives.from_american` from the same table, the Navion table is checked
against the modes Nelson prints for it, and the engine against the exact first-order step
response ``1 − e^(−t/T)``.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from linval.errors import ConfigError
from linval.generate.spec import AircraftSpec, load_spec
from linval.generate.writer import aircraft_xml, write_aircraft
from linval.linear.derivatives import from_american

ROOT = Path(__file__).resolve().parents[1]
TABLES = ROOT / "examples" / "derivatives"
F104 = TABLES / "cook_f104.toml"
NAVION = TABLES / "nelson_navion.toml"

#: Trim tolerance of JSBSim's trim on ẇ is 1e-3 ft/s²; with |Z_w| ≈ 0.4/s that leaves the trim
#: up to ~3e-3 ft/s away from the design w, i.e. ~1e-5 rad of incidence at 300 ft/s.
DESIGN_ALPHA_TOL = 2e-5
#: The aerodynamics are linear, so central differences are exact up to rounding (~1e-12
#: relative measured); 1e-8 leaves room for the difference-step truncation of the kinematics.
LINEARISATION_RTOL = 1e-8
#: Pitch-rate/incidence integration error of JSBSim at dt = 1/240 s against the exact ZOH
#: linear model: measured 1.4 % (0.35 % at 1/960 s: first order in dt), not an amplitude effect.
INTEGRATION_RTOL = 0.02


# -- the tables and the XML (no JSBSim) ---------------------------------------------------------
def test_navion_table_reproduces_nelsons_modes():
    """Transcription check of the second data set: Nelson prints -2.5 ± 2.59j, -0.017 ± 0.213j."""
    spec = load_spec(NAVION)
    lm = from_american(
        spec.derivatives,
        V0=spec.V0,
        theta_e=spec.theta_e,
        g=spec.g,
        outputs=("u", "w", "q", "theta"),
    )
    lam = np.linalg.eigvals(lm.A[:4, :4])
    sp = lam[np.argmax(np.abs(lam))]
    ph = lam[np.argmin(np.abs(lam))]
    assert_allclose([sp.real, abs(sp.imag)], [-2.5, 2.59], atol=0.02)  # Nelson's 2-3 digits
    assert_allclose([ph.real, abs(ph.imag)], [-0.017, 0.213], atol=0.001)


def test_f104_table_is_example_58():
    """The F-104 table, through the American-form builder, gives Example 5.8's concise A, B."""
    spec = load_spec(F104)
    lm = from_american(
        spec.derivatives,
        V0=spec.V0,
        theta_e=spec.theta_e,
        g=spec.g,
        outputs=("u", "w", "q", "theta"),
    )
    V0 = 305.0
    A = lm.A[:4, :4]
    # w → α scaling of §2.1: the α column ×V0, the α row ÷V0
    assert_allclose(
        [A[0, 1] * V0, A[1, 0] / V0, A[1, 1], A[1, 2] / V0, A[2, 1] * V0, A[2, 2]],
        [32.6342, -7.016e-4, -0.4400, 1.0, -4.6829, -0.4498],
        rtol=1e-6,
    )
    assert_allclose(lm.B[1:3, 0] / [V0, 1.0], [-0.0725, -4.6580], rtol=1e-6)
    assert A[0, 3] == pytest.approx(-32.2)


def test_trim_loads_balance_gravity_and_thrust():
    """Physical identity: constant aero force + thrust + weight = 0 in body axes at the design."""
    spec = load_spec(F104)
    spec = AircraftSpec(
        **{
            **{k: getattr(spec, k) for k in spec.__dataclass_fields__},
            "theta_e": math.radians(3.0),
            "gamma_e": math.radians(1.0),
        }
    )
    L = spec.trim_loads()
    m, g, th = spec.mass_slug, spec.g, spec.theta_e
    assert L.X_lbf + L.thrust_lbf - m * g * math.sin(th) == pytest.approx(0.0, abs=1e-9)
    assert L.Z_lbf + m * g * math.cos(th) == pytest.approx(0.0, abs=1e-9)
    assert spec.We == pytest.approx(spec.V0 * math.sin(math.radians(2.0)))


def test_xml_holds_the_derivatives(tmp_path):
    spec = load_spec(F104)
    ga = write_aircraft(spec, tmp_path / "my_f104")
    root = ET.parse(ga.xml).getroot()
    assert root.tag == "fdm_config" and ga.name == "my_f104"
    pitch = root.find("aerodynamics/axis[@name='PITCH']/function/sum")
    coeffs = {}
    for prod in pitch.findall("product"):
        prop = prod.find(".//property").text
        coeffs[prop] = float(prod.find("value").text)
    assert coeffs["velocities/q-rad_sec"] == pytest.approx(spec.Iyy * -0.4498)
    assert coeffs["fcs/elevator-pos-rad"] == pytest.approx(spec.Iyy * -4.658)
    assert "accelerations/wdot-ft_sec2" not in coeffs  # the F-104 table has no ẇ terms


@pytest.mark.parametrize(
    ("patch", "key"),
    [
        ("Xx = 1.0\n", "derivatives.Xx"),
        ("Zw = 'a'\n", "derivatives.Zw"),
        ("Zwdot = 1.5\n", "derivatives.Zwdot"),
    ],
)
def test_bad_tables_name_file_and_key(tmp_path, patch, key):
    text = F104.read_text().replace("[derivatives]\n", "[derivatives]\n" + patch, 1)
    if "Zw = 'a'" in patch:
        text = text.replace("Zw = -0.44\n", "")
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    with pytest.raises(ConfigError) as err:
        load_spec(bad)
    assert err.value.key == key and err.value.file == str(bad)


def test_missing_mass_and_bad_throttle(tmp_path):
    text = F104.read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("weight_lbf = 16300.0", ""))
    with pytest.raises(ConfigError, match="weight_lbf"):
        load_spec(bad)
    bad.write_text(text.replace("k_tau = 10000.0", "k_tau = 1000.0"))
    with pytest.raises(ConfigError, match="throttle"):
        load_spec(bad)


def test_cli_writes_the_aircraft(tmp_path, capsys):
    from linval.cli import main

    assert main(["jsbsim-model", str(NAVION), "--out", str(tmp_path / "nav")]) == 0
    assert (tmp_path / "nav" / "nav.xml").is_file()
    assert "trim throttle" in capsys.readouterr().out
    assert main(["jsbsim-model", str(tmp_path / "missing.toml")]) == 2


def test_shipped_aircraft_are_up_to_date():
    """jsbsim_models/ holds exactly what the generator makes of the shipped tables."""
    for table in (F104, NAVION):
        spec = load_spec(table)
        shipped = ROOT / "jsbsim_models" / spec.name / f"{spec.name}.xml"
        assert shipped.read_text() == aircraft_xml(spec), f"regenerate {shipped}"


# -- through JSBSim -----------------------------------------------------------------------------
def _trimmed(table: Path, dt: float | None = None):
    from linval.condition import FlightCondition
    from linval.nonlinear.session import Session
    from linval.nonlinear.trim import trim

    spec = load_spec(table)
    s = Session(spec.name) if dt is None else Session(spec.name, dt=dt)
    cond = FlightCondition(spec.name, spec.altitude_ft, ktas=spec.ktas, gamma_deg=0.0)
    return spec, s, cond, trim(s, cond)


@pytest.mark.jsbsim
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


@pytest.mark.jsbsim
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


@pytest.mark.jsbsim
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
