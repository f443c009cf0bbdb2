"""Frequency-domain validation against JSBSim: the issue's done-when numbers,
CLI, campaign, pytest check kind and report pages.

The cost J is Tischler & Remple's (linval.validation.frequency); the analysis bands are the
issue's 0.3-10 rad/s for the pitch responses to the elevator and :data:`THROTTLE_BAND` for
speed, height and attitude against the throttle.
"""

from __future__ import annotations

import itertools
import json
import math
import textwrap

import numpy as np
import pytest

from linval.condition import FlightCondition
from linval.validation.frequency import (
    FrequencyCriteria,
    amplitude_study,
    band_width_decades,
    run_frequency,
)
from tests.helpers.frequency import CAMPAIGN

CONDITIONS = {
    "A4": FlightCondition("A4", 15000.0, mach=0.7),
    "737": FlightCondition("737", 30000.0, mach=0.75),
    "cook_f104": FlightCondition("cook_f104", 5000.0, ktas=305.0 / 1.6878099),
}
PITCH_BAND = (0.3, 10.0)
#: The throttle band judged: the phugoid's neighbourhood up to 1 rad/s.
THROTTLE_BAND = (0.03, 1.0)
#: Excitation length for the throttle sweeps [s] where the default (2000 s) is not enough: the
#: 737's phugoid (0.064 rad/s, ζ 0.036) is narrower than the resolution of 1000 s windows, and
#: J of u/ε is 34 at 2000 s, 32 of it the estimator's own error (measured on the linear model's
#: flight); 4000 s halves it.
THROTTLE_DURATION = {"737": 4000.0}
#: The issue's limits: J ≤ 20 over the band, gain within 0.5 dB at the short-period frequency.
J_MAX = 20.0
SP_GAIN_DB = 0.5


#: The costs J docs/validation.md quotes (elevator 0.2°, 0.3-10 rad/s; throttle 0.002,
#: THROTTLE_BAND), reproduced here to 5 %.
DOC_ELEVATOR_J = {
    "A4": {"q": 0.19, "theta": 0.41, "alpha": 0.18, "az": 0.36},
    "737": {"q": 0.14, "theta": 0.26, "alpha": 0.15, "az": 0.16},
    "cook_f104": {"q": 0.13, "theta": 0.35, "alpha": 0.10, "az": 0.11},
}
DOC_THROTTLE_J = {
    "A4": {"u": 3.98, "h": 4.15, "theta": 3.93},
    "737": {"u": 16.20, "h": 15.95, "theta": 15.60},
    "cook_f104": {"u": 0.75, "h": 0.87, "theta": 0.27},
}


@pytest.mark.slow
@pytest.mark.parametrize("aircraft", sorted(CONDITIONS))
def test_small_elevator_sweep_matches_the_linear_bode(validator, aircraft):
    r = run_frequency(
        validator, CONDITIONS[aircraft], "elevator", math.radians(0.2), band=PITCH_BAND
    )
    assert r.event is None
    for out in ("q", "theta", "az", "alpha"):
        x = r.response(out)
        assert x.cost <= J_MAX, (out, x.cost)
        assert x.cost == pytest.approx(DOC_ELEVATOR_J[aircraft][out], rel=0.05, abs=0.01)
        assert abs(x.gain_error_at(r.short_period_wn)) <= SP_GAIN_DB, out
        # the estimator's own share (on the linear model's flight) is a small part of J
        assert x.estimator_cost <= x.cost + 0.5
    assert r.passed


@pytest.mark.slow
@pytest.mark.parametrize("aircraft", sorted(CONDITIONS))
def test_small_throttle_sweep_matches_the_linear_bode(validator, aircraft):
    r = run_frequency(
        validator,
        CONDITIONS[aircraft],
        "throttle",
        0.002,
        band=THROTTLE_BAND,
        duration=THROTTLE_DURATION.get(aircraft),
    )
    assert r.event is None
    for out in ("u", "h", "theta"):
        x = r.response(out)
        assert x.cost <= J_MAX, (out, x.cost, x.estimator_cost)
        assert x.cost == pytest.approx(DOC_THROTTLE_J[aircraft][out], rel=0.05, abs=0.01)


