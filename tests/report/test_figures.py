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
