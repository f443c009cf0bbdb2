"""Input signals: shapes, composition, amplitude parsing."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from linval.errors import ConfigError
from linval.inputs import parse_amplitude
from linval.manoeuvres import (
    Doublet,
    Manoeuvre,
    Pulse,
    Ramp,
    Step,
    ThreeTwoOneOne,
    TimeSeries,
    make_signal,
)

DT = 0.01
T = np.arange(0, 12, DT)


def test_shapes_have_the_right_area_and_edges():
    # Integral of each shape over time, an independent check of widths and signs.
    area = lambda s: float(np.sum(s(T)) * DT)  # noqa: E731
    assert area(Pulse(2.0, start=1.0, width=0.5)) == pytest.approx(1.0, abs=1e-9)
    assert area(Doublet(1.0, start=1.0, width=1.0)) == pytest.approx(0.0, abs=1e-9)
    # 3-2-1-1: +3 -2 +1 -1 units -> net +1 unit
    assert area(ThreeTwoOneOne(1.0, start=1.0, unit=0.5)) == pytest.approx(0.5, abs=1e-9)
    assert Step(0.1, start=2.0)(np.array([1.99, 2.0, 5.0])).tolist() == [0.0, 0.1, 0.1]
    assert_allclose(
        Ramp(1.0, start=1.0, duration=2.0)(np.array([0.0, 2.0, 3.0, 9.0])), [0.0, 0.5, 1.0, 1.0]
    )
    assert ThreeTwoOneOne(1.0, start=1.0, unit=0.5).end == pytest.approx(4.5)


def test_composition_and_manoeuvre_sampling():
    s = Step(0.01, start=1.0) + 2 * Pulse(0.005, start=3.0, width=1.0).delayed(1.0)
    v = s(np.array([0.5, 1.5, 4.5, 6.0]))
    assert_allclose(v, [0.0, 0.01, 0.02, 0.01])
    m = Manoeuvre({"elevator": Doublet(math.radians(0.5)), "throttle": Step(0.02)}, duration=10.0)
    assert set(m.inputs) == {"eta", "epsilon"}
    samples = m.scaled(2.0).sample(T)
    assert samples["eta"].max() == pytest.approx(math.radians(1.0))
    assert samples["epsilon"][-1] == pytest.approx(0.04)


def test_time_series_interpolates_and_holds():
    ts = TimeSeries((0.0, 1.0, 2.0), (0.0, 1.0, 0.0))
    assert_allclose(ts(np.array([-1.0, 0.5, 1.5, 3.0])), [0.0, 0.5, 0.5, 0.0])
    with pytest.raises(ConfigError, match="strictly increasing"):
        TimeSeries((0.0, 0.0), (1.0, 2.0))


def test_amplitudes_and_names():
    assert parse_amplitude("0.5deg", "elevator") == pytest.approx(math.radians(0.5))
    assert parse_amplitude("2%", "throttle") == pytest.approx(0.02)
    assert parse_amplitude(0.01, "eta") == 0.01  # a number in Python: radians, as documented
    with pytest.raises(ConfigError, match=r"0\.01 has no unit: write 0\.01deg or 0\.01rad"):
        parse_amplitude("0.01", "eta")  # text must say which unit it means
    with pytest.raises(ConfigError, match="not valid for input 'epsilon'"):
        parse_amplitude("1deg", "throttle")
    with pytest.raises(ConfigError, match="did you mean 'doublet'"):
        make_signal("dublet", 0.1)
    with pytest.raises(ConfigError, match="unknown input 'elevatr'"):
        Manoeuvre({"elevatr": Step(0.1)})
    assert isinstance(make_signal("3-2-1-1", 0.1, width=0.4), ThreeTwoOneOne)