#: Amplitudes of the docs figure [deg] and the costs J it shows (A4, 0.3-10 rad/s).
AMPLITUDES_DEG = (0.2, 0.5, 1.0, 2.0)
DOC_COSTS = {
    "q": [0.19, 0.67, 2.71, 10.96],
    "alpha": [0.18, 0.62, 2.45, 9.62],
    "az": [0.36, 2.01, 9.13, 40.02],
}
DOC_BANDS_Q = [(0.3, 10.0), (0.3, 10.0), (0.3, 3.304), (0.5219, 2.7475)]


@pytest.mark.slow
def test_large_amplitude_raises_j_and_shrinks_the_band(validator):
    """The figure of docs/validation.md: A4 elevator sweeps at 0.2° to 2° (at 4° the aircraft
    leaves the envelope: |q| > 2 rad/s near the short period's resonance)."""
    amps = [math.radians(a) for a in AMPLITUDES_DEG]
    study = amplitude_study(
        validator,
        CONDITIONS["A4"],
        "elevator",
        amps,
        band=PITCH_BAND,
        outputs=("q", "theta", "alpha", "az"),
    )
    for r in study.results:
        assert r.event is None
    for out in ("q", "alpha", "az"):
        J = study.costs(out)
        assert all(b > a for a, b in itertools.pairwise(J)), (out, J)  # grows with amplitude
        assert J[-1] > 10 * J[0], (out, J)
        # the numbers docs/validation.md quotes
        np.testing.assert_allclose(J, DOC_COSTS[out], rtol=0.02)
    widths = {o: [band_width_decades(b) for b in study.bands(o)] for o in ("q", "alpha")}
    for out, w in widths.items():
        assert w[0] == pytest.approx(math.log10(PITCH_BAND[1] / PITCH_BAND[0]))  # whole band
        assert w[-1] < w[0], (out, w)  # shrinks at large amplitude
    for b, doc in zip(study.bands("q"), DOC_BANDS_Q, strict=True):
        assert b == pytest.approx(doc, rel=0.01)


@pytest.mark.slow
def test_freq_cli_json_contract(capsys, tmp_path):
    from linval.cli import main

    png = tmp_path / "bode.png"
    rc = main(
        [
            "freq",
            "A4",
            "--altitude",
            "15000",
            "--mach",
            "0.7",
            "--input",
            "elevator",
            "--amplitude",
            "0.2deg",
            "--band",
            "0.3,10",
            "--json",
            "--png",
            str(png),
        ]
    )
    d = json.loads(capsys.readouterr().out)
    assert rc == 0 and d["pass"] is True
    assert set(d) >= {"case", "responses", "pass"}
    assert [r["output"] for r in d["responses"]] == ["q", "theta", "alpha", "az"]
    for r in d["responses"]:
        assert r["input"] == "eta"
        n = len(r["omega"])
        assert n == 20 and r["omega"][0] == pytest.approx(0.3)
        assert r["omega"][-1] == pytest.approx(10.0)
        for side, keys in (
            ("jsbsim", ("gain_db", "phase_deg", "coherence")),
            ("linear", ("gain_db", "phase_deg")),
        ):
            for k in keys:
                assert len(r[side][k]) == n
        assert r["cost"] <= J_MAX and r["band"] == pytest.approx([0.3, 10.0])
        assert r["pass"] is True
    assert d["case"]["amplitude"] == pytest.approx(math.radians(0.2))
    assert png.stat().st_size > 10_000
    # a failing criterion gives exit 1
    rc = main(
        [
            "freq",
            "A4",
            "--altitude",
            "15000",
            "--mach",
            "0.7",
            "--input",
            "elevator",
            "--amplitude",
            "0.2deg",
            "--band",
            "0.3,10",
            "--max-cost",
            "0.01",
        ]
    )
    out = capsys.readouterr().out
    assert rc == 1 and "FAIL" in out


