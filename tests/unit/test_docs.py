"""The docs themselves: the console-example matcher, examples present, a short README
that points nowhere outside the project (the examples run in tests/jsbsim/test_docs.py).
"""

from __future__ import annotations

import subprocess

import pytest

from tests.helpers import ROOT
from tests.helpers.docs import _blocks, line_matches, missing_lines


@pytest.mark.usefixtures("no_user_aircraft")
def test_readme_is_short_and_nothing_points_outside_the_project():
    assert len((ROOT / "README.md").read_text().splitlines()) <= 150
    hits = subprocess.run(
        ["git", "grep", "-n", "-I", "-E", r"THEORY\.md|\.\./shared"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    if hits.returncode == 128:
        pytest.skip("not a git checkout")
    offenders = [h for h in hits.stdout.splitlines() if not h.startswith("tests/unit/test_docs.py")]
    assert offenders == []


# -- the matcher itself -------------------------------------------------------------------------
def test_matcher_tolerates_numbers_within_one_percent_and_nothing_else():
    assert line_matches("q  ±2 deg/s  0.05115 deg/s  3.01", "q ±2 deg/s 0.05116 deg/s 3.01")
    assert line_matches("in … s", "in 12.7 s")
    assert line_matches("(hides …)", "(hides /a/b/f104.xml)")
    assert line_matches("T_tau 0.0001162 s", "T_tau 0.0001163 s")  # one unit in the last digit
    assert not line_matches("q  0.05115 deg/s", "q 0.05215 deg/s")  # 2 %
    assert not line_matches("pass", "FAIL")
    assert not line_matches("ωn 4.0219 rad/s", "ωn 4.0219 rad")
    assert not line_matches("a b", "a b c")
    assert line_matches("−0.0352, −0.440", "-0.0352, -0.4401")
    assert missing_lines(["a 1", "c 3"], "a 1.001\nb 2\nc 3\n") == []
    assert missing_lines(["c 3", "a 1"], "a 1\nc 3\n") == ["a 1"]  # order matters


def test_the_docs_have_console_examples():
    docs = {d for d, _, _ in _blocks()}
    assert "README.md" in docs and len(_blocks()) >= 3
