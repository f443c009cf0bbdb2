"""The Validator's bookkeeping (linval.validation.validator) without a flight."""

import pytest

from linval.validation.validator import Validator, manoeuvre_from_spec


def test_resolved_tolerance_is_kept_per_set_inputs_and_timing_and_equals_a_fresh_one():
    """The validator keeps a tolerance resolved for a manoeuvre; what it keeps is what a
    fresh resolution gives, for a shipped name, a set object and a table, and another
    manoeuvre timing or another table content resolves again."""
    from linval.judge.sets import TOLERANCE_SETS, get_tolerance
    from linval.validation.validator import effective_tolerance

    v = Validator()
    table = {"name": "mine", "based_on": "part60", "channels": {"q": {"peak_deg": 1.0}}}
    early = manoeuvre_from_spec(
        {"input": "eta", "shape": "doublet", "amplitude": 0.01, "start": 1.0}, 20.0
    )
    late = manoeuvre_from_spec(
        {"input": "eta", "shape": "doublet", "amplitude": 0.02, "start": 3.0}, 20.0
    )
    thr = manoeuvre_from_spec(
        {"input": "epsilon", "shape": "step", "amplitude": 0.01, "start": 1.0}, 20.0
    )
    for spec in ("part60", None, TOLERANCE_SETS["linval"], table):
        for m in (early, late, thr):
            got = v._tolerance(spec, set(m.inputs), m)
            assert got == effective_tolerance(get_tolerance(spec), set(m.inputs), m)
            assert v._tolerance(spec, set(m.inputs), m) is got  # kept
    p60 = [v._tolerance("part60", set(m.inputs), m) for m in (early, late, thr)]
    assert (p60[0].channels["q"].t_on, p60[1].channels["q"].t_on) == (1.0, 3.0)  # timed
    assert set(p60[2].channels) != set(p60[0].channels)  # the power-change test
    other = {**table, "channels": {"q": {"peak_deg": 2.0}}}
    assert v._tolerance(other, {"eta"}, early).channels["q"].peak == pytest.approx(
        2 * v._tolerance(table, {"eta"}, early).channels["q"].peak
    )
