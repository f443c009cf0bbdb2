"""The validation model against JSBSim (linval.validation.model): its output rows,
the propeller's coupling of the axes, and the aircraft tables no linear model can hold.
"""

from __future__ import annotations

import math
import shutil
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from linval.condition import FlightCondition
from linval.validation.validator import Validator, manoeuvre_from_spec
from tests.helpers.engine_bar import BAR_CHANNELS, even_parts, fits, fly_both_axes

CONDITIONS = {
    "A4": FlightCondition("A4", 15000.0, mach=0.7),
    "c172p": FlightCondition("c172p", 5000.0, ktas=100.0),
}
MANOEUVRES = {
    "elevator": {"input": "eta", "shape": "doublet", "amplitude": math.radians(0.05)},
    "throttle": {"input": "epsilon", "shape": "step", "amplitude": 0.002},
}
#: At these amplitudes second-order terms are ~0.1 % of each output; measured residuals are
#: 2e-5 … 3e-3 of the output's peak (c172p a_z under the doublet the largest).
ROW_RTOL = 0.006


def _states_from_jsbsim(model, nl):
    """The model's state trajectory as JSBSim flew it (τ from the recorded total thrust).

    With the propeller-speed engine (c172p) the thrust from the engine states is
    ``c_τ · x_e``; only the rpm carries thrust (``c_τ`` of the manifold pressure is 0, and it
    acts on no output), so rpm is recovered from the recorded thrust the same way and the
    manifold pressure, which no output row reads, is set to 0.
    """
    coupling = model.condition.get("atmosphere_coupling", {})
    x = {s: nl[s] for s in ("u", "w", "q", "theta", "h")}
    if "v" in model.states:  # the 6-DoF model of a turning propeller: v = V0 β to first order
        x.update({s: nl[s] for s in ("p", "r", "phi", "psi")}, v=model.condition["V0"] * nl["beta"])
    engine_thrust = nl["tau"] - sum(coupling.get(f"T_{s}", 0.0) * nl[s] for s in ("u", "w", "h"))
    if "tau" in model.states:
        x["tau"] = engine_thrust
    else:
        it = model.output_index("tau")
        c = {s: model.C[it, model.state_index(s)] for s in ("rpm", "map")}
        assert c["map"] == 0.0
        for out in LONGITUDINAL:  # the manifold pressure acts on no output but its own
            if out not in ("map", "tau"):
                assert model.C[model.output_index(out), model.state_index("map")] == 0.0
        x["rpm"] = engine_thrust / c["rpm"]
        x["map"] = np.zeros_like(engine_thrust)
    return (
        np.array([x[s] for s in model.states]),
        np.array([nl[i] if i in nl.names else np.zeros(nl.n) for i in model.inputs]),
    )


#: The output rows checked (the lateral ones of a 6-DoF model are its states but a_y).
LONGITUDINAL = ("u", "w", "alpha", "q", "theta", "h", "gamma", "az")


@pytest.mark.parametrize("aircraft", sorted(CONDITIONS))
@pytest.mark.parametrize("kind", sorted(MANOEUVRES))
def test_output_rows_hold_on_jsbsims_own_states(validator, aircraft, kind):
    cond = CONDITIONS[aircraft]
    model = validator.prepare(cond).model
    # the engine models chosen; the c172p's propeller torque couples the axes (6-DoF)
    extra = {"c172p": {"rpm", "map", "v", "p", "r", "phi", "psi"}}.get(aircraft, {"tau"})
    assert set(model.states) == {"u", "w", "q", "theta", "h"} | extra
    nl = fly_both_axes(validator, cond, MANOEUVRES[kind])
    x, u = _states_from_jsbsim(model, nl)
    for out in LONGITUDINAL:
        k = model.output_index(out)
        y = model.C[k] @ x + model.D[k] @ u
        ref = nl[out]
        assert np.max(np.abs(y - ref)) <= ROW_RTOL * np.max(np.abs(ref)), out


