"""Validation cases end to end on real JSBSim aircraft
(linval.validation.validator): elevator and throttle, aileron and rudder.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from linval import axes
from linval.campaign.cases import run_case
from linval.cli import main
from linval.condition import FlightCondition
from linval.manoeuvres import Doublet, Manoeuvre
from linval.nonlinear.fly import CHANNELS, LATERAL_CHANNELS, fly
from linval.nonlinear.session import Session
from linval.nonlinear.trim import trim
from linval.validation.validator import manoeuvre_from_spec
from tests.helpers import ROOT

A4 = FlightCondition("A4", 15000.0, mach=0.7)
#: At 0.05° the nonlinear terms are ~0.1 % of the response; what remains is JSBSim's
#: integration error at dt = 1/240 s (~1.7 % in q, first order in dt): "a few per cent".
SMALL_AMPLITUDE_RTOL = 0.03


def _doublet(deg, duration=20.0):
    return manoeuvre_from_spec(
        {"input": "eta", "shape": "doublet", "amplitude": math.radians(deg)}, duration
    )


def test_small_doublet_agrees_to_a_few_percent(validator):
    r = validator.validate(A4, _doublet(0.05))
    for ch in ("q", "theta", "alpha", "az"):
        m = r.comparison.channel(ch).metrics
        assert m.peak_error <= SMALL_AMPLITUDE_RTOL * abs(m.peak_reference), ch
    assert r.passed
    # the recorded surface moved by exactly the requested radians
    assert np.max(np.abs(r.nonlinear["eta"])) == pytest.approx(math.radians(0.05), rel=1e-9)
    # the short period estimated from JSBSim's free response matches the linear eigenvalue
    sp = [m for m in r.comparison.modes if m.name == "short period"]
    assert sp and sp[0].wn_nonlinear == pytest.approx(sp[0].wn_linear, rel=0.02)


def test_even_part_is_quadratic_and_odd_part_is_linear(validator):
    """y(+a) + y(−a) holds only the nonlinearity: it must scale like a².

    Below ~0.5° of elevator the A4 stays between its aerodynamic tables' breakpoints, so the
    nonlinearity is analytic and the even part quadruples exactly when a doubles; integration
    error, being linear in a, cancels in the sum.
    """
    even = {}
    for a in (0.05, 0.1):
        rp, rm = validator.validate(A4, _doublet(a)), validator.validate(A4, _doublet(-a))
        even[a] = np.max(np.abs(rp.nonlinear["q"] + rm.nonlinear["q"])) / 2
        odd = (rp.nonlinear["q"] - rm.nonlinear["q"]) / 2
        mismatch = np.max(np.abs(odd - rp.linear["q"])) / np.max(np.abs(rp.linear["q"]))
        assert mismatch < SMALL_AMPLITUDE_RTOL
    assert math.log(even[0.1] / even[0.05], 2) == pytest.approx(2.0, abs=0.02)


def test_large_input_is_reported_out_of_envelope_not_a_crash():
    out = run_case(
        {
            "aircraft": "c172p",
            "condition": {"altitude_ft": 3000.0, "ktas": 100.0},
            "manoeuvre": {"input": "eta", "shape": "step", "amplitude": -0.35},
            "duration": 30.0,
        },
        {},
    )
    assert out.status == "out-of-envelope", out.error
    assert "at t = " in out.error
    assert out.histories is not None


def test_untrimmable_case_fails_with_reason():
    out = run_case(
        {
            "aircraft": "c172p",
            "condition": {"altitude_ft": 3000.0, "ktas": 300.0},
            "manoeuvre": {"input": "eta", "shape": "doublet", "amplitude": 0.001},
        },
        {},
    )
    assert out.status == "failed" and "trim" in out.error.lower()
    assert "udot" in out.error  # the residuals are named


def test_validate_json_contract(capsys):
    rc = main(
        [
            "validate",
            "A4",
            "--altitude",
            "15000",
            "--mach",
            "0.7",
            "--input",
            "elevator",
            "--shape",
            "doublet",
            "--amplitude",
            "0.1deg",
            "--json",
        ]
    )
    d = json.loads(capsys.readouterr().out)
    assert rc == 0 and d["pass"] is True
    assert set(d) >= {"case", "channels", "pass"}
    ch = {c["name"]: c for c in d["channels"]}
    assert set(ch["q"]) >= {"name", "unit", "peak_error", "rms_error", "fit_percent", "tic", "pass"}
    assert ch["q"]["unit"] == "rad/s" and ch["q"]["fit_percent"] > 95


def test_recording_every_second_step_samples_the_same_flight():
    """Decimated recording (the default, 120 Hz) reads the very same JSBSim trajectory."""
    from linval.nonlinear.fly import fly
    from linval.nonlinear.session import Session
    from linval.nonlinear.trim import trim

    s = Session("A4")
    op = trim(s, A4)
    man = _doublet(0.5, duration=4.0)
    full = fly(s, op, man)
    half = fly(s, op, man, record_dt=2 * s.dt)
    assert half.n == (full.n - 1) // 2 + 1
    for ch in ("u", "w", "q", "theta", "h", "eta", "tau"):
        np.testing.assert_array_equal(half[ch], full[ch][::2], err_msg=ch)


def test_linear_side_is_flown_at_the_integration_step(validator):
    """The linear model runs at dt and is sampled at the recording step: for a doublet whose
    edges lie on the recording grid it equals a simulation at the recording step."""
    from linval.linear.simulate import simulate

    r = validator.validate(A4, _doublet(0.1))
    cm = r.condition_model
    coarse = simulate(cm.model, r.linear.time, {"eta": r.nonlinear["eta"]})
    np.testing.assert_allclose(
        r.linear["q"], coarse["q"], rtol=0, atol=1e-9 * np.max(np.abs(coarse["q"]))
    )


# --------------------------------------------------------------------------------------------------
# Aileron and rudder inputs through the same validation pipeline as elevator and throttle.
#
# References: the surface deflection JSBSim reports (the input in radians), the longitudinal
# model (unchanged by adding the lateral block), and JSBSim's own responses (fit of the linear
# prediction to them; the Dutch roll estimated from the free response against the eigenvalue).
#: The issue's bar for 0.2° doublets (measured 97.6-99.8 % on the 737, B747, 787-8, MD11 and
#: A4; the lowest is the A4's yaw rate under a rudder doublet).
FIT_MIN = 95.0
COND = {
    "737": FlightCondition("737", 30000, mach=0.78),
    "B747": FlightCondition("B747", 30000, mach=0.8),
}


def test_fly_aileron_in_radians_and_lateral_channels_only_when_lateral():
    s = Session("737")
    op = trim(s, COND["737"])
    a = math.radians(0.2)
    r = fly(s, op, Manoeuvre({"xi": Doublet(a, 1.0, 1.0)}, 5.0), record_dt=2 * s.dt)
    assert r.names == CHANNELS + LATERAL_CHANNELS
    xi = r["xi"]
    on = (r.time > 1.05) & (r.time < 1.95)
    np.testing.assert_allclose(xi[on], a, rtol=1e-9)  # the surface moved by exactly 0.2°
    assert np.all(np.abs(r["psi"]) < 0.1)  # heading perturbation, not a 2π wrap
    # a longitudinal flight does not record (or pay for) the lateral channels
    lon = fly(s, op, Manoeuvre({"eta": Doublet(a, 1.0, 1.0)}, 2.0), record_dt=2 * s.dt)
    assert lon.names == CHANNELS
    base = fly(s, op, Manoeuvre({}, 2.0), record_dt=2 * s.dt, baseline=True, lateral=True)
    assert "beta" in base.names


@pytest.mark.parametrize("name", list(COND))
@pytest.mark.parametrize("inp", ["xi", "zeta"])
def test_lateral_doublets_fit(validator, name, inp):
    m = manoeuvre_from_spec({"input": inp, "shape": "doublet", "amplitude": math.radians(0.2)})
    r = validator.validate(COND[name], m)
    assert r.event is None
    fits = {ch.name: ch.metrics.fit_percent for ch in r.comparison.channels}
    assert set(fits) == set(axes.CHANNELS["lateral"])
    for ch in ("beta", "p", "r", "phi"):
        assert fits[ch] >= FIT_MIN, (ch, fits[ch])
    dr = [me for me in r.comparison.modes if me.name == "dutch roll"]
    assert len(dr) == 1 and dr[0].passed
    assert abs(dr[0].wn_nonlinear - dr[0].wn_linear) < 0.01 * dr[0].wn_linear
    assert r.passed


def test_lateral_block_leaves_the_longitudinal_model_unchanged(validator):
    """The condition model of a lateral case carries both axes; the longitudinal transfer
    functions are those of the longitudinal model (block-diagonal: no state feeds the other
    axis)."""
    lon = validator.prepare(COND["737"])
    both = validator.prepare(COND["737"], axis="lateral")
    assert both.model.inputs == ("eta", "epsilon", "xi", "zeta")
    for out in ("u", "q", "h"):
        for s in (0.1j, 1j, 3j):
            g1 = _freq(lon.model, out, "eta", s)
            g2 = _freq(both.model, out, "eta", s)
            assert g2 == pytest.approx(g1, rel=1e-10)
    names = [m.name for m in both.modes]
    for mode in ("short period", "phugoid", "dutch roll", "roll", "spiral", "heading"):
        assert mode in names


def _freq(model, out, inp, s):
    i, j = model.output_index(out), model.input_index(inp)
    n = model.A.shape[0]
    x = np.linalg.solve(s * np.eye(n) - model.A, model.B[:, j])
    return complex(model.C[i] @ x + model.D[i, j])


def test_cli_validate_rudder_json(capsys):
    code = main(
        [
            "validate",
            "737",
            "--altitude",
            "30000",
            "--mach",
            "0.78",
            "--input",
            "rudder",
            "--amplitude",
            "0.2deg",
            "--json",
        ]
    )
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["pass"] is True
    assert [c["name"] for c in out["channels"]] == list(axes.CHANNELS["lateral"])
    assert out["case"]["input"] == "zeta"


def test_docs_rudder_table(capsys):
    """docs/lateral.md quotes this table."""

    code = main(
        [
            "validate",
            "737",
            "--altitude",
            "30000",
            "--mach",
            "0.78",
            "--input",
            "rudder",
            "--amplitude",
            "0.2deg",
        ]
    )
    out = capsys.readouterr().out.splitlines()
    doc = (ROOT / "docs" / "lateral.md").read_text(encoding="utf-8")
    assert code == 0
    rows = [
        ln
        for ln in out
        if ln.split()[:1]
        and ln.split()[0] in ("beta", "p", "r", "phi", "psi", "ay", "mode", "test:")
    ]
    assert len(rows) == 9
    for ln in rows:
        assert ln in doc, ln


def test_even_part_of_a_lateral_doublet_grows_like_the_amplitude(validator):
    """The V-shaped CDbeta table: the even part of u grows ∝ a (ratio to the odd part
    constant), and what reaches p is ~1e-6 of p's odd part (docs/lateral.md)."""
    ratios = {}
    for a_deg in (0.05, 0.8):
        parts = {}
        for sgn in (1, -1):
            m = manoeuvre_from_spec(
                {"input": "xi", "shape": "doublet", "amplitude": sgn * math.radians(a_deg)}
            )
            parts[sgn] = validator.fly_pair(COND["737"], m)[0]
        for ch in ("u", "p"):
            even = 0.5 * (parts[1][ch] + parts[-1][ch])
            odd = 0.5 * (parts[1][ch] - parts[-1][ch])
            ratios[(ch, a_deg)] = np.max(np.abs(even)) / np.max(np.abs(odd))
    # even ∝ a: the even/odd ratio does not shrink with amplitude (it would by 16x for a²)
    assert ratios[("u", 0.8)] > 0.5 * ratios[("u", 0.05)]
    assert ratios[("p", 0.8)] < 1e-5 and ratios[("p", 0.05)] < 1e-5


