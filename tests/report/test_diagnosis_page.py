"""The report's "Diagnoses" page (linval.report.pages.diagnosis_lines): every decomposed case
whose diagnosis says more than holds, passed or not, with each such channel's evidence."""

from linval.report.pages import diagnosis_lines


def row(case_id, diagnosis, whole, **channels):
    r = {
        "case_id": case_id,
        "aircraft": "F80C",
        "condition_name": "kink",
        "manoeuvre.input": "epsilon",
        "manoeuvre.shape": "step",
        "manoeuvre.amplitude": 0.005,
        "status": "ok",
        "pass": True,
        "diagnosis": diagnosis,
        "diagnosis_whole": whole,
    }
    for ch, (d, dw, ev) in channels.items():
        r[f"{ch}.diagnosis"], r[f"{ch}.diagnosis_whole"], r[f"{ch}.evidence"] = d, dw, ev
    return r


def test_only_cases_that_say_more_than_holds_and_their_channels_words():
    rows = [
        row("a" * 16, "holds", "holds", q=("holds", "holds", "every part small")),
        row(
            "b" * 16,
            "breakpoint",
            "holds",
            w=("breakpoint", "holds", "model part per unit amplitude 11 % → 5.7 % → 2.9 %"),
            u=("holds", "holds", "small"),
        ),
        row("c" * 16, "holds", "model", h=("holds", "model", "linear in a; 5.6 %")),
    ]
    text = "\n".join(x if isinstance(x, str) else x[0] for x in diagnosis_lines(rows))
    assert "a" * 16 not in text  # held everywhere: not listed
    assert f"{'b' * 16}  F80C kink" in text and ": breakpoint" in text
    assert "w: breakpoint (whole record: holds) — model part per unit amplitude 11 %" in text
    assert "u: holds" not in text
    assert (
        ": holds; over the whole record: model" in text and "h: holds (whole record: model)" in text
    )
    assert diagnosis_lines([row("d" * 16, None, None)]) == []  # not decomposed: nothing


def test_a_passing_case_whose_mode_was_not_estimated_has_no_caveat():
    """JSBSim's estimate missing (NaN) while the linear mode is known: nothing to compare."""
    import math
    from types import SimpleNamespace

    from linval.judge.modes import ModeEstimate
    from linval.report.text import caveats

    nan = math.nan
    m = ModeEstimate("phugoid", 0.06, 0.05, nan, nan, 100.0, nan, None)
    off = ModeEstimate("short period", 4.0, 0.3, 4.0, 0.36, 1.6, 1.6, None)
    comparison = SimpleNamespace(modes=(m, off), tolerance=SimpleNamespace(name="part60"))
    r = SimpleNamespace(passed=True, comparison=comparison, decomposition=None)
    (line,) = caveats(r)
    assert "short period ζ differs from the linear model's by 20 %" in line
