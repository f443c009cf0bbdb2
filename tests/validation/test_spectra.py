"""The frequency-response estimator (linval.validation.spectra).

It is checked on a linear model's own simulation (Cook's F-104, Example 5.8, from the
bundled derivative table), whose exact frequency response python-control gives: the H1
estimate must return that Bode within the stated errors.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from linval.manoeuvres import Sinestream, make_frequency_signal
from linval.validation.frequency import (
    cost,
)
from linval.validation.spectra import (
    analysis_grid,
    estimate,
    estimate_sinestream,
    linear_frequency_response,
)
from tests.helpers import ROOT

F104 = ROOT / "examples" / "derivatives" / "cook_f104.toml"
DT = 1 / 240  # JSBSim's default step
EVERY = 2  # recorded every second step, as validation records

#: Stated accuracy of the estimator on a linear model's own simulation, pitch band 0.3-10 rad/s,
#: a 420 s log sweep (about the default for that band, 419 s): largest gain and phase error over
#: the 20 analysis frequencies (measured 0.17 dB / 0.69° for q, 0.06 / 0.55 for w, 0.22 / 0.46 for
#: a_z, 0.42 / 1.25 for θ, whose gain rises 20 dB a decade towards the phugoid).
GAIN_TOL_DB = {"q": 0.25, "w": 0.25, "az": 0.25, "theta": 0.5}
PHASE_TOL_DEG = {"q": 1.0, "w": 1.0, "az": 1.0, "theta": 1.5}


@pytest.fixture(scope="module")
def cook_f104():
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


# -- the linear reference and the estimator -----------------------------------------------------
def test_zoh_reference_is_the_continuous_response_half_a_step_late(cook_f104):
    om = analysis_grid((0.3, 10.0))
    Hc = linear_frequency_response(cook_f104, "eta", ["q", "w"], om)
    Hd = linear_frequency_response(cook_f104, "eta", ["q", "w"], om, DT)
    # a zero-order hold delays by dt/2 (and its gain sinc(ω dt/2) is 1 to 1e-4 here)
    assert_allclose(Hd / Hc, np.exp(-0.5j * om * DT) * np.ones((2, 1)), rtol=2e-4, atol=2e-4)


def test_estimator_returns_the_linear_models_own_bode(cook_f104):
    band = (0.3, 10.0)
    sig = make_frequency_signal("chirp", math.radians(0.2), band, duration=420.0)
    t, u, r = _fly_linear(cook_f104, sig, sig.end + 2.0)
    outs = ["q", "w", "az", "theta"]
    om = analysis_grid(band)
    H, coh = estimate(t, u, np.array([r[o][::EVERY] for o in outs]), om)
    Hd = linear_frequency_response(cook_f104, "eta", outs, om, DT)
    dg = 20 * np.log10(np.abs(H / Hd))
    dp = np.degrees(np.angle(H / Hd))
    for i, o in enumerate(outs):
        assert np.max(np.abs(dg[i])) < GAIN_TOL_DB[o], (o, dg[i])
        assert np.max(np.abs(dp[i])) < PHASE_TOL_DEG[o], (o, dp[i])
        assert coh[i].min() > 0.95, (o, coh[i])  # θ at 0.3 rad/s: 0.96
        assert cost(dg[i], dp[i], coh[i]) < 0.5


def test_single_window_beats_composite(cook_f104):
    """Composite windows (CIFER's way) on a 120 s sweep: worse than one window of half the
    record, because the short windows hold the slower responses' transients."""
    band = (0.3, 10.0)
    sig = make_frequency_signal("chirp", math.radians(0.2), band, duration=120.0)
    t, u, r = _fly_linear(cook_f104, sig, sig.end + 2.0)
    om = analysis_grid(band)
    Hd = linear_frequency_response(cook_f104, "eta", ["q"], om, DT)[0]
    errs = {}
    for comp in (False, True):
        H, coh = estimate(t, u, r["q"][::EVERY], om, composite=comp)
        errs[comp] = cost(20 * np.log10(np.abs(H[0] / Hd)), np.degrees(np.angle(H[0] / Hd)), coh[0])
    assert errs[False] < errs[True]


def test_multisine_estimate_at_its_lines(cook_f104):
    from linval.validation.spectra import estimate_multisine

    sig = make_frequency_signal("multisine", math.radians(0.2), (0.5, 10.0), duration=120.0)
    assert sig.omegas[0] == pytest.approx(0.5) and sig.omegas[-1] <= 10.0 * 1.05
    t, u, r = _fly_linear(cook_f104, sig, sig.end + 1.0)
    om, H, coh = estimate_multisine(t, u, np.array([r["q"][::EVERY], r["w"][::EVERY]]), sig)
    Hd = linear_frequency_response(cook_f104, "eta", ["q", "w"], om, DT)
    # periodic steady state after the first period, but for the phugoid's slow transient
    # (0.15 rad/s, ζω ≈ 0.017 /s), which the mean and trend terms mostly absorb
    assert np.max(np.abs(20 * np.log10(np.abs(H / Hd)))) < 0.1
    assert np.max(np.abs(np.degrees(np.angle(H / Hd)))) < 0.5
    assert coh.min() > 0.99


def test_sinestream_estimate_is_exact_in_steady_state(cook_f104):
    sig = Sinestream(
        math.radians(0.2), start=1.0, omegas=(0.5, 2.0, 6.0), cycles=12, settle=8, min_time=0.0
    )
    t, u, r = _fly_linear(cook_f104, sig, sig.end + 1.0)
    om, H, coh = estimate_sinestream(t, u, np.array([r["q"][::EVERY]]), sig)
    Hd = linear_frequency_response(cook_f104, "eta", ["q"], om, DT)
    # what is left is the phugoid's transient (0.15 rad/s, ζω ≈ 0.017 /s: it outlasts any
    # settling time), seen through the fit's mean and trend terms: measured 0.3-0.45 %
    assert_allclose(np.abs(H / Hd), 1.0, atol=1e-2)
    assert np.max(np.abs(np.angle(H / Hd))) < math.radians(0.5)
    assert coh.min() > 0.99