def test_pytest_check_of_an_aileron_doublet():
    """The pytest plugin's entry point takes lateral inputs and channels like the others."""
    from linval.testing import check_case

    r = check_case(
        {
            "aircraft": "737",
            "altitude": 30000,
            "mach": 0.78,
            "input": "aileron",
            "amplitude": "0.2deg",
            "outputs": ["p", "phi"],
            "tolerance": "fit95",
        }
    )
    assert [c.name for c in r.comparison.channels] == ["p", "phi"]
    assert r.passed


def test_roll_and_spiral_estimated_from_the_free_response(validator):
    """After an aileron doublet the pencil's real poles give the roll subsidence and the
    spiral; both match the eigenvalues (reported, not judged)."""
    m = manoeuvre_from_spec({"input": "xi", "shape": "doublet", "amplitude": math.radians(0.2)})
    r = validator.validate(COND["737"], m)
    est = {me.name: me for me in r.comparison.modes}
    lin = {mo.name: mo for mo in validator.prepare(COND["737"], axis="lateral").modes}
    for name in ("roll", "spiral"):
        e = est[name]
        assert e.passed is None and e.zeta_nonlinear == 1.0
        assert e.wn_linear == pytest.approx(-lin[name].eigenvalues[0].real, rel=1e-12)
        assert e.wn_nonlinear == pytest.approx(e.wn_linear, rel=2e-3)
    assert f"{est['roll'].wn_nonlinear:.4f}" == "1.2071"  # docs/lateral.md
    assert f"{est['spiral'].wn_nonlinear:.4f}" == "0.0598"


