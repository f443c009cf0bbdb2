"""Flight conditions (linval.condition)."""

from __future__ import annotations

import json

import pytest

from linval.condition import FlightCondition
from linval.errors import ConditionError


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(altitude_ft=-500, mach=0.5),
        dict(altitude_ft=1e6, mach=0.5),
        dict(altitude_ft=float("nan"), mach=0.5),
        dict(altitude_ft=10000, mach=-0.3),
        dict(altitude_ft=10000, kcas=0.0),
        dict(altitude_ft=10000, ktas=50000),
        dict(altitude_ft=10000, mach=25),
        dict(altitude_ft=10000),  # no speed
        dict(altitude_ft=10000, mach=0.5, kcas=300),  # two speeds
        dict(altitude_ft=10000, mach=0.5, gamma_deg=80),
        dict(altitude_ft=10000, mach=0.5, gear="sideways"),
        dict(altitude_ft=10000, mach=0.5, flaps=3),
    ],
)
def test_absurd_conditions_raise_condition_error(kwargs):
    with pytest.raises(ConditionError):
        FlightCondition("A4", **kwargs)


def test_condition_round_trips_through_json_and_has_a_label():
    c = FlightCondition("A4", 15000, mach=0.7)
    assert c.label == "A4 M0.70 15000 ft"
    back = FlightCondition.from_dict(json.loads(json.dumps(c.to_dict())))
    assert back == c
    assert FlightCondition("B747", 35000, kcas=280).label == "B747 280 KCAS 35000 ft"
    with pytest.raises(ConditionError, match="altitude_ft"):
        FlightCondition.from_dict({"aircraft": "A4", "altitud_ft": 1, "mach": 0.5})