@pytest.mark.slow
def test_freq_cli_amplitudes(capsys, tmp_path):
    from linval.cli import main

    png = tmp_path / "amp.png"
    rc = main(
        [
            "freq",
            "A4",
            "--altitude",
            "15000",
            "--mach",
            "0.7",
            "--input",
            "elevator",
            "--amplitudes",
            "0.2deg,3deg",
            "--band",
            "1,10",
            "--duration",
            "60",
            "--outputs",
            "q,az",
            "--json",
            "--png",
            str(png),
        ]
    )
    d = json.loads(capsys.readouterr().out)
    assert rc in (0, 1) and d["pass"] is (rc == 0)
    assert d["amplitudes"] == pytest.approx([math.radians(0.2), math.radians(3.0)])
    (small, large) = d["results"]
    for out in range(2):
        assert large["responses"][out]["cost"] > 5 * small["responses"][out]["cost"]
    assert png.stat().st_size > 10_000 and (tmp_path / "amp-cost.png").stat().st_size > 10_000


def test_required_band_fails_a_response_whose_band_is_short(validator):
    crit = FrequencyCriteria(required_band=(1.0, 10.0))
    r = run_frequency(
        validator,
        CONDITIONS["A4"],
        "elevator",
        math.radians(0.2),
        band=(1.0, 10.0),
        duration=60.0,
        outputs=("q",),
        criteria=crit,
    )
    assert r.response("q").band == pytest.approx((1.0, 10.0)) and r.passed
    crit = FrequencyCriteria(required_band=(0.5, 10.0))  # wider than analysed: cannot pass
    r2 = run_frequency(
        validator,
        CONDITIONS["A4"],
        "elevator",
        math.radians(0.2),
        band=(1.0, 10.0),
        duration=60.0,
        outputs=("q",),
        criteria=crit,
    )
    assert not r2.passed
    np.testing.assert_allclose(r2.response("q").gain_db, r.response("q").gain_db)


@pytest.mark.slow
def test_frequency_campaign_stores_j_and_band_and_reports_them(tmp_path, validator):
    import pandas as pd

    from linval.campaign import load_campaign, run_campaign
    from linval.report.pdf import write_report

    path = tmp_path / "freq.toml"
    path.write_text(textwrap.dedent(CAMPAIGN))
    camp = load_campaign(path)
    assert {c.content["kind"] for c in camp.cases} == {"frequency"}
    res = run_campaign(camp, tmp_path / "out", workers=1, progress=False)
    df = pd.read_parquet(res.summary_path).sort_values("manoeuvre.amplitude")
    assert list(df["status"]) == ["ok", "ok"], df[["status", "error"]]
    # the stored J is what the library computes for the same case
    direct = run_frequency(
        validator, CONDITIONS["A4"], "eta", math.radians(0.2), band=(1.0, 10.0), duration=60.0
    )
    small = df.iloc[0]
    for out in ("q", "theta", "alpha", "az"):
        assert small[f"{out}.cost"] == pytest.approx(direct.response(out).cost, rel=1e-9)
        assert small[f"{out}.band_lo"] == pytest.approx(direct.response(out).band[0])
    assert df.iloc[1]["q.cost"] > df.iloc[0]["q.cost"]
    rep = write_report(res.out_dir, png_dir=tmp_path / "png")
    names = {p.name for p in rep.pngs}
    assert any(n.startswith("freq_") for n in names)
    assert any(n.endswith("_cost_amplitudes.png") for n in names)