def test_user_lateral_model_file(tmp_path, validator):
    """A user's lateral model file (here linval's own lateral block written as matrices) is
    validated through the same pipeline: the same predictions as linval's own model."""
    from linval.validation import model as ax

    s = validator.analysis_session("737")
    lat = ax.lateral_validation_model(s, validator._trim(s, COND["737"]))

    def rows(M):
        return "[" + ", ".join("[" + ", ".join(repr(float(x)) for x in r) + "]" for r in M) + "]"

    f = tmp_path / "lat.toml"
    f.write_text(
        "[model]\n"
        f"states = {list(lat.states)!r}\ninputs = {list(lat.inputs)!r}\n"
        f"outputs = {list(lat.outputs)!r}\n"
        f"A = {rows(lat.A)}\nB = {rows(lat.B)}\nC = {rows(lat.C)}\nD = {rows(lat.D)}\n".replace(
            "'", '"'
        ),
        encoding="utf-8",
    )
    m = manoeuvre_from_spec({"input": "zeta", "shape": "doublet", "amplitude": math.radians(0.2)})
    own = validator.validate(COND["737"], m)
    user = validator.validate(COND["737"], m, model=str(f))
    assert [c.name for c in user.comparison.channels] == list(axes.CHANNELS["lateral"])
    for a, b in zip(own.comparison.channels, user.comparison.channels, strict=True):
        assert b.metrics.fit_percent == pytest.approx(a.metrics.fit_percent, abs=1e-6)


