"""Frequency-domain validation without JSBSim: signals, estimator, cost, band, CLI input checks.

The estimator is checked on a linear model's own simulation (Cook's F-104, Example 5.8, from
the bundled derivative table), whose exact frequency response python-control gives: the H1
estimate must return that Bode within the stated errors.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from linval.errors import ConfigError
from linval.manoeuvres import Chirp, Multisine, Sinestream, make_frequency_signal
from linval.validation.frequency import (
    FrequencyCriteria,
    compare_response,
    cost,
    gamma_weight,
    validity_band,
)
from linval.validation.spectra import (
    analysis_grid,
    estimate,
    estimate_sinestream,
    linear_frequency_response,
)

F104 = Path(__file__).resolve().parents[1] / "examples" / "derivatives" / "cook_f104.toml"
DT = 1 / 240  # JSBSim's default step
EVERY = 2  # recorded every second step, as validation records

#: Stated accuracy of the estimator on a linear model's own simulation, pitch band 0.3-10 rad/s,
#: a 420 s log sweep (about the default for that band, 419 s): largest gain and phase error over
#: the 20 analysis frequencies (measured 0.17 dB / 0.69° for q, 0.06 / 0.55 for w, 0.22 / 0.46 for
#: a_z, 0.42 / 1.25 for θ, whose gain rises 20 dB a decade towards the phugoid).
GAIN_TOL_DB = {"q": 0.25, "w": 0.25, "az": 0.25, "theta": 0.5}
PHASE_TOL_DEG = {"q": 1.0, "w": 1.0, "az": 1.0, "theta": 1.5}


@pytest.fixture(scope="module")
def f104():
    from linval.linear.modelfile import load_model

    return load_model(F104)


def _fly_linear(model, signal, duration, inp="eta"):
    """The model's response on JSBSim's grid (ZOH at DT), recorded every EVERY steps."""
    from linval.linear.simulate import simulate

    t = np.arange(round(duration / DT) + 1) * DT
    u = signal(t)
    u[0] = 0.0
    inputs = {i: (u if i == inp else np.zeros_like(t)) for i in model.inputs}
    r = simulate(model, t, inputs)
    return t[::EVERY], u[::EVERY], r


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


# -- the cost and the band ---------------------------------------------------------------------
def test_cost_by_hand():
    # 1 dB everywhere, no phase error, coherence 1: J = 20 · W_γ(1) · 1 = 20 · (1.58 (1 − 1/e))²
    w1 = (1.58 * (1 - math.exp(-1))) ** 2
    assert gamma_weight(1.0) == pytest.approx(w1)
    assert cost(np.ones(20), np.zeros(20), np.ones(20)) == pytest.approx(20 * w1)
    # 10° of phase alone: 20 · w1 · 0.01745 · 100
    assert cost(np.zeros(7), np.full(7, 10.0), np.ones(7)) == pytest.approx(20 * w1 * 1.745)
    # zero coherence weighs nothing
    assert cost(np.full(5, 9.0), np.full(5, 90.0), np.zeros(5)) == 0.0


def test_validity_band_is_the_widest_run():
    om = np.geomspace(0.1, 100, 7)  # 0.1 .. 100, half a decade apart
    dg = np.array([0.2, 2.0, 0.1, 0.1, 0.1, 0.5, 3.0])
    dp = np.zeros(7)
    coh = np.ones(7)
    c = FrequencyCriteria()
    lo, hi = validity_band(om, dg, dp, coh, c)
    assert (lo, hi) == pytest.approx((om[2], om[5]))
    coh[3] = 0.5  # coherence below 0.6 breaks the run: the widest is now om[4]..om[5]
    assert validity_band(om, dg, dp, coh, c) == pytest.approx((om[4], om[5]))
    assert validity_band(om, dg + 5, dp, coh, c) is None
    with pytest.raises(ConfigError, match="coherence"):
        FrequencyCriteria(coherence=1.5)


def test_compare_response_wraps_phase_to_the_linear_branch():
    om = np.array([1.0, 2.0])
    H_lin = np.exp(1j * np.radians([-170.0, -190.0]))
    H_nl = H_lin * np.exp(1j * np.radians(3.0)) * 10 ** (0.5 / 20)
    r = compare_response("q", "eta", om, H_nl, np.ones(2), H_lin, FrequencyCriteria())
    assert_allclose(r.phase_error_deg, [3.0, 3.0], atol=1e-9)
    assert_allclose(r.gain_error_db, [0.5, 0.5], atol=1e-12)
    assert_allclose(r.linear_phase_deg, [-170.0, -190.0], atol=1e-9)  # unwrapped
    w1 = (1.58 * (1 - math.exp(-1))) ** 2
    assert r.cost == pytest.approx(20 * w1 * (0.25 + 0.01745 * 9))
    assert r.gain_error_at(1.5) == pytest.approx(0.5)
    assert math.isnan(r.gain_error_at(4.0))  # outside the analysed frequencies


# -- the linear reference and the estimator -----------------------------------------------------
def test_zoh_reference_is_the_continuous_response_half_a_step_late(f104):
    om = analysis_grid((0.3, 10.0))
    Hc = linear_frequency_response(f104, "eta", ["q", "w"], om)
    Hd = linear_frequency_response(f104, "eta", ["q", "w"], om, DT)
    # a zero-order hold delays by dt/2 (and its gain sinc(ω dt/2) is 1 to 1e-4 here)
    assert_allclose(Hd / Hc, np.exp(-0.5j * om * DT) * np.ones((2, 1)), rtol=2e-4, atol=2e-4)


def test_estimator_returns_the_linear_models_own_bode(f104):
    band = (0.3, 10.0)
    sig = make_frequency_signal("chirp", math.radians(0.2), band, duration=420.0)
    t, u, r = _fly_linear(f104, sig, sig.end + 2.0)
    outs = ["q", "w", "az", "theta"]
    om = analysis_grid(band)
    H, coh = estimate(t, u, np.array([r[o][::EVERY] for o in outs]), om)
    Hd = linear_frequency_response(f104, "eta", outs, om, DT)
    dg = 20 * np.log10(np.abs(H / Hd))
    dp = np.degrees(np.angle(H / Hd))
    for i, o in enumerate(outs):
        assert np.max(np.abs(dg[i])) < GAIN_TOL_DB[o], (o, dg[i])
        assert np.max(np.abs(dp[i])) < PHASE_TOL_DEG[o], (o, dp[i])
        assert coh[i].min() > 0.95, (o, coh[i])  # θ at 0.3 rad/s: 0.96
        assert cost(dg[i], dp[i], coh[i]) < 0.5


def test_single_window_beats_composite(f104):
    """Composite windows (CIFER's way) on a 120 s sweep: worse than one window of half the
    record, because the short windows hold the slower responses' transients."""
    band = (0.3, 10.0)
    sig = make_frequency_signal("chirp", math.radians(0.2), band, duration=120.0)
    t, u, r = _fly_linear(f104, sig, sig.end + 2.0)
    om = analysis_grid(band)
    Hd = linear_frequency_response(f104, "eta", ["q"], om, DT)[0]
    errs = {}
    for comp in (False, True):
        H, coh = estimate(t, u, r["q"][::EVERY], om, composite=comp)
        errs[comp] = cost(20 * np.log10(np.abs(H[0] / Hd)), np.degrees(np.angle(H[0] / Hd)), coh[0])
    assert errs[False] < errs[True]


def test_multisine_estimate_at_its_lines(f104):
    from linval.validation.spectra import estimate_multisine

    sig = make_frequency_signal("multisine", math.radians(0.2), (0.5, 10.0), duration=120.0)
    assert sig.omegas[0] == pytest.approx(0.5) and sig.omegas[-1] <= 10.0 * 1.05
    t, u, r = _fly_linear(f104, sig, sig.end + 1.0)
    om, H, coh = estimate_multisine(t, u, np.array([r["q"][::EVERY], r["w"][::EVERY]]), sig)
    Hd = linear_frequency_response(f104, "eta", ["q", "w"], om, DT)
    # periodic steady state after the first period, but for the phugoid's slow transient
    # (0.15 rad/s, ζω ≈ 0.017 /s), which the mean and trend terms mostly absorb
    assert np.max(np.abs(20 * np.log10(np.abs(H / Hd)))) < 0.1
    assert np.max(np.abs(np.degrees(np.angle(H / Hd)))) < 0.5
    assert coh.min() > 0.99


def test_sinestream_estimate_is_exact_in_steady_state(f104):
    sig = Sinestream(
        math.radians(0.2), start=1.0, omegas=(0.5, 2.0, 6.0), cycles=12, settle=8, min_time=0.0
    )
    t, u, r = _fly_linear(f104, sig, sig.end + 1.0)
    om, H, coh = estimate_sinestream(t, u, np.array([r["q"][::EVERY]]), sig)
    Hd = linear_frequency_response(f104, "eta", ["q"], om, DT)
    # what is left is the phugoid's transient (0.15 rad/s, ζω ≈ 0.017 /s: it outlasts any
    # settling time), seen through the fit's mean and trend terms: measured 0.3-0.45 %
    assert_allclose(np.abs(H / Hd), 1.0, atol=1e-2)
    assert np.max(np.abs(np.angle(H / Hd))) < math.radians(0.5)
    assert coh.min() > 0.99


# -- CLI input checks (exit 2, one line, before JSBSim is touched) ------------------------------
@pytest.mark.parametrize(
    "extra, words",
    [
        (["--band", "10,0.1"], "0 < LO < HI"),
        (["--band", "a,b"], "LO,HI"),
        (["--amplitude", "0.2furlong"], "is not valid for input"),
        (["--amplitude", "0.2"], "has no unit"),
        (["--amplitude", "0.2deg", "--amplitudes", "0.1deg,1deg"], "not both"),
        (["--outputs", "qq"], "channel"),
        (["--coherence", "2"], "coherence"),
    ],
)
def test_freq_cli_bad_input_exits_2(capsys, extra, words):
    from linval.cli import main

    rc = main(["freq", "A4", "--altitude", "15000", "--mach", "0.7", "--input", "elevator", *extra])
    err = capsys.readouterr().err
    assert rc == 2
    assert words in err and err.count("\n") == 1 and "Traceback" not in err


def test_freq_command_names_the_frequency_shapes():
    """``linval freq`` lists its shapes without importing numpy; they are the manoeuvres'."""
    from linval.commands.freq import SHAPES
    from linval.manoeuvres import FREQUENCY_SHAPES

    assert SHAPES == FREQUENCY_SHAPES