def test_az_needs_the_height_column_under_a_throttle_step(validator):
    """The test above can fail: without z_h the a_z row misses 40 % of a throttle step's a_z."""
    cond = CONDITIONS["A4"]
    model = validator.prepare(cond).model
    nl, _, _ = validator.fly_pair(cond, manoeuvre_from_spec(MANOEUVRES["throttle"]))
    x, u = _states_from_jsbsim(model, nl)
    k = model.output_index("az")
    c = model.C[k].copy()
    c[model.state_index("h")] = 0.0
    miss = np.max(np.abs(c @ x + model.D[k] @ u - nl["az"])) / np.max(np.abs(nl["az"]))
    assert miss > 0.2


def test_az_excludes_the_gravity_gradient(validator):
    """An accelerometer does not feel ∂g/∂h: a_z's height entry is z_h less cos θe ∂g/∂h."""
    cm = validator.prepare(CONDITIONS["A4"])
    model, op = cm.model, cm.op
    coupling = model.condition["atmosphere_coupling"]
    # the gravity gradient of a spherical Earth, −2 g / R, to a few per cent (JSBSim: WGS84)
    assert coupling["g_h"] == pytest.approx(-2 * 32.17 / 20.9e6, rel=0.05)
    k, ih = model.output_index("az"), model.state_index("h")
    assert model.C[k, ih] == pytest.approx(
        coupling["z_h"] - math.cos(op.theta_e) * coupling["g_h"], rel=1e-12
    )


@pytest.mark.slow
@pytest.mark.parametrize(
    "aircraft, altitude, mach",
    [("A4", 15000.0, 0.7), ("787-8", 35000.0, 0.8), ("MD11", 30000.0, 0.8)],
)
def test_az_fit_on_a_small_throttle_step(aircraft, altitude, mach):
    """A 0.2 % throttle step: a_z fits ≥ 95 % (it fitted −23 % on the 787-8 and 74 % on the
    MD11 while the row lacked z_h); u, θ and h ≥ 90 % (the MD11's u is 91 %)."""
    v = Validator()
    r = v.validate(
        FlightCondition(aircraft, altitude, mach=mach), manoeuvre_from_spec(MANOEUVRES["throttle"])
    )
    assert r.comparison.channel("az").metrics.fit_percent >= 95.0
    for ch in ("u", "theta", "h"):
        assert r.comparison.channel(ch).metrics.fit_percent >= 90.0, ch


# --------------------------------------------------------------------------------------------------
# Why the c172p and J3Cub miss a 92 % fit of u and h at a 0.05° doublet: their aircraft data
# are not smooth at these trims, which no linear model can hold (docs/linearize.md, "Fit and
# the aircraft's tables").
#
# * Drag grows with ``|β|`` on both (c172p ``CDbeta = 0.17 |β|``; J3Cub ``Drag_beta``, a table
#   V-shaped at β = 0). A longitudinal input moves β through the propeller's coupling, and
#   ±a then add the same drag: an even part of the response *first* order in a.
# * The c172p's ``CDwbh`` table has an α breakpoint (0.0175 rad) 0.014 ft/s of w above its
#   100 KTAS trim: ``x_w`` is 0.098 on one side, 0.057 on the other.
#
# Copies of the aircraft with those two kinks removed (``CDbeta = 0``; ``Drag_beta`` zero to
# ±0.26 rad) and a trim between two ``CDwbh`` breakpoints (c172p 95 KTAS) meet the fit bar with
# linval's model unchanged, and their even part is second order again.
DOUBLET = {"input": "eta", "shape": "doublet", "amplitude": math.radians(0.05)}
STEP = {"input": "epsilon", "shape": "step", "amplitude": 0.005}
#: The issue's fit bar [%].
FIT_BAR = 92.0
#: c172p CDwbh rows (flaps 0) about the 100 KTAS trim: α [rad], CD.
CDWBH = ((0.0, 0.0052), (0.0175, 0.0099), (0.0349, 0.0162))

_EDITS = {
    "c172p": ("<value>0.1700</value>", "<value>0.0</value>", "aero/coefficient/CDbeta"),
    "J3Cub": (
        """              -0.26    0.0500
               0.00    0.0000
               0.26    0.0500""",
        """              -0.26    0.0000
               0.00    0.0000
               0.26    0.0000""",
        "aero/force/Drag_beta",
    ),
}


