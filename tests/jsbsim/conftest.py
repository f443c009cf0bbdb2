"""Everything under tests/jsbsim/ flies, trims or loads a JSBSim aircraft: it is marked ``jsbsim``
here (the folder is the marker), and shares the JSBSim objects built once per run.

The shared sessions and validators are session-scoped: a test may fly them (every flight starts
from the trim, restored) but must leave them as it found them, at the trim. A test that changes
a session (writes its properties, reloads it, patches what it builds) makes its own.
"""

from __future__ import annotations

from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    for item in items:
        if HERE in Path(item.path).parents:
            item.add_marker(pytest.mark.jsbsim)


@pytest.fixture(scope="session")
def validator():
    """A Validator with linval's defaults, shared: it keeps the sessions, trims and condition
    models it prepares, so each condition is prepared once per run."""
    from linval.validation.validator import Validator

    return Validator()


@pytest.fixture(scope="session")
def a4_trim():
    """The A4 at M0.7, 15000 ft: its session and trim (fly starts every flight from it)."""
    from linval.condition import FlightCondition
    from linval.nonlinear.session import Session
    from linval.nonlinear.trim import trim

    s = Session("A4")
    return s, trim(s, FlightCondition("A4", 15000, mach=0.7))


@pytest.fixture(scope="session")
def trimmed():
    """``trimmed(condition) -> (session, op)``: one session and trim per flight condition,
    shared by the tests (each leaves it at the trim)."""
    from linval.nonlinear.session import Session
    from linval.nonlinear.trim import trim

    cache = {}

    def get(cond):
        if cond not in cache:
            s = Session(cond.aircraft)
            cache[cond] = (s, trim(s, cond))
        return cache[cond]

    return get
