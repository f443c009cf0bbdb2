"""Input signals (linval.manoeuvres): shapes, composition, amplitude parsing, the
frequency sweeps.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from linval.errors import ConfigError
from linval.inputs import parse_amplitude
from linval.manoeuvres import (
    Chirp,
    Doublet,
    Manoeuvre,
    Multisine,
    Pulse,
    Ramp,
    Sinestream,
    Step,
    ThreeTwoOneOne,
    TimeSeries,
    make_frequency_signal,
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


# -- signals ------------------------------------------------------------------------------------
def test_chirp_is_a_log_sweep_with_fades():
    c = Chirp(0.01, start=1.0, duration=100.0, omega_start=0.2, omega_end=20.0, fade=5.0)
    t = np.arange(0, 102, 0.001)
    x = c(t)
    tau = t - 1.0
    # closed form: φ(τ) = ω0 T / ln r · (r^{τ/T} − 1), r = ω1/ω0, away from the fades
    r = 100.0
    phi = 0.2 * 100.0 / math.log(r) * (r ** (tau / 100.0) - 1.0)
    mid = (tau > 5.0) & (tau < 95.0)
    assert_allclose(x[mid], 0.01 * np.sin(phi[mid]), atol=1e-12)
    assert np.all(x[(tau < 0) | (tau > 100.0)] == 0.0)
    assert abs(x).max() == pytest.approx(0.01, rel=1e-4)
    # fades: zero at both ends, full amplitude after 5 s
    assert abs(c(np.array([1.0, 101.0]))).max() < 1e-12
    assert c.end == 101.0


def test_multisine_holds_only_its_harmonics_and_peaks_at_the_amplitude():
    m = Multisine(0.02, start=0.0, duration=40.0, period=20.0, harmonics=(1, 2, 4, 8, 16), fade=0.0)
    n = 4000
    t = np.arange(n) * (20.0 / n)  # one period
    x = m(t)
    spec = np.abs(np.fft.rfft(x)) / (n / 2)
    lines = np.flatnonzero(spec > 1e-9)
    assert lines.tolist() == [1, 2, 4, 8, 16]
    assert_allclose(spec[lines], spec[1], rtol=1e-9)  # equal amplitudes
    assert abs(x).max() == pytest.approx(0.02, rel=1e-3)
    # on consecutive harmonics Schroeder's phases give a crest factor near 1.7 (Schroeder
    # 1970), against N / sqrt(N/2) = 4.47 for 10 cosines in phase
    m10 = Multisine(
        1.0, start=0.0, duration=20.0, period=20.0, harmonics=tuple(range(1, 11)), fade=0.0
    )
    x10 = m10(t)
    crest = abs(x10).max() / np.sqrt(np.mean(x10**2))
    assert 1.4 < crest < 2.0


def test_sinestream_segments_and_values():
    s = Sinestream(0.1, start=2.0, omegas=(1.0, 4.0), cycles=4, settle=1, min_time=0.0)
    segs = s.segments()
    p1, p4 = 2 * math.pi, 2 * math.pi / 4
    assert_allclose([segs[0][1], segs[0][2]], [2.0 + p1, 2.0 + 4 * p1])
    assert_allclose([segs[1][1], segs[1][2]], [2.0 + 4 * p1 + p4, 2.0 + 4 * p1 + 4 * p4])
    t = np.array([2.0 + p1 / 4, 2.0 + 4 * p1 + p4 / 4])
    assert_allclose(s(t), [0.1, 0.1], rtol=1e-12)
    assert s.end == pytest.approx(2.0 + 4 * p1 + 4 * p4)


def test_frequency_signal_errors_name_the_choices():
    with pytest.raises(ConfigError, match="chirp, multisine, sinestream"):
        make_frequency_signal("sweep", 0.01, (0.1, 10), duration=60)
    with pytest.raises(ConfigError, match="0 < low < high"):
        make_frequency_signal("chirp", 0.01, (10, 0.1), duration=60)