@pytest.fixture(scope="module")
def smooth_dir(tmp_path_factory):
    """An aircraft directory with the c172p and J3Cub of JSBSim, their drag smooth in β."""
    import jsbsim

    root = tmp_path_factory.mktemp("smooth")
    for ac, (old, new, where) in _EDITS.items():
        shutil.copytree(f"{jsbsim.get_default_root_dir()}/aircraft/{ac}", root / ac)
        xml = root / ac / f"{ac}.xml"
        text = xml.read_text()
        i = text.index(where)
        j = text.index(old, i)
        xml.write_text(text[:j] + new + text[j + len(old) :])
    return root


@pytest.fixture
def smooth(smooth_dir, monkeypatch):
    monkeypatch.setenv("LINVAL_AIRCRAFT_PATH", str(smooth_dir))


def test_c172p_x_w_kink_is_the_drag_tables_alpha_breakpoint():
    """The w at which x_w changes is where aero α reaches CDwbh's 0.0175 rad row (0.0137 ft/s
    above the trim), and the change, 0.098 → 0.051, is the table's change of slope
    ``−q̄ S ΔC_Dα cos αe / (m V0)`` (ΔC_Dα = 0.362 − 0.269 per rad)."""
    from linval.nonlinear.linearize import TrimSnapshot, scratch_session
    from linval.nonlinear.session import Session
    from linval.nonlinear.trim import trim

    s = Session("c172p")
    op = trim(s, FlightCondition("c172p", 5000, ktas=100))
    w = scratch_session(s, op)
    ua, wa = op.states["u_aero"], op.states["w_aero"]
    w_bp = ua * math.tan(CDWBH[1][0]) - wa  # w offset of the breakpoint [ft/s]
    assert 0.012 < w_bp < 0.016
    snap = TrimSnapshot(w)
    u0 = snap.evaluate()[0]

    def udot(dw):
        return snap.evaluate({"ic/w-fps": dw})[0]

    below = (u0 - udot(-0.01)) / 0.01
    # linear up to the breakpoint (the secant just below it is the slope below, to the
    # curvature of 0.4 %), bent within ±0.0005 ft/s of it, then the other slope
    secant = [(udot(d) - u0) / d for d in (w_bp - 0.0005, w_bp + 0.0005)]
    np.testing.assert_allclose(secant[0], below, rtol=5e-3)
    assert secant[1] < 0.99 * secant[0]
    above = (udot(w_bp + 0.011) - udot(w_bp + 0.001)) / 0.01
    (a0, c0), (a1, c1), (a2, c2) = CDWBH
    dcd = (c2 - c1) / (a2 - a1) - (c1 - c0) / (a1 - a0)
    qs = w.get("aero/qbar-psf") * w.get("metrics/Sw-sqft")
    expect = -qs * dcd * math.cos(op.alpha_e) / (op.mass_slug * op.V0)
    np.testing.assert_allclose(above - below, expect, rtol=0.03)  # −0.0473 vs −0.0481
    np.testing.assert_allclose([below, above, w_bp], [0.098, 0.051, 0.0137], atol=6e-4)
    snap.restore()


@pytest.mark.slow
def test_even_part_is_first_order_with_the_beta_kink_and_second_order_without(
    smooth_dir, monkeypatch
):
    """c172p 95 KTAS (α 0.0258 rad, between CDwbh rows): the even part of u is ~8 % of the
    peak at 0.02° and at 0.1° (first order: a kink at the trim); without the |β| drag it is
    ~0.1 % at 0.02° and grows in proportion to the amplitude (second order)."""
    cond = FlightCondition("c172p", 5000, ktas=95)
    stock = [even_parts(cond, {**DOUBLET, "amplitude": math.radians(a)}) for a in (0.02, 0.1)]
    np.testing.assert_allclose([stock[0]["u"], stock[1]["u"]], [7.9, 7.7], atol=0.1)
    monkeypatch.setenv("LINVAL_AIRCRAFT_PATH", str(smooth_dir))
    smooth = [even_parts(cond, {**DOUBLET, "amplitude": math.radians(a)}) for a in (0.02, 0.1)]
    np.testing.assert_allclose([smooth[0]["u"], smooth[1]["u"]], [0.10, 0.48], atol=0.01)
    for c in ("u", "h"):
        np.testing.assert_allclose(smooth[1][c] / smooth[0][c], 5.0, rtol=0.15)


