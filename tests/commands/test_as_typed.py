"""The command line as people type it (issue 29, item 5): mistakes are named where they are
made, nothing is guessed from a prefix, and every output writes amplitudes and numbers the
same way. No JSBSim: parses, fakes and the text renderers only."""

from __future__ import annotations

import json
import math

import pytest

from linval.cli import build_parser, main
from tests.helpers.cli import _one_line_error

CONDITION = ["A4", "--altitude", "15000", "--mach", "0.7"]


def _subparsers():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.choices and isinstance(a.choices, dict))
    return parser, sub.choices


def test_an_unknown_option_names_the_subcommand_and_its_help(capsys):
    err = _one_line_error(capsys, ["sweep", *CONDITION, "--bogus"])
    assert err == (
        "linval sweep: error: unrecognized argument --bogus; see 'linval sweep --help'"
    ), err
    # before the required arguments are complained about
    err = _one_line_error(capsys, ["sweep", "--bogus"])
    assert err.startswith("linval sweep: error: unrecognized argument --bogus"), err


def test_a_misspelled_option_is_named_with_the_closest_valid_one(capsys):
    err = _one_line_error(capsys, ["validate", *CONDITION, "--amplitdue", "0.5deg"])
    assert "unknown option --amplitdue (did you mean --amplitude?)" in err, err
    assert "required" not in err and err.startswith("linval validate: error:"), err
    err = _one_line_error(capsys, ["run", "--example", "quick", "--wokrers", "2"])
    assert "unknown option --wokrers (did you mean --workers?)" in err, err


def test_no_parser_takes_an_option_from_a_prefix(capsys):
    parser, subs = _subparsers()
    assert parser.allow_abbrev is False
    for name, p in subs.items():
        assert p.allow_abbrev is False, name
        table = p._option_string_actions
        for opt in (o for o in table if o.startswith("--") and o[:-1] not in table):
            err = _one_line_error(capsys, [name, opt[:-1]])
            assert opt[:-1] in err and err.startswith(f"{p.prog}: error:"), (name, opt, err)
            if len(opt) > 5:  # long enough to be told apart: named with a valid option
                assert f"unknown option {opt[:-1]} (did you mean --" in err, (name, opt, err)
    err = _one_line_error(capsys, ["validate", "A4", "--altitud", "15000", "--mach", "0.7"])
    assert "unknown option --altitud (did you mean --altitude?)" in err, err


@pytest.mark.parametrize("cmd", ["validate", "freq"])
def test_a_negative_amplitude_needs_no_equals_sign(cmd):
    parser = build_parser()
    flag = "--amplitude" if cmd == "validate" else "--amplitudes"
    for argv in ([flag, "-0.5deg"], [f"{flag}=-0.5deg"], [flag, "-.5deg"]):
        extra = ["--input", "elevator"] if cmd == "freq" else []
        args = parser.parse_args([cmd, *CONDITION, *argv, "--gamma", "-3", *extra])
        assert getattr(args, flag[2:]) in ("-0.5deg", "-.5deg"), argv
        assert args.gamma == -3.0


def test_sweep_with_validate_s_amplitude_says_what_sweep_takes(capsys):
    err = _one_line_error(capsys, ["sweep", *CONDITION, "--amplitude", "0.5deg"])
    assert err.startswith("linval sweep: error: --amplitude"), err
    assert "--max 0.5deg" in err and "--min" in err, err
    err = _one_line_error(capsys, ["sweep", *CONDITION, "--amplitude", "-0.5deg"])
    assert "--max 0.5deg" in err, err


def test_status_writes_amplitudes_in_degrees_and_percent():
    from linval.commands.run import _describe

    def rec(inp, amp):
        return {
            "case": {"aircraft": "A4", "manoeuvre": {"input": inp, "amplitude": amp}},
            "labels": {"condition_name": "cruise", "manoeuvre_name": "m", "tolerance_name": "x"},
        }

    assert _describe(rec("eta", math.radians(0.5))) == "A4 cruise m 0.5 deg x"
    assert _describe(rec("zeta", math.radians(-2.0))) == "A4 cruise m -2 deg x"
    assert _describe(rec("epsilon", 0.02)) == "A4 cruise m 2 % x"


def test_validate_and_sweep_write_throttle_amplitudes_in_percent():
    from linval.report.text import case_amplitude, format_amplitude

    assert case_amplitude({"input": "throttle", "amplitude": 0.02}) == "2 %"
    assert case_amplitude({"input": "elevator", "amplitude": math.radians(0.5)}) == "0.5 deg"
    assert format_amplitude(-0.005, "epsilon") == "-0.5 %"


