"""Lateral and 6-DoF linearisation of JSBSim trims (linval.nonlinear.lateral)
against independent references.

References: ``jsbsim.FGLinearization`` (another code, states Beta, P, R, Phi) for the
eigenvalues; gravity for the φ column; JSBSim's own moments and accelerations for the inertia
map; the longitudinal linearisation for the 6-DoF model's longitudinal block; the Coriolis
acceleration of the rotating Earth for the only large coupling term.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from linval.cli import main
from linval.condition import FlightCondition
from linval.errors import LinvalError
from linval.linear.solve import modes
from linval.nonlinear.lateral import (
    _control_column,
    inverse_inertia,
    linearize_axis,
    thrust_lateral_derivatives,
)
from linval.nonlinear.linearize import TrimSnapshot, fg_linearization, linearize, scratch_session
from linval.nonlinear.session import Session
from linval.nonlinear.trim import trim
from tests.helpers import ROOT

#: Ours against FGLinearization's [Beta, P, R, Phi] block (measured 1.5e-6 to 3.1e-6 relative
#: on these four jets; A4 5.1e-6; the two codes use different steps and the lateral tables
#: are not exactly linear over them: halving our steps moves the A4's roots by 2e-6).
FGL_RTOL = 1e-5
#: Halving or doubling the steps (measured: 2e-6 on the A4, ≤ 1e-6 on the airliners).
STEP_RTOL = 1e-5
EARTH_RATE = 7.292115e-5  # [rad/s]

JETS = {
    "737": FlightCondition("737", 30000, mach=0.78),
    "B747": FlightCondition("B747", 30000, mach=0.8),
    "787-8": FlightCondition("787-8", 30000, mach=0.8),
    "MD11": FlightCondition("MD11", 30000, mach=0.8),
}


def _fgl_lateral(session, op):
    fgl = fg_linearization(session, op.condition)
    names = list(fgl.x_names)
    idx = [names.index(n) for n in ("Beta", "P", "R", "Phi")]
    return fgl.A[np.ix_(idx, idx)]


@pytest.mark.parametrize("name", list(JETS))
def test_lateral_eigenvalues_equal_fglinearization(trimmed, name):
    s, op = trimmed(JETS[name])
    m = linearize_axis(s, op, "lateral")
    ours = np.sort_complex(np.linalg.eigvals(m.A))
    theirs = np.sort_complex(np.linalg.eigvals(_fgl_lateral(s, op)))
    np.testing.assert_allclose(ours, theirs, rtol=FGL_RTOL)
    names = [mo.name for mo in modes(m)]
    assert names == ["dutch roll", "roll", "spiral"]


@pytest.mark.parametrize("name", ["737", "B747"])
def test_phi_column_is_gravity_and_kinematic_rows(trimmed, name):
    """y_φ = g′ cos θe (apparent gravity at the equator), no rolling or yawing moment from
    bank; φ̇ = p + tan θe r, ψ̇ = r / cos θe."""
    s, op = trimmed(JETS[name])
    m = linearize_axis(s, op, "lateral", heading=True)
    work = scratch_session(s, op)
    radius = work.get("inertial/sea-level-radius_ft") + op.states["h"]
    g = work.get("accelerations/gravity-ft_sec2") - EARTH_RATE**2 * radius
    iphi = m.state_index("phi")
    np.testing.assert_allclose(m.A[0, iphi], g * math.cos(op.theta_e), rtol=1e-6)
    assert abs(m.A[1, iphi]) < 1e-8 and abs(m.A[2, iphi]) < 1e-8
    np.testing.assert_array_equal(m.A[3], [0, 1, math.tan(op.theta_e), 0, 0])
    np.testing.assert_array_equal(m.A[4], [0, 0, 1 / math.cos(op.theta_e), 0, 0])
    assert [mo.name for mo in modes(m)][-1] == "heading"


@pytest.mark.parametrize("name", ["737", "B747"])
def test_inertia_map_is_what_jsbsim_integrates(trimmed, name):
    """(ṗ, ṙ) JSBSim computes for the moments of an aileron and a rudder step equal
    J⁻¹ (L, N) with our reading of the inertia properties (the sign of I_xz matters: the
    other sign misses the 737's rudder ṗ by a third)."""
    s, op = trimmed(JETS[name])
    work = scratch_session(s, op)
    snap = TrimSnapshot(
        work,
        (
            "moments/l-total-lbsft",
            "moments/n-total-lbsft",
            "accelerations/pdot-rad_sec2",
            "accelerations/rdot-rad_sec2",
        ),
    )
    try:
        for which in ("xi", "zeta"):
            c = _control_column(work, snap, which, 1e-3)
            np.testing.assert_allclose(inverse_inertia(work) @ c[:2], c[2:], rtol=1e-9, atol=1e-12)
    finally:
        snap.restore()
    assert work.get("inertia/ixz-slugs_ft2") != 0  # the check exercises the cross term


def test_steps_halved_or_doubled(trimmed):
    s, op = trimmed(JETS["737"])
    ref = np.sort_complex(np.linalg.eigvals(linearize_axis(s, op, "lateral").A))
    for k in (0.5, 2.0):
        e = np.sort_complex(np.linalg.eigvals(linearize_axis(s, op, "lateral", step_scale=k).A))
        np.testing.assert_allclose(e, ref, rtol=STEP_RTOL)


def test_six_dof_model_blocks(trimmed):
    """The 6-DoF model's longitudinal block is the longitudinal model, its lateral block the
    lateral one, and the coupling blocks vanish at this symmetric trim except for the
    Coriolis acceleration of the rotating Earth, 2 Ω V0 in v̇ per radian of θ."""
    s, op = trimmed(JETS["737"])
    both = linearize_axis(s, op, "both")
    lon = linearize(s, op)
    lat = linearize_axis(s, op, "lateral")
    assert both.states == ("u", "w", "q", "theta", "v", "p", "r", "phi")
    assert both.inputs == ("eta", "tau", "xi", "zeta")
    np.testing.assert_allclose(both.A[:4, :4], lon.A, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(both.B[:4, :2], lon.B, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(both.A[4:, 4:], lat.A, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(both.B[4:, 2:], lat.B, rtol=1e-9, atol=1e-12)
    coriolis = 2 * EARTH_RATE * op.V0
    np.testing.assert_allclose(abs(both.A[4, 3]), coriolis, rtol=1e-3)
    off = np.abs(np.concatenate([both.A[:4, 4:].ravel(), both.A[4:, :4].ravel()]))
    off[np.argmax(off)] = 0.0  # the Coriolis term just checked
    # every other coupling is an Earth-rate term, smaller still (measured: 0.0039 1/s² in ẇ
    # per radian of φ, 3.4 % of 2 Ω V0, then 1.5e-4 and below)
    assert np.max(off) < 0.05 * coriolis
    assert np.max(np.abs(both.B[4:, :2])) < 1e-12 and np.max(np.abs(both.B[:4, 2:])) < 1e-9
    # symmetric engines: no thrust asymmetry
    t = thrust_lateral_derivatives(s, op)
    assert max(abs(v) for v in t.values()) < 1e-12


def test_thrust_asymmetry_of_one_engine(trimmed):
    """One engine of a twin carrying the whole perturbation yaws the aircraft away from it:
    n_τ = J⁻¹ (L, N) with N = −y f_x (its arm y, thrust along x)."""
    s, op = trimmed(JETS["737"])
    work = scratch_session(s, op)
    t = thrust_lateral_derivatives(work, op, weights=(1.0, 0.0))
    x, y, z = work.engine_arm_ft(0)
    eng = work.engines[0]
    fx = math.cos(eng.pitch_rad) * math.cos(eng.yaw_rad)
    assert y != 0
    assert np.sign(t["n_tau"]) == -np.sign(y)  # engine on the left (y < 0): nose right
    L = y * -math.sin(eng.pitch_rad) - z * math.cos(eng.pitch_rad) * math.sin(eng.yaw_rad)
    N = x * math.cos(eng.pitch_rad) * math.sin(eng.yaw_rad) - y * fx
    np.testing.assert_allclose([t["l_tau"], t["n_tau"]], inverse_inertia(work) @ [L, N], rtol=1e-12)


def test_errors(trimmed):
    s, op = trimmed(JETS["737"])
    with pytest.raises(LinvalError, match="axis"):
        linearize_axis(s, op, "sideways")


def test_cli_linearize_lateral_json(capsys):
    assert (
        main(
            [
                "linearize",
                "737",
                "--altitude",
                "30000",
                "--mach",
                "0.78",
                "--axis",
                "lateral",
                "--heading",
                "--json",
            ]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert out["axis"] == "lateral"
    assert out["states"] == ["v", "p", "r", "phi", "psi"]
    assert out["inputs"] == ["xi", "zeta"]
    assert np.array(out["A"]).shape == (5, 5) and np.array(out["B"]).shape == (5, 2)
    assert [m["name"] for m in out["modes"]] == ["dutch roll", "roll", "spiral", "heading"]
    assert out["units"]["xi"] == "rad" and out["units"]["v"] == "ft/s"


def test_cli_linearize_both_and_errors(capsys):
    assert (
        main(
            [
                "linearize",
                "737",
                "--altitude",
                "30000",
                "--mach",
                "0.78",
                "--axis",
                "both",
                "--json",
            ]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert out["states"] == ["u", "w", "q", "theta", "v", "p", "r", "phi"]
    assert [m["name"] for m in out["modes"]] == [
        "short period",
        "phugoid",
        "dutch roll",
        "roll",
        "spiral",
    ]
    assert main(["linearize", "737", "--altitude", "30000", "--mach", "0.78", "--heading"]) == 2
    assert "--heading" in capsys.readouterr().err


def test_docs_737_mode_lines(capsys):
    """docs/lateral.md quotes these lines of the text output."""
    assert (
        main(["linearize", "737", "--altitude", "30000", "--mach", "0.78", "--axis", "lateral"])
        == 0
    )
    out = capsys.readouterr().out
    doc = (ROOT / "docs" / "lateral.md").read_text(encoding="utf-8")
    for line in (
        "  dutch roll      -0.72928 ± 1.9894j           2.1188       0.3442    3.1584",
        "  roll            -1.2071                      1.2071       -         -",
        "  spiral          -0.059768                    0.059768     -         -",
    ):
        assert line in out.splitlines()
        assert line.strip() in doc


@pytest.mark.parametrize(
    "name, cond, rtol",
    [
        ("A320", FlightCondition("A320", 30000, mach=0.78), 1e-5),
        ("A4", FlightCondition("A4", 15000, mach=0.7), 1e-5),
    ],
)
def test_docs_other_jets_against_fglinearization(name, cond, rtol):
    """The A320 and A4 figures docs/lateral.md quotes (not in the four-jet set above)."""
    s = Session(name)
    op = trim(s, cond)
    m = linearize_axis(s, op, "lateral")
    ours = np.sort_complex(np.linalg.eigvals(m.A))
    theirs = np.sort_complex(np.linalg.eigvals(_fgl_lateral(s, op)))
    np.testing.assert_allclose(ours, theirs, rtol=rtol)
    if name == "A4":
        names = [mo.name for mo in modes(m)]
        assert names[0] == "roll" and names[-1] == "spiral" and len(names) == 4
        np.testing.assert_allclose(
            sorted(ours.real), [-8.4772, -3.6766, -2.1705, -0.42215], rtol=1e-4
        )


def test_six_dof_coriolis_figure_in_docs(trimmed):
    s, op = trimmed(JETS["737"])
    both = linearize_axis(s, op, "both")
    assert f"{abs(both.A[4, 3]):.4f}" == "0.1132"