@pytest.mark.slow
@pytest.mark.parametrize(
    "cond",
    [FlightCondition("c172p", 5000, ktas=95), FlightCondition("J3Cub", 3000, ktas=65)],
    ids=["c172p-95", "J3Cub"],
)
def test_fit_bar_is_met_where_the_tables_are_smooth(cond, smooth):
    """u, h, θ fit ≥ 92 % at a 0.05° doublet and a 0.5 % throttle step (docs/linearize.md)."""
    expect = {
        "c172p": ((99.8, 99.7, 99.5), (95.6, 99.0, 98.6)),
        "J3Cub": ((99.9, 99.8, 99.6), (96.3, 99.4, 99.2)),
    }[cond.aircraft]
    for spec, want in zip((DOUBLET, STEP), expect, strict=True):
        f = fits(cond, spec)
        assert min(f.values()) >= FIT_BAR, (spec["input"], f)
        np.testing.assert_allclose([f[c] for c in BAR_CHANNELS], want, atol=0.15)


#: docs/linearize.md's table on the stock aircraft: u, h, θ fit [%] and the even part of u, h
#: [% of peak].
STOCK = {
    "c172p 100 doublet": (
        FlightCondition("c172p", 5000, ktas=100),
        DOUBLET,
        (77.7, 65.1, 91.6),
        (16.7, 28.6),
    ),
    "c172p 100 throttle": (
        FlightCondition("c172p", 5000, ktas=100),
        STEP,
        (95.5, 96.7, 93.8),
        (2.2, 2.5),
    ),
    "c172p 95 doublet": (
        FlightCondition("c172p", 5000, ktas=95),
        DOUBLET,
        (90.6, 84.3, 96.0),
        (7.9, 14.6),
    ),
    "J3Cub doublet": (
        FlightCondition("J3Cub", 3000, ktas=65),
        DOUBLET,
        (91.0, 82.4, 95.2),
        (8.0, 14.2),
    ),
    "J3Cub throttle": (
        FlightCondition("J3Cub", 3000, ktas=65),
        STEP,
        (80.3, 88.8, 81.6),
        (8.0, 7.5),
    ),
}


@pytest.mark.slow
@pytest.mark.parametrize("row", sorted(STOCK))
def test_fit_bar_is_missed_on_the_stock_aircraft(row):
    """The same model, JSBSim's own data: the fits that miss 92 % and the even parts that
    cost them."""
    cond, spec, fit, even = STOCK[row]
    f, e = fits(cond, spec), even_parts(cond, spec)
    np.testing.assert_allclose([f[c] for c in BAR_CHANNELS], fit, atol=0.15)
    np.testing.assert_allclose([e["u"], e["h"]], even, atol=0.15)
    # the c172p's throttle step at 100 KTAS is the one stock case that meets the bar
    assert (min(f.values()) >= FIT_BAR) == (row == "c172p 100 throttle")


@pytest.mark.slow
def test_c172p_with_only_the_beta_kink_removed_still_misses_at_100_ktas(smooth):
    """The CDwbh row next to the 100 KTAS trim alone keeps u at 89 % and h at 84 %."""
    f = fits(FlightCondition("c172p", 5000, ktas=100), DOUBLET)
    np.testing.assert_allclose([f["u"], f["h"]], [89.0, 84.0], atol=0.5)


# --------------------------------------------------------------------------------------------------
# The propeller's torque couples the axes: linval's 6-DoF model with the propeller-speed
# engine (docs/linearize.md, "The propeller's torque couples the axes").
#
# JSBSim's FGPropeller puts the torque reaction ``−sense·P/Ω`` on the body x axis, a gyroscopic
# moment ``(p, q, r) × I_p Ω`` and the P-factor's shift of the thrust line on the airframe. The
# engine's lateral rows (``PropellerSpeedFit.K6``) come from the same frozen-airframe regression
# as its longitudinal ones; the gyroscopic and P-factor terms at fixed propeller speed are in the
# 6-DoF airframe derivatives. These tests check the lateral rows against the torque balance the
# rpm row measures, the modes against the separate longitudinal and lateral coupled, and that
# aircraft without a turning propeller keep the longitudinal model.
C172 = FlightCondition("c172p", 5000, ktas=100)
J3 = FlightCondition("J3Cub", 3000, ktas=65)


