"""The adaptive amplitude sweep on a real aircraft (linval.validation.sweep)."""

import pytest


@pytest.mark.slow
def test_adaptive_sweep_finds_the_dense_limits_in_a_third_of_the_flights():
    """The A4's elevator doublet sweep: the limits of the dense grid-and-bisect within 2 %
    (each is the passing end of a 2 % bracket either way), in at most 16 flights, baselines
    included (36 dense)."""
    from linval.condition import FlightCondition
    from linval.validation.sweep import default_amplitudes
    from linval.validation.validator import Validator

    a4 = FlightCondition("A4", 15000.0, mach=0.7)

    amps = default_amplitudes("eta")
    dense = Validator().sweep(a4, "eta", "doublet", amps, dense=True)
    fast = Validator().sweep(a4, "eta", "doublet", amps)
    assert fast.meta["mode"] == "adaptive" and fast.meta["flights"] <= 16
    assert dense.meta["flights"] > 2 * fast.meta["flights"]
    judged = 0
    for ch in dense.channels:
        a, b = dense.limits[ch], fast.limits[ch]
        for x, y, bx, by in (
            (a.positive, b.positive, a.bound_positive, b.bound_positive),
            (a.negative, b.negative, a.bound_negative, b.bound_negative),
        ):
            assert bx == by, ch
            if x is not None:
                judged += 1
                assert y == pytest.approx(x, rel=0.02), ch
    assert judged >= 6  # q, θ and a_z at both signs