@pytest.mark.slow
def test_frequency_sweep_campaign_gives_the_amplitude_limit(tmp_path):
    """A sweep campaign's frequency manoeuvre: one case flies the grid; the limit is the
    largest amplitude up to which every one passes (J ≤ 50 by default)."""
    import pandas as pd

    from linval.campaign import load_campaign, run_campaign

    text = CAMPAIGN.replace('name = "freq"', 'name = "freqsweep"\nkind = "sweep"')
    text = text.replace('amplitudes = { elevator = ["0.2deg", "3deg"] }', "")
    text += '\n[sweep]\namplitudes = { elevator = ["0.2deg", "3deg", "12deg"] }\n'
    path = tmp_path / "sweep.toml"
    path.write_text(textwrap.dedent(text))
    camp = load_campaign(path)
    assert len(camp.cases) == 1 and camp.cases[0].content["kind"] == "frequency"
    res = run_campaign(camp, tmp_path / "out", workers=1, progress=False)
    (row,) = pd.read_parquet(res.summary_path).to_dict("records")
    assert row["status"] == "ok", row.get("error")
    # 0.2° and 3° pass over 1-10 rad/s (J 0.4 and 7.0 for q, the campaign test above);
    # 12° leaves the envelope, so the limit is 3°
    assert row["amplitudes_flown"] == 2
    assert row["q.validity_limit"] == pytest.approx(math.radians(3.0))
    assert row["validity_limit"] == pytest.approx(math.radians(3.0))
    assert row["q.cost_largest"] > row["q.cost_smallest"]


@pytest.mark.slow
def test_pytest_frequency_check_kind(pytester):
    pytester.makefile(
        ".toml",
        linval_freq=textwrap.dedent("""
        [defaults]
        aircraft = "A4"
        altitude = 15000
        mach = 0.7
        kind = "frequency"
        input = "elevator"
        amplitude = "0.2deg"
        band = [1.0, 10.0]
        duration = 60
        outputs = ["q"]

        [[check]]
        name = "small sweep holds"
        max_cost = 20
        require_band = [1.0, 10.0]

        [[check]]
        name = "impossible cost"
        max_cost = 0.0001
    """),
    )
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider")
    result.assert_outcomes(passed=1, failed=1)
    result.stdout.fnmatch_lines(["*linval freq: A4 M0.70 15000 ft, elevator chirp*", "*FAIL*"])


@pytest.mark.slow
@pytest.mark.parametrize("shape", ["multisine", "sinestream"])
def test_other_shapes_agree_with_the_linear_bode(validator, shape):
    """Schroeder multisine and sinestream, each analysed at its own frequencies: on the A4 at
    0.2° J of q/η was 0.20 (multisine) and 0.13 (sinestream) over 1-10 rad/s, the estimator's
    share nil (exact lines, periodic or settled steady state)."""
    r = run_frequency(
        validator,
        CONDITIONS["A4"],
        "elevator",
        math.radians(0.2),
        band=(1.0, 10.0),
        shape=shape,
        duration=120.0,
        outputs=("q", "az"),
    )
    for out in ("q", "az"):
        x = r.response(out)
        assert x.cost <= 0.5, (shape, out, x.cost)
        assert x.estimator_cost <= 0.05, (shape, out, x.estimator_cost)
        assert x.band is not None and x.band[1] == pytest.approx(x.omega[-1])


@pytest.mark.slow
@pytest.mark.parametrize("inp", ["aileron", "rudder"])
def test_lateral_inputs_match_the_linear_bode(inp):
    """The axis is data: a 0.2° aileron or rudder chirp on the 737 is estimated against the
    lateral model, J ≤ 20 over 0.3-10 rad/s and the gain within 0.5 dB at the Dutch roll
    frequency. The rudder is estimated against the command, not the recorded surface: the
    737's yaw damper moves the surface and sits inside the linear rows (against the surface
    the gain was 8-9 dB off with coherence 1)."""
    from linval.validation.validator import Validator

    res = run_frequency(Validator(), CONDITIONS["737"], inp, math.radians(0.2), band=PITCH_BAND)
    assert res.mode_name == "dutch roll" and res.short_period_wn == pytest.approx(2.05, rel=0.05)
    assert [r.output for r in res.responses] == (
        ["p", "phi", "beta", "r"] if inp == "aileron" else ["r", "beta", "p", "phi"]
    )
    for r in res.responses:
        assert r.cost <= J_MAX, r.output
        assert abs(r.gain_error_at(res.short_period_wn)) <= SP_GAIN_DB, r.output
    assert res.passed