@pytest.fixture(scope="module")
def coupled():
    """Per aircraft: the coupled condition model, and the longitudinal-only and lateral-only
    condition models linval would use without the coupling."""
    from linval.nonlinear.engine import model as engine
    from linval.validation.validator import Validator

    out = {}
    for cond in (C172, J3):
        v = Validator()
        coupled = v.prepare(cond)
        keep = engine.torque_couples_axes
        engine.torque_couples_axes = lambda session, eng: False
        try:
            w = Validator()
            lon, lat = w.prepare(cond), w.prepare(cond, axis="lateral")
        finally:
            engine.torque_couples_axes = keep
        out[cond.aircraft] = (v, coupled, lon, lat)
    return out


def _propeller_ixx(session) -> float:
    from pathlib import Path

    from linval.nonlinear.catalogue import find_file, search_dirs

    eng = session.engines[0]
    path = find_file(
        eng.thruster,
        search_dirs(Path(session.info.path), session.info.based_on, "Engines", "engine"),
    )
    return float(ET.parse(path).getroot().findtext("ixx"))


@pytest.mark.parametrize("ac", ["c172p", "J3Cub"])
def test_manifold_pressure_rolls_the_aeroplane_by_the_torque_balance(coupled, ac):
    """Two rows regressed separately agree with FGPropeller's physics: the rpm row gives
    ∂P/∂map through ``I_p Ω̇ = (P − P_req)/Ω``, and the torque reaction ``L = −sense·P/Ω``
    then predicts the ṗ, ṙ columns of map through the inverse inertia (pure rolling moment:
    ṙ/ṗ is J⁻¹'s ratio)."""
    from linval.nonlinear.lateral import inverse_inertia
    from linval.nonlinear.trim import trim

    v, cm, _, _ = coupled[ac]
    p = cm.engine.propeller
    s = v.analysis_session(ac)
    trim(s, {"c172p": C172, "J3Cub": J3}[ac])  # the inertia of the trimmed mass
    sense = s.get("propulsion/engine[0]/propeller-sense")
    ip = _propeller_ixx(s)
    dP_over_omega = p.A[0, 1] * 2 * math.pi / 60 * ip  # [lbf·ft per inHg]
    pdot, rdot = inverse_inertia(s) @ np.array([-sense * dP_over_omega, 0.0])
    K = p.K6
    np.testing.assert_allclose([K[3, 1], K[5, 1]], [pdot, rdot], rtol=2e-3)
    assert K[3, 1] == pytest.approx({"c172p": -0.0140, "J3Cub": -0.0132}[ac], abs=1e-4)
    assert K[3, 1] < 0  # more power, more reaction: rolls left for a right-hand propeller


@pytest.mark.parametrize("ac", ["c172p", "J3Cub"])
def test_coupled_model_has_the_book_modes_of_both_axes(coupled, ac):
    """Short period, phugoid, Dutch roll and roll of the coupled model are those of the
    separate models within 0.4 % (measured ≤ 0.33 %). The slow lateral roots feel the Earth's
    rotation, which the 6-DoF model's ψ column carries: the c172p's spiral (−0.0190 alone)
    is −0.0196 and its heading root +4e-5 1/s (hours); the J3Cub's spiral (−0.0012 alone) and
    heading root couple into a pair −0.00055 ± 0.00144j (period 70 min)."""
    _, cm, lon, lat = coupled[ac]
    got = {m.name: m for m in cm.modes}
    assert {"short period", "phugoid", "dutch roll", "roll", "engine", "height"} <= set(got)
    ref = {**{m.name: m for m in lat.modes}, **{m.name: m for m in lon.modes}}
    for name in ("short period", "phugoid", "dutch roll", "roll"):
        a, b = complex(got[name].eigenvalues[0]), complex(ref[name].eigenvalues[0])
        assert abs(a - b) <= 4e-3 * abs(b), (name, a, b)
    alone = complex(ref["spiral"].eigenvalues[0]).real
    if ac == "c172p":
        np.testing.assert_allclose(
            [complex(got["spiral"].eigenvalues[0]).real, alone], [-0.0196, -0.0190], atol=5e-5
        )
        assert abs(complex(got["heading"].eigenvalues[0])) < 1e-4
        docs = {"phugoid": -0.0250 + 0.2506j, "dutch roll": -0.423 + 2.242j, "roll": -6.25}
        for name, want in docs.items():  # docs/linearize.md
            z = max(got[name].eigenvalues, key=lambda z: complex(z).imag)
            assert abs(complex(z) - want) < 6e-4 * max(1.0, abs(want)), name
    else:
        assert "spiral" not in got and "heading" not in got
        pair = complex(max(got["oscillatory (phi)"].eigenvalues, key=lambda z: complex(z).imag))
        np.testing.assert_allclose(
            [pair.real, pair.imag, alone], [-0.00055, 0.00144, -0.00118], atol=3e-5
        )
    assert all(complex(z).real < 1e-4 for m in cm.modes for z in m.eigenvalues)


