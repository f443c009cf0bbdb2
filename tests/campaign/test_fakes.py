"""The fake campaign runners (tests/helpers/campaign_fakes.py) are real models: their
numbers are what their docstrings say.
"""

from __future__ import annotations

import pytest
from numpy.testing import assert_allclose

from linval.errors import TrimError
from tests.helpers.campaign_fakes import _case, crashy, run_case


def test_fake_step_settles_to_the_static_gain():
    """The fake plant is a real model: a step settles to k·a (final value theorem)."""
    out = run_case(_case(0.01, shape="step"), {})
    q = out.histories["linear.q"]
    assert_allclose(q[-1], -1.0 * 0.01, rtol=1e-3)


def test_fake_error_grows_like_amplitude_squared():
    """Doubling the amplitude quadruples the quadratic term, as the module docstring says."""
    small = run_case(_case(0.01), {}).summary["q.peak_error"]
    large = run_case(_case(0.02), {}).summary["q.peak_error"]
    assert_allclose(large / small, 4.0, rtol=1e-9)


def test_fake_crashy_raises_what_it_says():
    with pytest.raises(TrimError):
        crashy(_case(0.04, shape="step", inp="epsilon"), {})
