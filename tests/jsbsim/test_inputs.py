"""Inputs checked against the trim (linval.inputs): the throttle lever and elevator
surface travel left there, through every entry point, on JSBSim's A4 and compared with the
trim and elevator map measured here.
"""

from __future__ import annotations

import math
import re
import textwrap

import pytest

from linval import inputs
from linval.errors import InputError
from tests.helpers import ROOT
from tests.helpers.cli import _one_line_error
from tests.helpers.inputs import A4, CAMPAIGN


# -- against a real trim (JSBSim) -------------------------------------------------------------
@pytest.fixture(scope="module")
def a4_travel(validator):
    from linval.condition import FlightCondition
    from linval.nonlinear.surfaces import elevator_map

    v = validator
    cond = FlightCondition("A4", 15000.0, mach=0.7)
    v.prepare(cond)
    op = v._flight_trim(cond)
    return v, cond, op, elevator_map(v.session("A4"), op).range_rad


def test_cli_throttle_step_beyond_the_lever_travel(a4_travel, capsys):
    _, _, op, _ = a4_travel
    thr = max(op.controls["throttle"])
    assert 0.3 < thr < 0.9  # the A4 cruises well inside its lever travel
    err = _one_line_error(
        capsys, ["validate", *A4, "--input", "throttle", "--shape", "step", "--amplitude", "100%"]
    )
    assert (
        f"throttle step +1 exceeds the lever travel left above the trim ({1 - thr:.3g}: "
        f"trim {thr:.3g} of 1)"
    ) in err, err


def test_cli_elevator_beyond_the_surface_travel(a4_travel, capsys):
    _, _, op, (_, hi) = a4_travel
    up = math.degrees(hi - op.controls["elevator_rad"])
    err = _one_line_error(capsys, ["validate", *A4, "--amplitude", f"{up + 1:.3f}deg"])
    assert f"exceeds the surface travel left above the trim ({up:.3g} deg" in err, err
    err = _one_line_error(capsys, ["sweep", *A4, "--max", f"{up + 1:.3f}deg", "--points", "3"])
    assert "exceeds the surface travel left above the trim" in err, err


def test_validator_flies_the_whole_travel_left_and_refuses_more(a4_travel):
    v, cond, op, _ = a4_travel
    thr = max(op.controls["throttle"])
    full = inputs.manoeuvre("throttle", "step", 1.0 - thr, duration=3.0)
    r = v.validate(cond, full, channels=["u", "tau"])
    # nothing clipped: JSBSim applied the whole step, the lever at 1 exactly
    assert max(r.nonlinear["epsilon"]) == pytest.approx(1.0 - thr, rel=1e-12)
    over = inputs.manoeuvre("throttle", "step", 1.0 - thr + 0.01, duration=3.0)
    with pytest.raises(InputError, match="exceeds the lever travel left above the trim"):
        v.validate(cond, over)
    # -0.46 fits below the trim, but the doublet's second half goes 0.46 above it
    with pytest.raises(
        InputError,
        match=re.escape(
            f"throttle doublet {-(1.0 - thr + 0.05):+.4g} exceeds the lever travel left above "
            f"the trim ({1 - thr:.3g}: trim {thr:.3g} of 1) (a doublet goes both ways)"
        ),
    ):
        v.sweep(cond, "throttle", "doublet", [0.05, -(1.0 - thr + 0.05)], width=0.5, duration=3.0)


def test_campaign_case_beyond_the_travel_fails_alone_with_the_reason(a4_travel, tmp_path):
    import pandas as pd

    from linval.campaign import load_campaign, run_campaign

    _, _, op, _ = a4_travel
    thr = max(op.controls["throttle"])
    text = textwrap.dedent(CAMPAIGN).replace("duration = 20.0", "duration = 5.0")
    text = text.replace('throttle = ["2%"]', 'throttle = ["100%"]')
    path = tmp_path / "travel.toml"
    path.write_text(text)
    res = run_campaign(load_campaign(path), tmp_path / "out", workers=1, progress=False)
    df = pd.read_parquet(res.summary_path).set_index("manoeuvre.input")
    assert df.loc["eta", "status"] == "ok"
    assert df.loc["epsilon", "status"] == "failed"
    assert (
        f"throttle step +1 exceeds the lever travel left above the trim ({1 - thr:.3g}: "
        f"trim {thr:.3g} of 1)"
    ) in df.loc["epsilon", "error"]


def test_pytest_check_beyond_the_travel_fails_in_one_line(pytester):
    pytester.makefile(
        ".toml",
        linval_travel='[[check]]\naircraft = "A4"\naltitude = 15000\n'
        'mach = 0.7\ninput = "throttle"\nshape = "step"\namplitude = "100%"\n'
        "duration = 5\n",
    )
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider")
    result.assert_outcomes(failed=1)
    out = result.stdout.str()
    assert "linval_travel.toml: throttle step +1 exceeds the lever travel left above" in out
    assert "Traceback" not in out


def test_docs_console_examples_are_what_linval_prints(capsys):
    import shlex

    lines = (ROOT / "docs" / "inputs.md").read_text(encoding="utf-8").splitlines()
    examples = [
        (lines[i].strip()[2:], lines[i + 1].strip())
        for i in range(len(lines) - 1)
        if lines[i].strip().startswith("$ linval ")
    ]
    assert len(examples) == 7  # four refused inputs, three options as typed wrong
    for command, expected in examples:
        argv = shlex.split(command)[1:]
        assert _one_line_error(capsys, argv) == expected, command