def test_kinematics_at_the_trims_bank_and_the_heading_column(coupled):
    """The c172p's full trim banks it 0.043°: θ̇ = cos φe q − sin φe r, which an aileron
    doublet in JSBSim confirms (θ̇ regressed on q and r: r's coefficient within 3 % of
    −sin φe); and ψ moves the Coriolis acceleration, ẇ by about −2 Ω V0 per radian at the
    equator heading north (measured 1.3 % below it)."""
    from tests.helpers.engine_bar import fly_both_axes

    v, cm, _, _ = coupled["c172p"]
    m, phi_e = cm.model, cm.op.states["phi"]
    assert m.A[m.state_index("theta"), m.state_index("r")] == pytest.approx(-math.sin(phi_e))
    np.testing.assert_allclose(
        m.A[m.state_index("w"), m.state_index("psi")], -2 * 7.292115e-5 * cm.op.V0, rtol=0.02
    )
    odd = [
        fly_both_axes(
            v, C172, {"input": "xi", "shape": "doublet", "amplitude": sign * math.radians(0.2)}
        )
        for sign in (1, -1)
    ]
    part = {c: (odd[0][c] - odd[1][c]) / 2 for c in ("theta", "q", "r")}
    k = slice(10, 1200)
    rate = np.gradient(part["theta"], odd[0].time)[k]
    coef = np.linalg.lstsq(np.column_stack([part["q"][k], part["r"][k]]), rate, rcond=None)[0]
    assert coef[0] == pytest.approx(math.cos(phi_e), rel=1e-3)
    assert coef[1] == pytest.approx(-math.sin(phi_e), rel=0.03)


def test_gyroscopic_terms_are_in_the_airframe_derivatives(coupled):
    """At fixed propeller speed the gyroscopic moment ``(p, q, r) × (I_p Ω, 0, 0)`` gives
    ``M = r H``, ``N = −q H``: q̇ per r is ``H/I_yy`` to 1 % (c172p 0.272 against 0.274 1/s)
    and ṙ per q is the gyroscopic −0.150 plus 0.016 of the other terms (−0.134)."""
    from linval.nonlinear.lateral import inverse_inertia
    from linval.nonlinear.trim import trim

    v, cm, _, _ = coupled["c172p"]
    s = v.analysis_session("c172p")
    trim(s, C172)
    H = _propeller_ixx(s) * s.get("propulsion/engine[0]/propeller-rpm") * 2 * math.pi / 60
    A, m = cm.model.A, cm.model
    q, r = m.state_index("q"), m.state_index("r")
    np.testing.assert_allclose(A[q, r], H / s.get("inertia/iyy-slugs_ft2"), rtol=0.01)
    gyro_r = (inverse_inertia(s) @ np.array([0.0, -H]))[1]
    assert abs(A[r, q] - gyro_r) < 0.02
    np.testing.assert_allclose(
        [H / s.get("inertia/iyy-slugs_ft2"), gyro_r], [0.274, -0.150], atol=1e-3
    )
    np.testing.assert_allclose([A[q, r], A[r, q]], [0.272, -0.134], atol=1e-3)


def test_lateral_validation_of_a_propeller_aircraft_uses_the_same_model(coupled):
    v, cm, _, _ = coupled["c172p"]
    assert v.prepare(C172, axis="lateral") is cm
    assert "torque couples the axes" in cm.model.name
    assert cm.summary()["axes_coupled"] is True


