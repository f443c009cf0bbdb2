"""Inputs and axes are data (linval.axes, linval.manoeuvres)."""

from __future__ import annotations

import math

import pytest

from linval import axes
from linval.inputs import parse_amplitude
from linval.manoeuvres import canonical_input


def test_inputs_and_axes_are_data():
    assert canonical_input("aileron") == "xi" and canonical_input("rudder") == "zeta"
    assert parse_amplitude("0.2deg", "rudder") == pytest.approx(math.radians(0.2))
    assert axes.axis_of({"xi"}) == "lateral" and axes.axis_of({"eta", "zeta"}) == "both"
    assert axes.axis_of(()) == "longitudinal"
    assert axes.channels_for({"zeta"}) == ("beta", "p", "r", "phi", "psi", "ay")
    poles = [("short period", 1j), ("dutch roll", 2j)]
    assert axes.poles_for(poles, {"xi"}) == [("dutch roll", 2j)]
    assert axes.poles_for(poles, {"eta"}) == [("short period", 1j)]
