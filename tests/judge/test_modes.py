"""Modes (linval.judge.modes): the matrix pencil, and the phugoid and Dutch roll
rules of Part 60 with their alternatives.
"""

import math

import numpy as np
import pytest

from linval.judge.modes import estimate_poles
from linval.judge.sets import TOLERANCE_SETS
from linval.judge.tolerance import resolve_tolerance
from linval.response import Response

T = np.arange(0, 10, 0.01)


def test_matrix_pencil_recovers_damped_oscillation():
    s1, s2 = complex(-0.3, 2.0), complex(-0.02, 0.2)
    y = (np.exp(s1 * T) + 0.5 * np.exp(s2 * T) * 1j).real
    poles = estimate_poles(y[np.newaxis], 0.01, order=4)
    for s in (s1, s2):
        assert np.min(np.abs(poles - s)) < 1e-6 * abs(s) + 1e-8


def test_phugoid_by_2c9_says_which_damping_alternative_held():
    from linval.judge.modes import estimate_modes

    t = np.arange(0.0, 300.0, 0.05)
    p_lin = complex(-0.006, 0.07)  # a phugoid: 90 s period, ζ 0.086
    p_jsb = complex(-0.0072, 0.0702)  # t½ 17 % shorter, ζ 0.102 (+0.017): only ζ holds
    env = np.exp(p_jsb.real * t)
    y = np.array([env * np.cos(p_jsb.imag * t), env * np.sin(p_jsb.imag * t)])
    ref = Response(t, y, ("u", "theta"), ("ft/s", "rad"), "jsbsim")
    tol = resolve_tolerance(TOLERANCE_SETS["part60"], {"eta"}, 1.0, 1.0)
    (m,) = estimate_modes(ref, [("phugoid", p_lin)], 0.0, tol, judge=tol.judged_modes)
    assert m.passed is True
    assert m.rule == (
        "part60 2.c.9: period ±10 %, and time to half amplitude ±10 % or damping "
        "ratio ±0.02 (the damping-ratio alternative was used)"
    )
    # the short period is not a 2.c.9 row: part60 reports it only
    (s,) = estimate_modes(ref, [("short period", p_lin)], 0.0, tol, judge=tol.judged_modes)
    assert s.passed is None
    assert s.rule == "reported, not judged by part60 2.c.10 short period dynamics"


def _pole(period_s: float, zeta: float) -> complex:
    """The upper root of an oscillatory mode of this period and damping ratio."""
    wd = 2 * math.pi / period_s
    wn = wd / math.sqrt(1 - zeta * zeta)
    return complex(-zeta * wn, wd)


@pytest.mark.parametrize("set_name", ["part60", "linval"])
@pytest.mark.parametrize(
    ("mode", "period", "estimated", "ok"),
    [
        # period 3 s: 10 % is 0.3 s, so ±0.5 s (the larger) applies to the Dutch roll
        ("dutch roll", 3.0, 3.45, True),
        ("dutch roll", 3.0, 2.55, True),
        ("dutch roll", 3.0, 3.55, False),
        # period 8 s: 10 % is 0.8 s, larger than 0.5 s, so ±10 % applies
        ("dutch roll", 8.0, 8.75, True),
        ("dutch roll", 8.0, 8.85, False),
        # the phugoid (2.c.9) has no absolute alternative: 3.45 s against 3 s fails
        ("phugoid", 3.0, 3.45, False),
        ("phugoid", 3.0, 3.25, True),
    ],
)
def test_dutch_roll_period_is_the_larger_of_half_a_second_and_ten_percent(
    set_name, mode, period, estimated, ok
):
    """Part 60's Dutch roll: "±0.5 s or ±10 % of period", the less restrictive (issue 16)."""
    from linval.judge.modes import _judge_mode, _mode_rule

    tol = TOLERANCE_SETS[set_name]
    passed, why, _used = _judge_mode(tol, _pole(period, 0.2), _pole(estimated, 0.2), mode)
    assert passed is ok, why
    if not ok:
        bound = "±0.5 s" if mode == "dutch roll" and period == 3.0 else "±10 %"
        assert bound in why[0]
    rule = _mode_rule(tol, mode, "")
    assert ("±0.5 s or ±10 %, the larger" in rule) is (mode == "dutch roll")


@pytest.mark.parametrize(
    ("zeta_est", "ok", "used"),
    [
        (0.20, True, "time to half amplitude holds"),
        # ζ 0.215 at the same frequency: t½ 7 % shorter, ±10 % holds
        (0.215, True, "time to half amplitude holds"),
        # ζ 0.235: t½ 15 % shorter (fails ±10 %), ζ within ±0.02? no (0.035): fails
        (0.235, False, ""),
        # a lightly damped Dutch roll: ζ 0.05 vs 0.065, t½ off by 23 % but ζ within ±0.02
        (0.065, True, "the damping-ratio alternative was used"),
    ],
)
def test_dutch_roll_damping_time_to_half_or_zeta(zeta_est, ok, used):
    """ "±10 % of time to ½ amplitude or ±0.02 damping ratio", either alternative sufficing."""
    from linval.judge.modes import _judge_mode

    tol = TOLERANCE_SETS["part60"]
    zeta_lin = 0.05 if zeta_est == 0.065 else 0.20
    p, q = _pole(3.0, zeta_lin), _pole(3.0, zeta_est)
    passed, why, got = _judge_mode(tol, p, q, "dutch roll")
    assert passed is ok, why
    assert got == used