def test_jets_keep_the_longitudinal_model_and_uncoupled_axes():
    """No propeller: nothing couples at a symmetric trim, the longitudinal validation model
    has no lateral states and the lateral one is block-diagonal (exact zeros)."""
    from linval.nonlinear.engine import model as engine
    from linval.validation.validator import Validator

    cond = FlightCondition("A4", 15000, mach=0.7)
    v = Validator()
    cm = v.prepare(cond)
    assert not engine.torque_couples_axes(v.session("A4"), cm.engine)
    assert "p" not in cm.model.states and cm.summary()["axes_coupled"] is False
    both = v.prepare(cond, axis="lateral").model
    lon = [both.state_index(s) for s in cm.model.states]
    lat = [i for i in range(len(both.states)) if i not in lon]
    assert not np.any(both.A[np.ix_(lon, lat)]) and not np.any(both.A[np.ix_(lat, lon)])


def test_without_a_6dof_model_the_longitudinal_one_is_used_and_said(monkeypatch):
    """A turning propeller on an aircraft whose 6-DoF model cannot be built (no aileron or
    rudder linval can move): validation goes on with the longitudinal model, and says that
    the torque coupling is left out (before: the case failed with the surface's error)."""
    from linval.errors import LinvalError
    from linval.nonlinear import lateral
    from linval.report.text import describe
    from linval.validation.validator import Validator, manoeuvre_from_spec

    def no_surfaces(*args, **kw):
        raise LinvalError("c172p: aileron: the surface does not move when commanded")

    monkeypatch.setattr(lateral, "linearize_axis", no_surfaces)
    r = Validator().validate(
        C172, manoeuvre_from_spec({"input": "throttle", "shape": "step", "amplitude": 0.005}, 30.0)
    )
    assert "p" not in r.condition_model.model.states
    note = r.condition_model.model.condition["axes_note"]
    assert "longitudinal model is used" in note and "does not move" in note
    assert "WARNING: the propeller's torque couples the axes" in describe(r)
    assert r.comparison.channel("u").metrics.fit_percent > 50  # a real comparison, not empty


# --------------------------------------------------------------------------------------------------
# The MD11 at M0.8 / 30000 ft sits on two breakpoints of its engines' thrust tables (CF6-80C2:
# IdleThrust and MilThrust by Mach 0.0, 0.2, … and density altitude …, 30000, 40000 ft), where
# no tangent exists. The unforced flight drifts to M < 0.8 and above 30000 ft (rotating Earth),
# and a small throttle step's flight follows it: the flights feel the slopes of that side,
# +26.5 lbf/(ft/s) in u, not the central difference's +2.9 (docs/validation.md).
MD11 = FlightCondition("MD11", 30000.0, mach=0.8)
#: CF6-80C2.xml, the rows Mach 0.6, 0.8, 1.0 at 30000 ft density altitude, and the engine's
#: MilThrust [lbf].
CF6_IDLE = {0.6: 0.0276, 0.8: 0.0474, 1.0: 0.0}
CF6_MIL = {0.6: 0.378, 0.8: 0.417, 1.0: 0.475}
CF6_MILTHRUST = 60200.0


def _fit(y, yhat):
    """linval.judge.metrics' fit %, written out: 100 (1 − ‖ŷ − y‖ / ‖y − mean y‖)."""
    return 100.0 * (1.0 - np.linalg.norm(yhat - y) / np.linalg.norm(y - np.mean(y)))


@pytest.fixture(scope="module")
def md11_model():
    v = Validator()
    return v, v.prepare(MD11)


