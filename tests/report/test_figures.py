"""Report figures (linval.report.figures): validity limits, slopes and poles from
their numbers; a stored case's view.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from linval.report import figures as F
from linval.response import Response
from linval.units import DEG

pypdf = pytest.importorskip("pypdf")


# -- pure numbers ----------------------------------------------------------------------------
def test_limit_is_read_off_the_amplitudes_flown_per_sign():
    """The sweep's definition (linval.judge.limits): per sign the largest amplitude below the
    first failing one, then the smaller side; no value when even the smallest fails."""
    a_lim = 0.0123
    amps = [0.002, -0.004, 0.008, 0.016, -0.032]
    margins = [(abs(a) / a_lim) ** 2 for a in amps]
    assert F.limit_from_margins(amps, margins) == (0.004, "within")  # + 0.008, - 0.004
    assert F.limit_from_margins(amps, [0.5] * 5) == (0.016, "above")  # + flown to 0.016 only
    assert F.limit_from_margins(amps, [2.0] * 5) == (None, "below")
    assert F.limit_from_margins(amps, [None] * 5) == (None, "none")


def test_slope_of_a_quadratic_error_is_two_from_both_signs():
    amps = [0.01, -0.01, 0.02, -0.02, 0.04, 0.08]
    errs = [3.0 * a * a * (1 + 0.3 * abs(a) ** 3) for a in amps]
    assert_allclose(F.fit_slope(amps, errs), 2.0, atol=1e-4)
    assert math.isnan(F.fit_slope([0.01, -0.01], [1.0, 1.0]))


@pytest.mark.parametrize("wn, zeta", [(4.0, 0.3), (0.07, 0.08), (2.0, 0.999)])
def test_pole_has_the_frequency_and_damping_it_was_built_from(wn, zeta):
    p = F.pole(wn, zeta)
    assert_allclose([abs(p), -p.real / abs(p)], [wn, zeta], rtol=1e-12)
    assert p.imag > 0
    assert F.pole(2.0, None) == -2.0


def test_stored_case_view_uses_the_recorded_rule_and_allowed_figure():
    from linval.report.figures.case import case_view_from_store

    t = np.arange(0.0, 5.0, 0.01)
    h = Response(
        t,
        np.array([np.sin(t), 1.1 * np.sin(t), 0.01 * (t > 1)]),
        ("nonlinear.q", "linear.q", "input.eta"),
        ("rad/s", "rad/s", "rad"),
        "case",
    )
    row = {
        "case_id": "x",
        "status": "ok",
        "pass": True,
        "aircraft": "A4",
        "tolerance": "part60",
        "q.pass": True,
        "q.margin": 0.3,
        "q.rule": "part60 2.c.10: pitch rate ±2 deg/s",
        "q.allowed_value": 2.0 * DEG,
        "q.reason": "a reason in words",
    }
    view = case_view_from_store(h, row)
    (q,) = view.channels
    assert q.rule == "part60 2.c.10: pitch rate ±2 deg/s"
    assert_allclose(q.band, 2.0 * DEG)
    assert q.reason == "a reason in words" and q.margin == 0.3


# -- validity limits: a bound is drawn as a bound, a measured limit as a bar / line ------------
def _limit_entries():
    return [
        F.LimitEntry("A4", "cruise", "doublet", "eta", 0.5 * DEG, "within", "q"),
        F.LimitEntry("B747", "cruise", "doublet", "eta", 1.0 * DEG, "above"),
        F.LimitEntry("c172p", "cruise", "doublet", "eta", None, "below", "q", smallest=0.25 * DEG),
    ]


def test_campaign_bars_draw_bounds_as_open_markers_with_arrows():
    """Only the measured limit is a bar; "≥ 1°" is an open marker at 1° with an arrow to the
    right, "< 0.25°" (even the smallest failed) an open marker at 0.25° pointing left: the
    failing case no longer draws the longest bar."""
    fig = F.campaign_figure(_limit_entries())
    ax = fig.axes[0]
    bars = [p for p in ax.patches if type(p).__name__ == "Rectangle"]
    assert len(bars) == 1 and math.isclose(bars[0].get_width(), 0.5)
    arrows = {t.get_gid(): t for t in ax.texts if t.get_gid()}
    above, below = arrows["bound-above"], arrows["bound-below"]
    assert above.xyann[0] == 1.0 and above.xy[0] > 1.0  # from 1° to the right
    assert below.xyann[0] == 0.25 and below.xy[0] < 0.25  # from 0.25° to the left
    markers = {ln.get_marker(): ln for ln in ax.lines}
    assert markers[">"].get_markerfacecolor() == "white" and markers[">"].get_xdata()[0] == 1.0
    assert markers["<"].get_markerfacecolor() == "white" and markers["<"].get_xdata()[0] == 0.25


def _series(amps, bound, limit):
    amps = np.array(amps)
    errs = {"q": 0.01 * (amps / amps.max()) ** 2 + 1e-6}
    return F.AmplitudeSeries(
        "t",
        "eta",
        amps,
        errs,
        {"q": "rad/s"},
        {"q": 1 * DEG},
        {"q": (limit, bound)},
        {"q": 2.0},
    )


@pytest.mark.parametrize("bound", ["within", "above"])
def test_sweep_limit_line_only_where_measured(bound):
    """A measured limit is a vertical line; "≥ the largest amplitude flown" is an arrow to the
    right from an open marker, never a line at the largest amplitude."""
    amps = [0.25 * DEG, 0.5 * DEG, 1 * DEG, -1 * DEG]
    fig = F.amplitude_figure(_series(amps, bound, 1 * DEG))
    ax = fig.axes[0]
    vlines = [
        ln for ln in ax.lines if len(ln.get_xdata()) == 2 and ln.get_xdata()[0] == ln.get_xdata()[1]
    ]
    arrows = [t for t in ax.texts if t.get_gid() == "bound-above"]
    if bound == "within":
        assert len(vlines) == 1 and not arrows
    else:
        assert not vlines and len(arrows) == 1 and arrows[0].xy[0] > arrows[0].xyann[0] == 1.0


def test_no_slope_from_two_amplitudes():
    """Two magnitudes give no slope (any two points lie on a line); three do."""
    two = F.amplitude_figure(_series([0.5 * DEG, -0.5 * DEG, 1 * DEG, -1 * DEG], "above", 1 * DEG))
    assert "slope" not in two.axes[0].get_title(loc="left")
    assert not [ln for ln in two.axes[0].lines if ln.get_label() == "fitted slope"]
    three = F.amplitude_figure(_series([0.25 * DEG, 0.5 * DEG, 1 * DEG], "above", 1 * DEG))
    assert "slope 2.00" in three.axes[0].get_title(loc="left")


def test_envelope_map_draws_bounds_open_and_no_colour_scale_without_measured_values():
    """Every point "≥ 2°": open markers, no colour bar spanning 1.8-2.2 around one bound."""
    es = [
        F.LimitEntry("A4", c, "doublet", "eta", 2 * DEG, "above", None, alt, m)
        for c, alt, m in (("low", 5000.0, 0.5), ("mid", 15000.0, 0.7), ("high", 25000.0, 0.8))
    ]
    fig = F.campaign_figure(es)
    envelope = fig.axes[1]
    assert len(fig.axes) == 2  # no colour-bar axes
    (open_,) = [c for c in envelope.collections if c.get_gid() == "bound-above"]
    assert np.allclose(open_.get_facecolor()[:, :3], 1.0)  # white: open
    assert len(open_.get_offsets()) == 3