def test_both_axes_in_one_manoeuvre(validator):
    """An elevator and an aileron doublet together: the channels and tests of both axes, one
    model carrying both blocks."""
    a = math.radians(0.2)
    m = Manoeuvre({"eta": Doublet(a, 1.0, 1.0), "xi": Doublet(a, 1.0, 1.0)}, 20.0)
    r = validator.validate(COND["737"], m)
    names = [c.name for c in r.comparison.channels]
    assert names == list(axes.CHANNELS["longitudinal"] + axes.CHANNELS["lateral"])
    fits = {c.name: c.metrics.fit_percent for c in r.comparison.channels}
    for ch in ("q", "theta", "p", "phi"):
        assert fits[ch] >= FIT_MIN, (ch, fits[ch])
    judged = {me.name: me.passed for me in r.comparison.modes}
    # part60 judges the Dutch roll (the rudder/aileron tests); 2.c.10 reports the short period
    assert judged["dutch roll"] is True and "short period" in judged
    assert (
        "short period" in r.comparison.tolerance.test
        and "roll response" in r.comparison.tolerance.test
    )


def test_rudder_beyond_its_travel_is_refused_before_flying(capsys):
    """The same input check as the elevator's: the travel left at the trim, one line, exit 2
    (the 737's rudder reaches ±0.35 rad = ±20.05°)."""
    code = main(
        [
            "validate",
            "737",
            "--altitude",
            "30000",
            "--mach",
            "0.78",
            "--input",
            "rudder",
            "--amplitude",
            "25deg",
        ]
    )
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1
    assert "exceeds the rudder's travel left above the trim (20.1 deg" in err