def test_md11_thrust_slopes_either_side_of_the_trim_are_the_tables(md11_model):
    """JSBSim's total thrust at fixed spool, the trim moved ±0.05 ft/s in u (the trimmed state
    written as initial conditions, run_ic: no integration), against the slopes FGTurbine's
    formula ``T = F (I + (1 − I) M n²)`` gives from the table rows either side of Mach 0.8; and
    the model's thrust row carries the low-Mach one, where the baseline sits — not the central
    difference (2.9)."""
    from linval.nonlinear.linearize import TrimSnapshot
    from linval.nonlinear.session import Session
    from linval.nonlinear.trim import trim

    s = Session("MD11")
    op = trim(s, MD11)
    assert s.get("velocities/mach") == pytest.approx(0.8, abs=1e-12)
    n = s.n_engines
    thrust = [s.node(f"propulsion/engine[{i}]/thrust-lbs") for i in range(n)]
    snap = TrimSnapshot(s)

    def total_at(du):
        snap.evaluate({"ic/u-fps": du})
        return sum(t.get_double_value() for t in thrust)

    t0, du = total_at(0.0), 0.05
    forward, backward = (total_at(du) - t0) / du, (t0 - total_at(-du)) / du
    snap.restore()
    # the formula: n² from the trim thrust, the slopes from the table rows, Mach per ft/s of u
    idle, mil = CF6_IDLE[0.8], CF6_MIL[0.8]
    n2 = (t0 / n / CF6_MILTHRUST - idle) / ((1 - idle) * mil)
    per_u = math.cos(op.alpha_e) / s.get("atmosphere/a-fps")

    def slope(m_from, m_to):
        d_idle = (CF6_IDLE[m_to] - CF6_IDLE[m_from]) / (m_to - m_from)
        d_mil = (CF6_MIL[m_to] - CF6_MIL[m_from]) / (m_to - m_from)
        return n * CF6_MILTHRUST * (d_idle * (1 - mil * n2) + d_mil * (1 - idle) * n2) * per_u

    assert forward == pytest.approx(slope(0.8, 1.0), rel=2e-3)  # −20.7 lbf/(ft/s)
    assert backward == pytest.approx(slope(0.6, 0.8), rel=2e-3)  # +26.5 lbf/(ft/s)
    _v, cm = md11_model
    model = cm.model
    from linval.validation.drift import drift_breakpoints

    # the linearisation's breakpoint records: u, w (Mach) and h (Mach, density altitude)
    assert set(drift_breakpoints(model.condition["breakpoints"])) == {"u", "w", "h"}
    assert model.condition["drift_side"]["u"] < 0  # the baseline slows down: below Mach 0.8
    c_u = model.C[model.output_index("tau"), model.state_index("u")]
    assert c_u == pytest.approx(backward, rel=2e-3)
    assert model.condition["atmosphere_coupling"]["T_u"] == pytest.approx(
        (forward + backward) / 2, rel=2e-3
    )
    # and the u̇ row carries the same side: x_u differs from the central one by the thrust's
    # slope difference over the mass
    iu = model.state_index("u")
    x_u_central = cm.airframe.A[cm.airframe.state_index("u"), cm.airframe.state_index("u")]
    assert model.A[iu, iu] - x_u_central == pytest.approx(
        (backward - (forward + backward) / 2) / op.mass_slug, rel=0.02
    )


def test_md11_small_throttle_step_fits_over_the_whole_flight(md11_model):
    """The 0.1 % throttle step's 60 s flight: u, θ and h fit ≥ 95 % over the whole flight
    (89 %, 97 %, 98 % with the central differences; 99.3 %, 99.7 %, 99.7 % measured)."""
    v, _cm = md11_model
    spec = {"input": "epsilon", "shape": "step", "amplitude": 0.001, "start": 1.0}
    nl, lin, _ = v.fly_pair(MD11, manoeuvre_from_spec(spec, 60.0))
    assert nl.time[-1] == pytest.approx(60.0)
    for ch in ("u", "theta", "h"):
        assert _fit(nl[ch], lin[ch]) >= 95.0, ch


def test_a_smooth_trim_has_no_breakpoint_and_keeps_the_central_columns(validator):
    """The A4 at M0.7 / 15000 ft: nothing breaks, so no drift is flown and the model is the
    one of the central differences (the τ row's u term is ``T_u``)."""
    model = validator.prepare(CONDITIONS["A4"]).model
    assert model.condition["breakpoints"] == [] and model.condition.get("drift_side") is None
    c_u = model.C[model.output_index("tau"), model.state_index("u")]
    assert c_u == model.condition["atmosphere_coupling"]["T_u"]


def test_md11_says_where_its_columns_were_taken(capsys):
    """validate's text and --json say that the model's u, w, h columns are the drift side's."""
    import json

    from linval.cli import main

    args = ["validate", "MD11", "--altitude", "30000", "--mach", "0.8", "--input", "throttle",
            "--shape", "step", "--amplitude", "0.001"]  # fmt: skip
    main(args)
    out = capsys.readouterr().out
    assert "columns are taken on the side the unforced flight drifts to, at u -0." in out
    main([*args, "--json"])
    d = json.loads(capsys.readouterr().out)
    assert d["drift_side"]["u"] < 0 and d["breakpoints"]
