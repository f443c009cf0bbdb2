"""The generated aircraft's lateral-directional axis (linval.generate with lateral derivatives).

References are independent of the generator: the lateral model file as ``linval tf`` reads it
(:func:`linval.linear.modelfile.load_model`), Nelson's printed roots, JSBSim's own
linearisation of the generated aircraft, and two physical identities of a mirror-symmetric
aircraft: its lateral channels are odd in a lateral input (so the even part of their error is
zero), and breaking the symmetry with the Earth's rotation makes that even part grow like the
square of the amplitude, the aircraft being smooth.
"""

from __future__ import annotations

import dataclasses
import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from linval.errors import ConfigError
from linval.generate.spec import load_spec
from linval.generate.writer import write_aircraft
from linval.linear.lateral import from_american_lateral
from linval.linear.modelfile import load_model

ROOT = Path(__file__).resolve().parents[1]
TABLES = ROOT / "examples" / "derivatives"
NAVION = TABLES / "nelson_navion.toml"
NAVION_LATERAL = TABLES / "nelson_navion_lateral.toml"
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


def _spec(**changes):
    spec = load_spec(NAVION)
    return dataclasses.replace(spec, **changes) if changes else spec


# -- the table (no JSBSim) ----------------------------------------------------------------------
def test_lateral_data_are_the_lateral_files_in_jsbsim_signs():
    """One data set, read from nelson_navion_lateral.toml: the generator's lateral model is the
    file's (as `linval tf` reads it) with the aileron column negated (Nelson's positive aileron
    rolls left, JSBSim's rolls right), and it has Nelson's printed roots."""
    spec = _spec()
    assert spec.has_lateral and spec.lateral_source == "nelson_navion_lateral.toml"
    assert spec.xi_sign == -1.0 and spec.zeta_sign == 1.0
    ours = spec.lateral_model(sideslip="beta")
    theirs = load_model(NAVION_LATERAL)
    assert ours.states == theirs.states == ("beta", "p", "r", "phi")
    assert_allclose(ours.A, theirs.A, rtol=1e-12, atol=1e-15)
    assert_allclose(ours.B[:, 0], -theirs.B[:, 0], rtol=1e-12)
    assert_allclose(ours.B[:, 1], theirs.B[:, 1], rtol=1e-12)
    assert ours.B[1, 0] > 0 and ours.B[2, 1] < 0  # ξ rolls right, ζ yaws nose left
    lam = np.sort(np.linalg.eigvals(ours.A))
    real = sorted(x.real for x in lam if abs(x.imag) < 1e-9)
    dutch = next(x for x in lam if x.imag > 1e-9)
    assert real == pytest.approx([-8.435, -0.0088], abs=6e-4)  # Nelson's roll and spiral
    assert dutch.imag == pytest.approx(2.335, abs=1e-3)


def test_xml_holds_the_lateral_derivatives(tmp_path):
    spec = _spec()
    root = ET.parse(write_aircraft(spec, tmp_path / "nav").xml).getroot()

    def coeffs(axis):
        terms = root.find(f"aerodynamics/axis[@name='{axis}']/function/sum")
        return {
            p.find(".//property").text: float(p.find("value").text)
            for p in terms.findall("product")
        }

    roll, yaw, side = coeffs("ROLL"), coeffs("YAW"), coeffs("Y")
    assert roll["velocities/p-rad_sec"] == pytest.approx(1048.0 * -8.402)
    assert roll["fcs/left-aileron-pos-rad"] == pytest.approx(1048.0 * 28.916)  # sign flipped
    assert yaw["velocities/v-aero-fps"] == pytest.approx(3530.0 * 4.495 / 176.0)
    assert yaw["fcs/rudder-pos-rad"] == pytest.approx(3530.0 * -4.597)
    assert side["fcs/rudder-pos-rad"] == pytest.approx(spec.mass_slug * 12.24)
    names = {c.get("name") for c in root.findall("flight_control/channel")}
    assert {"Pitch", "Roll", "Yaw", "Engine lag"} == names
    # a longitudinal-only table writes neither lateral axes nor lateral channels
    lon = ET.parse(
        write_aircraft(dataclasses.replace(spec, lateral={}), tmp_path / "lon").xml
    ).getroot()
    assert lon.find("aerodynamics/axis[@name='ROLL']") is None
    assert lon.find("flight_control/channel[@name='Roll']") is None


