"""Why the c172p and J3Cub miss a 92 % fit of u and h at a 0.05° doublet: their aircraft data
are not smooth at these trims, which no linear model can hold (docs/linearize.md, "Fit and
the aircraft's tables").

* Drag grows with ``|β|`` on both (c172p ``CDbeta = 0.17 |β|``; J3Cub ``Drag_beta``, a table
  V-shaped at β = 0). A longitudinal input moves β through the propeller's coupling, and
  ±a then add the same drag: an even part of the response *first* order in a.
* The c172p's ``CDwbh`` table has an α breakpoint (0.0175 rad) 0.014 ft/s of w above its
  100 KTAS trim: ``x_w`` is 0.098 on one side, 0.057 on the other.

Copies of the aircraft with those two kinks removed (``CDbeta = 0``; ``Drag_beta`` zero to
±0.26 rad) and a trim between two ``CDwbh`` breakpoints (c172p 95 KTAS) meet the fit bar with
linval's model unchanged, and their even part is second order again.
"""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
from engine_bar import BAR_CHANNELS, even_parts, fits

from linval.condition import FlightCondition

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


@pytest.mark.jsbsim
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


@pytest.mark.jsbsim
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


@pytest.mark.jsbsim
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


@pytest.mark.jsbsim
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


@pytest.mark.jsbsim
@pytest.mark.slow
def test_c172p_with_only_the_beta_kink_removed_still_misses_at_100_ktas(smooth):
    """The CDwbh row next to the 100 KTAS trim alone keeps u at 89 % and h at 84 %."""
    f = fits(FlightCondition("c172p", 5000, ktas=100), DOUBLET)
    np.testing.assert_allclose([f["u"], f["h"]], [89.0, 84.0], atol=0.5)