#: Earth-fixed WGS84 planet that does not rotate (JSBSim's default rotates at 7.292115e-5).
_STILL_PLANET = """    </mass_balance>
    <planet name="wgs84-still">
      <equatorial_radius unit="FT">20925646.32</equatorial_radius>
      <polar_radius unit="FT">20855486.5951</polar_radius>
      <rotation_rate unit="RAD/SEC">0</rotation_rate>
      <GM unit="FT3/SEC2">14076443110000000</GM>
      <J2>0.00108262982</J2>
    </planet>"""


def test_a_jets_even_lateral_part_is_the_earths_rotation(tmp_path, monkeypatch):
    """The 737's lateral channels have an even part (a few 1e-6 of the peak, growing like |a|:
    the sweep's even slope near 1) only because JSBSim's Earth rotates: the same 737 over a
    planet that does not rotate responds exactly oddly, to round-off (measured 1e-16)."""
    import jsbsim

    from linval.paths import add_aircraft_path

    monkeypatch.delenv("LINVAL_AIRCRAFT_PATH", raising=False)
    root = Path(jsbsim.get_default_root_dir())
    (tmp_path / "aircraft" / "b737still").mkdir(parents=True)
    for d in ("engine", "systems"):
        (tmp_path / d).symlink_to(root / d)
    xml = (root / "aircraft" / "737" / "737.xml").read_text()
    assert xml.count("    </mass_balance>") == 1 and "<planet" not in xml
    xml = xml.replace("    </mass_balance>", _STILL_PLANET).replace(
        '<fdm_config name="737"', '<fdm_config name="b737still"', 1
    )
    (tmp_path / "aircraft" / "b737still" / "b737still.xml").write_text(xml)
    add_aircraft_path([tmp_path])
    even = {}
    chans = ("beta", "p", "r", "phi")
    for ac in ("737", "b737still"):
        s = Session(ac)
        op = trim(s, FlightCondition(ac, 30000, mach=0.78))
        base = fly(s, op, Manoeuvre({}, 20.0), record_dt=2 * s.dt, baseline=True, lateral=True)
        for deg in (1.0, 2.0):
            runs = {
                a: fly(
                    s,
                    op,
                    Manoeuvre({"zeta": Doublet(math.radians(a), 1.0, 1.0)}, 20.0),
                    record_dt=2 * s.dt,
                )
                for a in (deg, -deg)
            }
            even[ac, deg] = [
                np.max(np.abs(runs[deg][ch] + runs[-deg][ch] - 2 * base[ch]))
                / 2
                / np.max(np.abs(runs[deg][ch] - base[ch]))
                for ch in chans
            ]
    # docs/lateral.md quotes these fractions of the peak (the same at 1° and 2°: ∝ |a|)
    np.testing.assert_allclose(even["737", 1.0], [3.8e-6, 4.9e-6, 3.8e-6, 2.0e-5], rtol=0.05)
    np.testing.assert_allclose(even["737", 2.0], [4.1e-6, 5.0e-6, 3.6e-6, 1.4e-5], rtol=0.05)
    assert max(even["b737still", 1.0] + even["b737still", 2.0]) < 1e-13, even
