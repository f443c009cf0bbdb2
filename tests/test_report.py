"""Reports: interpolated validity limits, slopes, poles; the PDF's pages and text; figures that
are not blank; determinism; the command on a real store."""

from __future__ import annotations

import json
import math

import matplotlib
import matplotlib.image as mpimg
import numpy as np
import pytest
from numpy.testing import assert_allclose

from linval.campaign import ResultStore
from linval.judge.compare import compare
from linval.judge.tolerance import TOLERANCE_SETS
from linval.report import figures as F
from linval.report.pdf import load_store, write_report
from linval.response import CHANNEL_UNITS, Response
from linval.units import DEG

pypdf = pytest.importorskip("pypdf")

#: A figure that is not blank: grey-level standard deviation and distinct colours (axes, text,
#: grid and at least two line colours). A white page has std 0 and one colour.
MIN_STD = 0.02
MIN_COLOURS = 8

# -- the synthetic store ---------------------------------------------------------------------
#: Short period of the synthetic aircraft [1/s] and the quadratic error coefficient of q
#: [rad/s per rad²]: q's peak error is Q2 · a², so its part60 limit (2 deg/s) is
#: sqrt(2 deg/s / Q2) — an independent reference for the interpolated validity limit.
SP = complex(-1.2, 3.8)
Q2 = 60.0
CHANNELS = ("u", "alpha", "q", "theta", "h", "gamma", "tau", "az")
SCALE = {
    "u": 20.0,
    "alpha": 1.0,
    "q": 3.0,
    "theta": 1.0,
    "h": 500.0,
    "gamma": 0.8,
    "tau": 5000.0,
    "az": 60.0,
}


#: Peak bounds on every channel, each on its own (no Part 60 alternatives): the report's
#: machinery is tested here, not the rules (tests/test_verdict.py).
PEAK_BOUNDS = {
    "name": "part60",
    "channels": {
        "q": {"peak_deg": 2.0},
        "theta": {"peak_deg": 1.5},
        "alpha": {"peak_deg": 1.5},
        "gamma": {"peak_deg": 1.5},
        "az": {"peak": 0.1 * 32.174},
        "u": {"peak": 3 * 1.6878099},
        "h": {"peak": 100.0},
        "tau": {"relative": 0.05},
    },
}


def q_limit() -> float:
    return math.sqrt(TOLERANCE_SETS["part60"].channels["q"].peak / Q2)


def _responses(a: float, dt: float = 0.05, duration: float = 20.0):
    t = np.arange(0.0, duration + dt / 2, dt)
    s = np.clip(t - 1.0, 0.0, None)
    base = np.exp(SP.real * s) * np.sin(SP.imag * s) * (t > 1.0)
    shape = (1 - np.exp(-0.3 * s)) * (t > 1.0)  # slow, even-order nonlinear drift
    lin, nl = [], []
    for ch in CHANNELS:
        y = SCALE[ch] * a * base
        k = Q2 / 3.0 if ch == "q" else 0.01 * SCALE[ch]
        lin.append(y)
        nl.append(y + k * a * a * (3.0 * shape if ch == "q" else shape))
    eta = a * (((t >= 1) & (t < 2)).astype(float) - ((t >= 2) & (t < 3)).astype(float))
    units = tuple(CHANNEL_UNITS[c] for c in CHANNELS)
    return (
        t,
        Response(t, np.vstack([*nl, eta]), (*CHANNELS, "eta"), (*units, "rad"), "jsbsim"),
        Response(t, np.vstack(lin), CHANNELS, units, "linear"),
    )


