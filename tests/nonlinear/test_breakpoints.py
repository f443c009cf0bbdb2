"""The breakpoint classifier and the XML table scan (linval.nonlinear.breakpoints), on synthetic
functions whose kinks and curvature are known exactly, and on the F80C's files (no JSBSim)."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from linval.nonlinear import breakpoints as bp


def _column(name, f, x0, h):
    """A Column of the vector function ``f`` about ``x0`` with step ``h`` (half step lazily)."""
    calls = []

    def half():
        calls.append(h / 2)
        return f(x0 + h / 2), f(x0 - h / 2), h / 2, -h / 2

    col = bp.Column(name, f(x0 + h), f(x0 - h), h, -h, half)
    return col, calls


def _kink(x):  # slope 1.0 below 0, 0.6 above: a 40 % slope jump exactly at the trim
    return np.where(x >= 0, 0.6 * x, 1.0 * x)


def test_a_kink_at_the_trim_is_found_and_curvature_is_not():
    h = 0.01
    # row 0: the kink; row 1: exp(x/L) with h/L = 0.05, curvature that makes forward and
    # backward differ by h f''/f' = 5 % (far above the suspect floor) but halves with h
    L = h / 0.05

    def f(x):
        return np.array([_kink(np.asarray(x)), math.exp(x / L)])

    col, calls = _column("u", f, 0.0, h)
    found = bp.find_kinks(["udot", "wdot"], f(0.0), [col])
    assert [(k.row, k.column) for k, _ in found] == [("udot", "u")]
    ((k, _),) = found
    assert (k.forward, k.backward) == pytest.approx((0.6, 1.0), rel=1e-9)
    assert k.central == pytest.approx(0.8, rel=1e-9)
    assert k.relative_difference == pytest.approx(0.4 / 0.8, rel=1e-9)
    assert k.ratio == pytest.approx(1.0, abs=1e-9)  # a slope jump does not shrink with h
    assert calls == [h / 2]  # one half-step evaluation for the suspect column
    # the curvature row was suspect (5 %) and its difference halved with the step
    _, fw, bw = bp.one_sided(1.0, math.exp(h / 2 / L), math.exp(-h / 2 / L), h / 2, -h / 2)
    _, fw1, bw1 = bp.one_sided(1.0, math.exp(h / L), math.exp(-h / L), h, -h)
    assert abs(fw - bw) / abs(fw1 - bw1) == pytest.approx(0.5, abs=0.01)


def test_without_the_half_step_check_curvature_would_be_called_a_breakpoint():
    h, L = 0.01, 0.2

    def f(x):
        return np.array([math.exp(x / L)])

    col, _ = _column("u", f, 0.0, h)
    assert bp.find_kinks(["udot"], f(0.0), [col]) == []
    col, _ = _column("u", f, 0.0, h)
    assert len(bp.find_kinks(["udot"], f(0.0), [col], half_check=False)) == 1


def test_a_kink_plus_curvature_is_a_kink_only_when_the_jump_dominates():
    h = 0.01

    def with_curvature(c):
        return lambda x: np.array([float(_kink(np.asarray(x))) + c * x * x])

    # forward − backward = −0.4 + 2 c h: ratio (−0.4 + c h)/(−0.4 + 2 c h)
    for c, kink in ((1.0, True), (-15.0, True), (-60.0, False)):
        f = with_curvature(c)
        col, _ = _column("u", f, 0.0, h)
        ratio = (-0.4 + c * h) / (-0.4 + 2 * c * h)
        assert (ratio > bp.KINK_RATIO) is kink
        assert bool(bp.find_kinks(["udot"], f(0.0), [col])) is kink, c


def test_no_work_and_no_kink_where_smooth_or_linear():
    h = 0.001  # sin at 0.2: forward and backward differ by h tan 0.2 = 2e-4, below the floor

    def f(x):  # linear and gently curved rows: neither is suspect, nothing is re-evaluated
        return np.array([3.0 * x + 1.0, math.sin(x)])

    col, calls = _column("u", f, 0.2, h)
    assert bp.find_kinks(["udot", "qdot"], f(0.2), [col]) == []
    assert calls == []


def test_rounding_noise_on_a_near_zero_entry_is_no_breakpoint():
    """A coupling entry of 1e-13 with noise of its own size, in a row whose other column moves
    it by O(1): measured against the row's scale, not against itself."""
    h = 0.01
    rng = np.random.default_rng(1)
    noise = rng.normal(0, 1e-15, size=3)
    f0 = np.array([0.0])
    big = bp.Column("u", np.array([2.0 * h]), np.array([-2.0 * h]), h, -h, lambda: None)
    tiny = bp.Column(
        "v",
        np.array([1e-13 * h + noise[0]]),
        np.array([-1e-13 * h + noise[1]]),
        h,
        -h,
        lambda: pytest.fail("a near-zero entry must not be suspect"),
    )
    f0 = f0 + noise[2]
    assert bp.find_kinks(["udot"], f0, [big, tiny]) == []
    # alone (no row scale to compare with) the same noise would be a huge relative difference
    c, fw, bw = bp.one_sided(f0[0], tiny.plus[0], tiny.minus[0], h, -h)
    assert abs(fw - bw) / abs(c) > 0.01


