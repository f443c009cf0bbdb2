"""The report renders stored values only (issue 27 item 4).

* the validity limit is the sweep's, read off the stored margins — where the report's old
  definition differed (a channel failing at the smallest amplitude, one sign flown further);
* a run stores each condition's model (``conditions.parquet``) and each case's mode
  estimates (summary columns), reruns give the same bytes, and ``linval report`` of such a
  store runs with JSBSim blocked and imports nothing of the JSBSim side;
* a store written before (no stored models) still reports, recomputing its conditions and
  saying so once, with the same pages.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from linval.campaign.conditions import CONDITION_SCHEMA, ConditionModels, condition_key
from linval.judge.compare import compare
from linval.judge.limits import grid_bracket, limit_bound, limit_from_margins, side_limit
from linval.response import CHANNEL_UNITS, Response
from linval.units import DEG

pypdf = pytest.importorskip("pypdf")

REPO = Path(__file__).resolve().parents[2]


# -- the one definition of a validity limit -----------------------------------------------------
def test_grid_limit_is_the_largest_passing_magnitude_below_the_first_failure():
    assert grid_bracket([]) == ("none", -1)
    assert grid_bracket([math.nan, 0.5]) == ("none", -1)  # not judged at the smallest
    assert grid_bracket([0.2, 0.9]) == ("above", 1)
    assert grid_bracket([1.5, 0.2]) == ("below", 0)
    assert grid_bracket([0.2, math.nan, 3.0]) == ("within", 1)  # NaN above the smallest fails
    assert side_limit([0.1, 0.2, 0.4], [0.3, 0.8, 1.2]) == (0.2, "within")
    assert side_limit([0.1, 0.2], [1.1, 0.5]) == (None, "below")
    assert limit_bound(["above", "none"], 0.2) == "above"  # one sign flown: its bound
    assert limit_bound(["below", "none"], None) == "below"
    assert limit_bound(["within", "above"], 0.2) == "within"


#: A synthetic aircraft: q's error grows like Q2 a² (every other channel's is negligible).
SP = complex(-1.2, 3.8)
CHANNELS = ("q", "theta")
BOUNDS = {"name": "part60", "channels": {"q": {"peak_deg": 2.0}, "theta": {"peak_deg": 1.5}}}


def _comparison(a: float, q2: float):
    t = np.arange(0.0, 10.0 + 0.025, 0.05)
    s = np.clip(t - 1.0, 0.0, None)
    base = np.exp(SP.real * s) * np.sin(SP.imag * s) * (t > 1.0)
    drift = (1 - np.exp(-0.3 * s)) * (t > 1.0)
    lin = np.vstack([3.0 * a * base, a * base])
    nl = lin + np.vstack([q2 * a * a * drift, 1e-4 * a * a * drift])
    units = tuple(CHANNEL_UNITS[c] for c in CHANNELS)
    return compare(
        Response(t, nl, CHANNELS, units, "jsbsim"),
        Response(t, lin, CHANNELS, units, "linear"),
        channels=CHANNELS,
        tolerance=BOUNDS,
    )


def _rows(amps, q2):
    """Summary rows as a campaign stores them (ChannelResult.summary_fields)."""
    rows = []
    for k, a in enumerate(amps):
        c = _comparison(a, q2)
        row = {"case_id": f"c{k:03d}", "kind": "validate", "status": "ok"}
        row.update({"manoeuvre.amplitude": a, "manoeuvre.input": "eta"})
        row.update({"manoeuvre_name": "doublet", "tolerance": "part60"})
        for ch in c.channels:
            row[f"{ch.name}.peak_error"] = ch.metrics.peak_error
            row.update(ch.summary_fields())
        rows.append(row)
    return rows


@pytest.mark.parametrize(
    "amps_deg, q2, expect",
    [
        # q fails even at the smallest amplitude: the report used to say "< 0.5°" with the
        # smallest amplitude as its value; the sweep has no value
        ((0.5, -0.5, 1.0, -1.0, 2.0, -2.0), 2000.0, (None, "below")),
        # the negative side flown only to 1°: the report pooled the signs (≥ 2°)
        ((0.5, 1.0, -1.0, 2.0), 1.0, (1.0 * DEG, "above")),
        # a crossing between 1° and 2°: the report interpolated it (1.38°), the sweep reads
        # the largest amplitude that passes
        ((0.5, -0.5, 1.0, -1.0, 2.0, -2.0), 60.0, (1.0 * DEG, "within")),
    ],
)
def test_the_report_limit_is_the_sweeps_from_the_stored_margins(amps_deg, q2, expect):
    from linval.report.amplitude import channel_limits, limit_entries
    from linval.report.stored import ConditionGroup
    from linval.validation.sweep import sweep

    amps = [a * DEG for a in amps_deg]
    res = sweep(
        lambda a: _comparison(a, q2), amps, channels=CHANNELS, tolerance=BOUNDS, refine=False
    )
    rows = _rows(amps, q2)
    limits = channel_limits(rows, CHANNELS)
    for ch in CHANNELS:
        lim = res.limits[ch]
        bound = limit_bound((lim.bound_positive, lim.bound_negative), lim.limit)
        assert limits[ch] == (lim.limit, bound), ch
    assert limits["q"][1] == expect[1]
    if expect[0] is None:
        assert limits["q"][0] is None
    else:
        np.testing.assert_allclose(limits["q"][0], expect[0], rtol=1e-12)
    cond = ConditionGroup("k", "A4", "cruise", {"altitude_ft": 15000.0, "mach": 0.7})
    cond.rows = rows
    (entry,) = limit_entries([cond])
    assert (entry.bound, entry.channel) == (expect[1], None if expect[1] == "above" else "q")
    if expect[0] is None:
        assert entry.limit is None and entry.note == "< 0.5°, the smallest amplitude flown"


def test_a_flight_that_left_the_envelope_fails_at_its_amplitude():
    from linval.report.amplitude import channel_limits

    rows = _rows([0.5 * DEG, 1.0 * DEG], 1.0)
    rows[1]["status"] = "out-of-envelope"
    assert channel_limits(rows, ["q"])["q"] == (0.5 * DEG, "within")
    assert limit_from_margins([0.5 * DEG, 1.0 * DEG], [0.2, math.inf]) == (0.5 * DEG, "within")


def test_the_largest_model_of_a_condition_is_stored_once():
    def rec(cid, states, aircraft="A4"):
        payload = {"states": states, "inputs": ["eta"], "outputs": states, "modes": []}
        return {
            "case_id": cid,
            "case": {"aircraft": aircraft, "condition": {"mach": 0.7}},
            "labels": {"condition_name": "cruise"},
            "condition_model": json.dumps(payload, sort_keys=True),
        }

    models = ConditionModels()
    for r in (rec("a", ["u", "w"]), rec("b", ["u", "w", "v"]), rec("c", ["u", "w", "p"])):
        models.add(r)
    models.add(rec("d", ["u"], aircraft="B747"))
    models.add({"case_id": "e", "case": {"aircraft": "x", "condition": {}}})  # no model
    rows = models.rows()
    assert {r["case_id"] for r in rows} == {"b", "d"}  # the most states, the first of a tie
    assert [r["condition_key"] for r in rows] == sorted(r["condition_key"] for r in rows)
    a4 = next(r for r in rows if r["aircraft"] == "A4")
    assert a4["condition_key"] == condition_key("A4", {"mach": 0.7})
    assert a4["states"] == ["u", "w", "v"] and a4["condition"] == '{"mach": 0.7}'
    assert models.table().schema == CONDITION_SCHEMA