def _record(case_id, aircraft, cond_name, cond, a):
    t, nl, lin = _responses(a)
    c = compare(
        nl,
        lin,
        channels=CHANNELS,
        tolerance=PEAK_BOUNDS,
        linear_poles=[("short period", SP)],
        free_from=3.0,
    )
    summary = {
        "pass": c.passed,
        "k_tau": 8000.0,
        "T_tau": 0.5,
        "V0": 740.0,
        "alpha_e_deg": 0.75,
        "theta_e_deg": 0.75,
        "elevator_e_deg": -0.7,
        "throttle_e": 0.6,
        "engine_fit_percent": 99.0,
        "mode.short_period.wn": abs(SP),
        "mode.short_period.zeta": -SP.real / abs(SP),
        "mode.phugoid.wn": 0.07,
        "mode.phugoid.zeta": 0.08,
        "mode.engine.wn": 2.0,
        "mode.engine.zeta": None,
    }
    worst, wm = None, -1.0
    for r in c.channels:
        m = r.metrics
        summary[f"{m.name}.peak_error"] = m.peak_error
        summary[f"{m.name}.pass"] = r.passed
        if r.tolerance is None:  # thrust under an elevator input: not judged
            continue
        margin = r.tolerance.margin(m)
        summary[f"{m.name}.margin"] = margin
        if margin > wm:
            worst, wm = m.name, margin
    summary.update(worst_channel=worst, worst_margin=wm)
    names, units, rows = [], [], []
    for ch in CHANNELS:
        for tag, resp in (("nonlinear", nl), ("linear", lin)):
            names.append(f"{tag}.{ch}")
            units.append(resp.unit(ch))
            rows.append(resp[ch])
    names.append("input.eta")
    units.append("rad")
    rows.append(nl["eta"])
    payload = {
        "time": t,
        "values": np.array(rows),
        "names": names,
        "units": units,
        "source": "case",
        "meta": {},
    }
    return {
        "case_id": case_id,
        "case": _case(aircraft, cond, a),
        "status": "ok",
        "labels": {
            "condition_name": cond_name,
            "manoeuvre_name": "elevator_doublet",
            "tolerance_name": "part60",
        },
        "summary": summary,
        "error": None,
        "histories_payload": payload,
    }


def _case(aircraft, cond, a):
    return {
        "kind": "validate",
        "aircraft": aircraft,
        "condition": {
            "altitude_ft": cond[0],
            "mach": cond[1],
            "kcas": None,
            "ktas": None,
            "gamma_deg": 0.0,
            "gear": "up",
            "flaps": 0.0,
            "fuel_freeze": True,
        },
        "manoeuvre": {
            "input": "eta",
            "shape": "doublet",
            "amplitude": a,
            "start": 1.0,
            "width": 1.0,
        },
        "duration": 20.0,
        "dt": None,
        "tolerance": "part60",
        "sweep": None,
    }


FAILED_REASON = "TrimError: JSBSim could not trim A4 M0.95 45000 ft (trim mode 0)"
STALL_REASON = "stall at t = 4.20 s: alpha 18.3 deg beyond the stall warning"


def synthetic_store(
    root,
    conditions=(("a4_mid", (15000.0, 0.7)), ("a4_high", (25000.0, 0.8))),
    amplitudes_deg=(0.5, 1.0, 2.0, 4.0),
    failed=True,
):
    """A store written with the store's own writers; metrics from linval.compare."""
    store = ResultStore(root)
    store.prepare()
    ids = []
    for name, cond in conditions:
        for k, amp in enumerate(amplitudes_deg):
            for sign in (1, -1):
                cid = f"{name[:8]:<8}{k:02d}{'p' if sign > 0 else 'n'}".replace(" ", "x")
                store.write_record(_record(cid, "A4", name, cond, sign * amp * DEG))
                ids.append(cid)
    if failed:
        stall = _record("zzstall00000001", "A4", conditions[0][0], conditions[0][1], 6.0 * DEG)
        stall.update(status="out-of-envelope", error=STALL_REASON)
        store.write_record(stall)
        ids.append("zzstall00000001")
        store.write_record(
            {
                "case_id": "zzfailed0000001",
                "case": _case("A4", (45000.0, 0.95), 0.5 * DEG),
                "labels": {"condition_name": "a4_edge", "manoeuvre_name": "elevator_doublet"},
                "status": "failed",
                "summary": {"error_type": "TrimError"},
                "error": FAILED_REASON,
            }
        )
        ids.append("zzfailed0000001")
    store.compact(ids)
    store.write_manifest(
        {
            "linval": "0.1.0",
            "jsbsim": "1.3.3",
            "python": "3.11",
            "campaign": {
                "name": "synthetic",
                "cases": len(ids),
                "runner": "linval.campaign.cases:run_case",
            },
            "aircraft": {"A4": {"sha256": "ab" * 32, "files": 1, "paths": []}},
        }
    )
    store.write_text(
        "campaign.toml",
        '[campaign]\nname = "synthetic"\n'
        'description = "made-up responses with a known quadratic error"\n',
    )
    return store, ids