def test_the_only_filter_keeps_the_row_scale_of_every_entry():
    h = 0.01

    def f(x):
        return np.array([float(_kink(np.asarray(x))), float(_kink(np.asarray(x)))])

    col, _ = _column("u", f, 0.0, h)
    found = bp.find_kinks(["udot", "thrust"], f(0.0), [col], only=lambda r, c: r == "thrust")
    assert [k.row for k, _ in found] == ["thrust"]


# -- tables ------------------------------------------------------------------------------------
TABLES = """
<fdm_config>
 <aerodynamics><axis name="DRAG">
  <function name="aero/coefficient/CDmach"><product><table>
   <independentVar>velocities/mach</independentVar>
   <tableData> 0.0 0.0
               0.77 0.0
               1.10 0.024 </tableData>
  </table></product></function>
 </axis></aerodynamics>
 <flight_control name="x"><channel name="Pitch">
  <scheduled_gain name="Pitch Feel"><input>fcs/pilot-pitch-sum</input>
   <table><independentVar>velocities/mach</independentVar>
    <tableData> 0.0 1.0
                0.6 0.7
                1.2 0.5 </tableData></table>
  </scheduled_gain>
 </channel></flight_control>
 <function name="aero/x3d"><table>
  <independentVar lookup="row">aero/alpha-rad</independentVar>
  <independentVar lookup="column">fcs/flap-pos-norm</independentVar>
  <independentVar lookup="table">velocities/mach</independentVar>
  <tableData breakPoint="0.3">   0.0  1.0
                          -0.1  1   2
                           0.2  3   4 </tableData>
  <tableData breakPoint="0.9">   0.0  1.0
                          -0.1  1   2
                           0.3  3   4 </tableData>
 </table></function>
</fdm_config>
"""


def test_tables_are_read_with_their_owners_variables_and_breakpoints():
    root = ET.fromstring(TABLES)
    tables = bp.tables_in(root, "F.xml")
    by_owner = {t.owner: t for t in tables}
    assert set(by_owner) == {"aero/coefficient/CDmach", "fcs/pitch-feel", "aero/x3d"}
    assert by_owner["aero/coefficient/CDmach"].kind == "aerodynamics"
    assert by_owner["aero/coefficient/CDmach"].breakpoints("velocities/mach") == (0.0, 0.77, 1.1)
    feel = by_owner["fcs/pitch-feel"]
    assert feel.kind == "fcs" and feel.label == "FCS scheduled_gain 'Pitch Feel'"
    assert feel.breakpoints("velocities/mach") == (0.0, 0.6, 1.2)
    x3 = by_owner["aero/x3d"]
    assert x3.breakpoints("aero/alpha-rad") == (-0.1, 0.2, 0.3)
    assert x3.breakpoints("fcs/flap-pos-norm") == (0.0, 1.0)
    assert x3.breakpoints("velocities/mach") == (0.3, 0.9)


