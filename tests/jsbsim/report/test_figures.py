"""Report figures of real flights: a validation's PNG, a sweep's and its poles."""

from __future__ import annotations

import matplotlib.image as mpimg
import pytest
from numpy.testing import assert_allclose

from linval.report import figures as F
from linval.units import DEG
from tests.helpers.report import assert_not_blank

pypdf = pytest.importorskip("pypdf")


def test_validate_png_on_a_real_a4_doublet(tmp_path):
    from linval.cli import main

    png = tmp_path / "case.png"
    status = main(
        [
            "validate",
            "A4",
            "--altitude",
            "15000",
            "--mach",
            "0.7",
            "--amplitude",
            "0.1deg",
            "--duration",
            "8",
            "--png",
            str(png),
        ]
    )
    assert status in (0, 1)
    assert_not_blank(png)
    assert mpimg.imread(png).shape[:2] == (int(11.69 * 110), int(8.27 * 110))  # A4 at 110 dpi


def test_sweep_and_pole_figures_of_a_real_a4_sweep(tmp_path):
    from linval.condition import FlightCondition
    from linval.validation.validator import Validator

    v = Validator()
    cond = FlightCondition(aircraft="A4", altitude_ft=15000.0, mach=0.7)
    amps = [a * DEG for a in (0.25, 1.0, 4.0)]
    res = v.sweep(cond, "eta", "doublet", amps + [-a for a in amps], duration=6.0)
    series = F.series_from_sweep(res, "A4 M0.70 15000 ft")
    for ch, (limit, bound) in series.limits.items():
        assert limit == res.limits[ch].limit
        assert bound in ("within", "above", "below", "none")
    F.amplitude_figure(res, tmp_path / "sweep.png", title="A4 M0.70 15000 ft")
    assert_not_blank(tmp_path / "sweep.png")
    r = v.validate(
        cond,
        __import__(
            "linval.validation.validator", fromlist=["manoeuvre_from_spec"]
        ).manoeuvre_from_spec({"input": "eta", "amplitude": 0.5 * DEG}, 8.0),
    )
    ps = F.pole_set(v.prepare(cond), r.comparison.modes)
    assert len(ps.linear) == 6  # u, w, q, theta, h, tau: six eigenvalues
    assert [name for name, _ in ps.estimated] == ["short period"]
    # the estimate is JSBSim's short period, within 1 % of the linear one on this A4 case
    lin = next(p for name, p in ps.linear if name == "short period" and p.imag > 0)
    assert_allclose(abs(ps.estimated[0][1]), abs(lin), rtol=0.01)
    F.pole_map_figure(ps, tmp_path / "poles.png")
    assert_not_blank(tmp_path / "poles.png")