def assert_not_blank(path):
    img = mpimg.imread(path)[..., :3]
    grey = img.mean(axis=2)
    rgb = (img * 255).astype(np.uint32)
    colours = np.unique((rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2])
    assert grey.std() > MIN_STD, f"{path}: nearly uniform (std {grey.std():.4f})"
    assert len(colours) >= MIN_COLOURS, f"{path}: only {len(colours)} colours"
    # ink on both halves of the picture (nothing collapsed into one corner)
    h, w = grey.shape
    for part in (grey[:, : w // 2], grey[:, w // 2 :], grey[: h // 2], grey[h // 2 :]):
        assert (part < 0.9).mean() > 0.002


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


# -- the report of a synthetic store (no JSBSim) -----------------------------------------------
@pytest.fixture(scope="module")
def report(tmp_path_factory):
    root = tmp_path_factory.mktemp("store")
    store, ids = synthetic_store(root, amplitudes_deg=(0.5, 1.0, 2.0))
    before = dict(matplotlib.rcParams)
    rep = write_report(root, png_dir=root / "png", models=False, date="2026-01-02")
    after = dict(matplotlib.rcParams)
    return store, ids, rep, before, after


def _pages_text(path):
    return [p.extract_text() for p in pypdf.PdfReader(path).pages]


def test_pdf_has_title_summary_failures_and_condition_pages(report):
    _store, ids, rep, *_ = report
    pages = _pages_text(rep.pdf)
    assert len(pages) == rep.pages
    # title, summary, failures, campaign; per condition (2, plus the failed a4_edge):
    # text, pole map, amplitude sweep, two worst cases — a4_edge has only its text page
    # (no trim, no histories) and the stored-mode pole map from its (empty) summary: none.
    assert rep.conditions == 3
    assert rep.pages == 4 + 2 * 5 + 1
    assert "linval validation report: synthetic" in pages[0]
    assert "2026-01-02" in pages[0] and "1.3.3" in pages[0] and "ab" * 32 in pages[0]
    summary = pages[1]
    for cid in ids:
        assert cid in summary
    assert f"{len(ids)} cases" in summary
    assert "zzfailed0000001" in pages[2] and "could not trim" in pages[2]
    assert "zzstall00000001" in pages[2] and "stall at t = 4.20 s" in pages[2]
    assert "out-of-envelope" in summary
    cond_pages = [i for i, p in enumerate(pages) if "a4_mid (15000 ft, M0.70)" in p]
    assert cond_pages, "no page for condition a4_mid"
    assert "Modes estimated from JSBSim" in pages[cond_pages[0]]


def test_rc_params_are_left_as_they_were(report):
    *_, before, after = report
    assert before == after


def test_every_png_is_not_blank(report):
    _store, _ids, rep, *_ = report
    names = sorted(p.name for p in rep.pngs)
    assert "campaign_limits.png" in names
    assert sum(n.endswith("_amplitude.png") for n in names) == 2
    assert sum(n.endswith("_poles.png") for n in names) == 2
    assert sum(n.startswith("case_") for n in names) == 4
    for p in rep.pngs:
        assert_not_blank(p)


def test_limit_is_the_largest_amplitude_flown_below_the_quadratic_error_law(report):
    from linval.report.pdf import limit_entries
    from linval.report.stored import group_conditions

    store, *_ = report
    _s, rows, records, _m = load_store(store.root)
    entries = {e.condition: e for e in limit_entries(group_conditions(rows, records))}
    # q's error is Q2 a² (up to the free-response shape's peak, which is 1 by construction),
    # and q is the first channel to fail: its part60 limit is sqrt(2 deg/s / Q2), 1.38°,
    # between the 1° flown (the limit, read off the amplitudes) and the 2° that fails.
    e = entries["a4_mid"]
    assert e.channel == "q" and e.bound == "within"
    assert_allclose(e.limit, 1.0 * DEG, rtol=1e-12)
    assert 1.0 * DEG < q_limit() < 2.0 * DEG
    assert entries["a4_edge"].limit is None


def test_same_results_give_the_same_pdf(tmp_path):
    synthetic_store(
        tmp_path / "s",
        conditions=(("a4_mid", (15000.0, 0.7)),),
        amplitudes_deg=(0.5, 2.0),
        failed=False,
    )
    one = write_report(tmp_path / "s", tmp_path / "one.pdf", models=False, worst=1)
    two = write_report(tmp_path / "s", tmp_path / "two.pdf", models=False, worst=1)
    assert one.pages == two.pages == 4 + 4  # title, summary, failures, limits; condition
    assert one.pdf.read_bytes() == two.pdf.read_bytes()
    assert b"CreationDate" not in one.pdf.read_bytes()


def test_report_of_a_store_that_is_not_one_says_what_to_give(tmp_path):
    from linval.errors import LinvalError

    with pytest.raises(LinvalError, match="not a linval results directory"):
        write_report(tmp_path)


# -- real JSBSim -----------------------------------------------------------------------------
A4 = {
    "altitude_ft": 15000.0,
    "mach": 0.7,
    "kcas": None,
    "ktas": None,
    "gamma_deg": 0.0,
    "gear": "up",
    "flaps": 0.0,
    "fuel_freeze": True,
}


@pytest.mark.jsbsim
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


@pytest.mark.jsbsim
def test_report_command_on_a_real_store_rebuilds_the_same_model(tmp_path, capsys):
    """Two real A4 cases and one that cannot trim, through the campaign's worker and store;
    ``linval report`` then shows the model the run stored."""
    from linval.campaign.worker import execute_case
    from linval.cli import main

    store = ResultStore(tmp_path / "store")
    store.prepare()
    ids = []
    for k, amp in enumerate((0.1, 0.3)):
        case = {
            "kind": "validate",
            "aircraft": "A4",
            "condition": A4,
            "manoeuvre": {
                "input": "eta",
                "shape": "doublet",
                "amplitude": amp * DEG,
                "start": 1.0,
                "width": 1.0,
            },
            "duration": 8.0,
            "dt": None,
            "tolerance": "part60",
            "sweep": None,
        }
        ids.append(f"real{k:012d}")
        rec = execute_case(
            ids[-1], case, "linval.campaign.cases:run_case", str(store.histories_dir)
        )
        rec.update(
            case=case, labels={"condition_name": "a4_cruise", "manoeuvre_name": "elevator_doublet"}
        )
        store.write_record(rec)
    bad = {**json.loads(json.dumps(case)), "aircraft": "no_such_aircraft"}
    ids.append("bad000000000000")
    rec = execute_case(ids[-1], bad, "linval.campaign.cases:run_case", str(store.histories_dir))
    rec.update(case=bad, labels={"condition_name": "nowhere"})
    store.write_record(rec)
    store.compact(ids)
    store.write_manifest({"linval": "0.1.0", "campaign": {"name": "real"}})

    pdf, png_dir = tmp_path / "out.pdf", tmp_path / "png"
    assert main(["report", str(store.root), "--pdf", str(pdf), "--png-dir", str(png_dir)]) == 0
    out = capsys.readouterr().out
    pages = _pages_text(pdf)
    assert "pages" in out and len(pages) >= 8
    text = "\n".join(pages)
    assert "bad000000000000" in pages[2]  # listed with its reason, not dropped
    assert "rebuilt model differs" not in text  # bit-identical trim → same k_τ, T_τ, modes
    assert "Augmented model" in text and "epsilon" in text
    assert "as the run built it" in text and "recomputed" not in out  # stored, not re-trimmed
    for p in png_dir.iterdir():
        assert_not_blank(p)


@pytest.mark.jsbsim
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


def test_sweep_cases_report_their_stored_limits(tmp_path):
    """A ``kind = "sweep"`` record carries bisected limits, not histories: the summary, the
    condition page and the limit chart use them as stored."""
    from linval.report.pdf import limit_entries
    from linval.report.stored import group_conditions

    store, ids = synthetic_store(
        tmp_path / "s",
        conditions=(("a4_mid", (15000.0, 0.7)),),
        amplitudes_deg=(0.5,),
        failed=False,
    )
    case = {
        **_case("A4", (15000.0, 0.7), None),
        "kind": "sweep",
        "sweep": {"amplitudes": {"min": 0.001, "max": 0.08, "n": 6}},
    }
    case["manoeuvre"] = {**case["manoeuvre"], "amplitude": None}
    lim = 1.234 * DEG
    summary = {
        "q.validity_limit": lim,
        "q.limit_bound": "within/within",
        "q.slope": 1.97,
        "u.validity_limit": 2 * lim,
        "u.limit_bound": "within/above",
        "u.slope": 2.01,
        "validity_limit": lim,
        "k_tau": 8000.0,
        "T_tau": 0.5,
        "V0": 740.0,
        "alpha_e_deg": 0.75,
        "theta_e_deg": 0.75,
        "elevator_e_deg": -0.7,
        "throttle_e": 0.6,
        "engine_fit_percent": 99.0,
    }
    store.write_record(
        {
            "case_id": "sweep0000000001",
            "case": case,
            "status": "ok",
            "labels": {"condition_name": "a4_mid", "manoeuvre_name": "doublet_sweep"},
            "summary": summary,
            "error": None,
        }
    )
    store.compact([*ids, "sweep0000000001"])
    rep = write_report(store.root, models=False, worst=0)
    text = "\n".join(_pages_text(rep.pdf))
    assert "limit 1.23°" in text  # the summary row of the sweep
    assert "slope 1.97" in text  # the condition page lists each channel's limit and slope
    _s, rows, records, _m = load_store(store.root)
    sweep = [
        e for e in limit_entries(group_conditions(rows, records)) if e.manoeuvre == "doublet_sweep"
    ]
    assert len(sweep) == 1 and sweep[0].channel == "q"
    assert_allclose(sweep[0].limit, lim, rtol=1e-12)