def test_primed_inline_lateral_table_is_unprimed_exactly(tmp_path):
    """An inline [lateral] table of primed derivatives with Ixz ≠ 0: the generator unprimes
    them, and the model built from the unprimed ones through the descriptor form equals the
    primed formula's model."""
    ixz = 150.0
    primed = {
        "Yv": -0.26,
        "Lv": -0.09,
        "Lp": -8.4,
        "Lr": 2.2,
        "Nv": 0.026,
        "Np": -0.35,
        "Nr": -0.76,
        "Lxi": 28.9,
        "Nxi": 0.22,
        "Yzeta": 12.2,
        "Lzeta": 2.5,
        "Nzeta": -4.6,
    }
    text = NAVION.read_text().replace('lateral = "nelson_navion_lateral.toml"\n', "")
    text = text.replace("xi_sign = -1.0\n", "").replace("Ixz = 0.0", f"Ixz = {ixz}")
    text += "\n[lateral]\nprimed = true\n" + "".join(f"{k} = {v}\n" for k, v in primed.items())
    table = tmp_path / "inline.toml"
    table.write_text(text)
    spec = load_spec(table)
    assert spec.lateral_source == "[lateral]" and spec.Ixz == ixz
    assert spec.lateral["Lp"] != primed["Lp"]  # unprimed ≠ primed with Ixz ≠ 0
    ref = from_american_lateral(primed, V0=176.0, g=32.2, primed=True)
    assert_allclose(spec.lateral_model().A, ref.A, rtol=1e-12, atol=1e-15)
    assert_allclose(spec.lateral_model().B, ref.B, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize(
    ("where", "old", "new", "key", "reason"),
    [
        ("lateral", "V0 = 176.0", "V0 = 180.0", "derivatives.V0", "one flight condition"),
        ("lateral", "g = 32.2", "g = 32.174", "derivatives.g", "one flight condition"),
        ("lateral", "theta_e = 0.0", "theta_e = 2.0", "derivatives.theta_e", "deg differs"),
        ("lateral", 'axis = "lateral"', 'axis = "longitudinal"', "derivatives.axis", "lateral"),
        ("lateral", "Nr = -0.7605", "Nrr = -0.7605", "derivatives.Nrr", "did you mean"),
        (
            "lateral",
            "Ybeta = -45.72",
            "Ybeta = -45.72\nYv = -0.26",
            "derivatives.Ybeta",
            "not both",
        ),
        ("lateral", "g = 32.2", "g = 32.2\nIx = 1000.0", "derivatives.Ix", "jsbsim.Ixx"),
        ("main", "xi_sign = -1.0\n", "", "jsbsim.xi_sign", "rolls left"),
        (
            "main",
            "xi_sign = -1.0\n",
            "xi_sign = -1.0\nzeta_sign = -1.0\n",
            "jsbsim.zeta_sign",
            "nose right",
        ),
        ("main", "xi_sign = -1.0\n", "xi_sign = 2.0\n", "jsbsim.xi_sign", "1 or -1"),
        (
            "main",
            'lateral = "nelson_navion_lateral.toml"',
            'lateral = "nope.toml"',
            "jsbsim.lateral",
            "no such file",
        ),
    ],
)
def test_bad_lateral_tables_name_file_and_key(tmp_path, where, old, new, key, reason):
    main_text, lat_text = NAVION.read_text(), NAVION_LATERAL.read_text()
    if where == "lateral":
        assert old in lat_text
        lat_text = lat_text.replace(old, new, 1)
    else:
        assert old in main_text
        main_text = main_text.replace(old, new, 1)
    (tmp_path / "nelson_navion.toml").write_text(main_text)
    (tmp_path / "nelson_navion_lateral.toml").write_text(lat_text)
    with pytest.raises(ConfigError, match=reason) as err:
        load_spec(tmp_path / "nelson_navion.toml")
    assert err.value.key == key
    bad = "nelson_navion_lateral.toml" if where == "lateral" else "nelson_navion.toml"
    assert Path(err.value.file).name == bad


def test_cli_reports_the_lateral_axis(tmp_path, capsys):
    from linval.cli import main

    assert main(["jsbsim-model", str(NAVION), "--out", str(tmp_path / "nav"), "--json"]) == 0
    lat = json.loads(capsys.readouterr().out)["lateral"]
    assert lat["source"] == "nelson_navion_lateral.toml" and lat["xi_sign"] == -1.0
    assert lat["derivatives"]["Lxi"] == 28.916 and lat["derivatives"]["Nzeta"] == -4.597
    assert (
        main(
            [
                "jsbsim-model",
                str(TABLES / "cook_f104.toml"),
                "--out",
                str(tmp_path / "f104"),
                "--json",
            ]
        )
        == 0
    )
    assert json.loads(capsys.readouterr().out)["lateral"] is None


def test_a_lateral_table_alone_is_pointed_to_its_place():
    with pytest.raises(ConfigError, match="lateral = ") as err:
        load_spec(NAVION_LATERAL)
    assert err.value.key == "derivatives.axis"


def test_file_and_inline_lateral_tables_are_exclusive(tmp_path):
    (tmp_path / "nelson_navion_lateral.toml").write_text(NAVION_LATERAL.read_text())
    table = tmp_path / "t.toml"
    table.write_text(NAVION.read_text() + "\n[lateral]\nLp = -8.0\n")
    with pytest.raises(ConfigError, match="not both") as err:
        load_spec(table)
    assert err.value.key == "jsbsim.lateral"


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


@pytest.mark.jsbsim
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


@pytest.mark.jsbsim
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


@pytest.mark.jsbsim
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


@pytest.mark.jsbsim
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


@pytest.mark.jsbsim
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


@pytest.mark.jsbsim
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


@pytest.mark.jsbsim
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


@pytest.mark.jsbsim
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