def test_a_bad_aircraft_path_environment_entry_is_warned_about(
    capsys, monkeypatch, tmp_path, no_user_aircraft
):
    missing = tmp_path / "nope"
    monkeypatch.setenv("LINVAL_AIRCRAFT_PATH", f"{missing}:{tmp_path}")
    assert main(["aircraft", "--json"]) == 0
    cap = capsys.readouterr()
    json.loads(cap.out)  # still pure JSON: the warning is on stderr
    warnings = [ln for ln in cap.err.splitlines() if "warning" in ln]
    assert len(warnings) == 1, cap.err
    assert warnings[0].startswith("linval aircraft: warning: $LINVAL_AIRCRAFT_PATH entry")
    assert str(missing) in warnings[0] and "not a directory" in warnings[0]


def test_aircraft_check_keeps_the_whole_reason(capsys, monkeypatch, no_user_aircraft):
    """A model's load failure says what to do at its end: neither the JSON nor the table cut
    it; JSBSim's chatter while loading stays off the JSON document."""
    from linval.errors import AircraftError
    from linval.nonlinear import session

    why = "aircraft 'x' would abort the process: " + "a long reason " * 30 + "— do THIS"

    class Refused:
        def __init__(self, name):
            print("JSBSim noise on stdout")
            raise AircraftError(why)

    monkeypatch.setattr(session, "Session", Refused)
    assert main(["aircraft", "--check", "--json"]) == 0
    cap = capsys.readouterr()
    rows = json.loads(cap.out)
    assert rows and all(r["loads"] == why for r in rows)
    assert "JSBSim noise" in cap.err
    assert main(["aircraft", "--check"]) == 0
    out = capsys.readouterr().out
    assert out.count(why) == len(rows), out[:2000]


def test_a_positive_only_sweep_says_not_flown_for_the_other_sign():
    from linval.report.text import format_sweep
    from linval.validation.sweep import SweepPoint, SweepResult, ValidityLimit

    amps = [math.radians(a) for a in (0.1, 0.5, 2.0)]
    points = tuple(SweepPoint(a, {"q": a * a}, {"q": a}, {"q": 1.0}, {"q": True}) for a in amps)
    res = SweepResult(
        input="eta",
        unit="rad",
        channels=("q",),
        points=points,
        limits={"q": ValidityLimit("q", amps[-1], None, "above", "none")},
        slope={"q": 2.0},
        slope_relative={"q": 1.0},
        tolerance="part60",
        slope_even={"q": math.nan},
    )
    row = next(ln for ln in format_sweep(res, "A4").splitlines() if ln.startswith("q "))
    assert "not flown" in row and "not judged" not in row and "nan" not in row, row
    assert ">= 2 deg" in row, row


def test_linearize_prints_numerical_noise_as_zero():
    from linval.commands.linearize import model_lines

    out = {
        "states": ["u", "h"],
        "inputs": ["eta"],
        "units": {"u": "ft/s", "h": "ft", "eta": "rad"},
        "A": [[-0.0123, -2.6e-29], [-0.0, 3.4e-14]],  # the h row is all noise but one 0
        "B": [[5.0], [-0.0]],
        "modes": [
            {
                "name": "speed",
                "eigenvalues": [[-0.0123, 0.0]],
                "wn": 0.0123,
                "zeta": None,
                "period": None,
            },
            {
                "name": "height",
                "eigenvalues": [[-2.6e-29, 0.0]],
                "wn": 2.6e-29,
                "zeta": None,
                "period": None,
            },
        ],
    }
    text = "\n".join(model_lines(out, 5, "Model"))
    assert "e-29" not in text and " -0 " not in text and not text.rstrip().endswith("-0"), text
    assert "-0.0123" in text and "3.4e-14" in text  # a row's largest entry is kept
    assert "height          0 " in text, text


def test_the_typing_examples_of_docs_inputs_md(capsys):
    from tests.helpers import ROOT

    text = (ROOT / "docs" / "inputs.md").read_text().split("## Typing options", 1)[1]
    lines = [ln.strip() for ln in text.splitlines() if ln.startswith("    ")]
    pairs = list(zip(lines[::2], lines[1::2], strict=True))
    assert len(pairs) >= 3
    for command, shown in pairs:
        assert command.startswith("$ linval "), command
        assert _one_line_error(capsys, command.split()[2:]) == shown