def test_tables_at_the_value_of_a_moved_variable_and_a_smooth_trim_nearby():
    tables = bp.tables_in(ET.fromstring(TABLES), "F.xml")
    v0 = {"velocities/mach": 0.6, "aero/alpha-rad": 0.05, "fcs/flap-pos-norm": 0.0}
    moved = {"velocities/mach": 1e-4, "aero/alpha-rad": 1e-5}
    hits = bp.tables_at(tables, v0, moved)
    assert [(t.owner, v, b) for t, v, b in hits] == [("fcs/pitch-feel", "velocities/mach", 0.6)]
    # the flap is on its breakpoint 0 but did not move: not on the column's path
    assert bp.tables_at(tables, v0, {"fcs/flap-pos-norm": 0.0}) == []
    # a breakpoint further than a quarter of the step's change is not at the trim
    assert bp.tables_at(tables, {"velocities/mach": 0.6 + 3e-5}, moved) == []
    # 5 % of M0.6 upward (half the way to 0.77 would be more)
    assert bp.clear_offset(0.6, [0.0, 0.6, 0.77, 1.1, 1.2]) == pytest.approx(0.03)
    # the neighbour closer than twice 5 %: half the way to it
    assert bp.clear_offset(0.6, [0.6, 0.62, 0.4]) == pytest.approx(-0.03)
    assert bp.clear_offset(0.6, [0.6, 0.62, 0.61]) == pytest.approx(-0.03)  # more room below
    assert bp.clear_offset(0.6, [0.6, 0.62, 0.59]) == pytest.approx(0.01)
    assert bp.suggest_clear("velocities/mach", 0.6, [0.6, 0.77], 0.6) == {"mach": 0.63}
    # qbar ∝ M²: 5 % of qbar is 2.5 % of Mach
    assert bp.suggest_clear("aero/qbar-psf", 200.0, [200.0, 400.0], 0.6) == {"mach": 0.615}
    assert bp.suggest_clear("atmosphere/density-altitude", 20000.0, [10000, 20000, 30000], 0.6) == {
        "altitude_offset_ft": 1000.0
    }
    assert bp.suggest_clear("aero/alpha-rad", 0.05, [0.05, 0.1], 0.6) is None


def test_attribute_names_the_kinking_tables_and_drops_a_smooth_owner():
    tables = bp.tables_in(ET.fromstring(TABLES), "F.xml")
    k = bp.Kink("udot", "u", 0.8, 0.6, 1.0, 0.5, 1.0, 0.06)
    v0 = {"velocities/mach": 0.6, "fcs/pitch-feel": 0.7, "aero/coefficient/CDmach": 0.0}
    vp = {"velocities/mach": 0.6001, "fcs/pitch-feel": 0.7 - 0.2 / 0.6 * 1e-4 / 2}
    vm = {"velocities/mach": 0.5999, "fcs/pitch-feel": 0.7 + 0.5 * 1e-4}
    out = bp.attribute(k, tables, v0, vp, vm, (0.03, -0.03), mach=0.6).to_dict()
    assert out["property"] == "fcs/pitch-feel"
    assert (out["variable"], out["value"], out["breakpoint"]) == ("velocities/mach", 0.6, 0.6)
    assert out["tables"][0]["kinks"] is True
    assert out["clear"] == {"mach": 0.63}
    assert {"row", "column", "central", "forward", "backward", "relative_difference"} <= set(out)
    # the same gain read smooth on both sides: not the cause, nothing named
    vm_smooth = {"velocities/mach": 0.5999, "fcs/pitch-feel": 0.7 + 0.2 / 0.6 * 1e-4 / 2}
    k2 = bp.Kink("udot", "u", 0.8, 0.6, 1.0, 0.5, 1.0, 0.06)
    out2 = bp.attribute(k2, tables, v0, vp, vm_smooth, (0.03, -0.03), mach=0.6).to_dict()
    assert out2["property"] is None and out2["tables"] == [] and out2["clear"] is None


def test_the_f80c_files_name_the_j33_tables_and_the_pitch_feel():
    from linval.nonlinear.catalogue import resolve

    info = resolve("F80C")
    tables = bp.scan_tables(info.path, info.based_on, info.engine_dir, info.systems_dir)
    mach06 = {t.owner for t in tables if 0.6 in t.breakpoints("velocities/mach")}
    assert {
        "propulsion/engine[0]/IdleThrust",
        "propulsion/engine[0]/MilThrust",
        "fcs/pitch-feel",
    } <= mach06
    mil = next(t for t in tables if t.owner == "propulsion/engine[0]/MilThrust")
    assert mil.kind == "engine" and mil.label == "propulsion J33-A-35 MilThrust table"
    assert mil.breakpoints("atmosphere/density-altitude")[:3] == (-10000.0, 0.0, 10000.0)
    assert mil.breakpoints("velocities/mach") == (0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4)
