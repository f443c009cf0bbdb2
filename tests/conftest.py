"""Fixtures shared by the whole suite, and the rule that the folder is the JSBSim marker.

Tests under tests/jsbsim/ fly, trim or load a JSBSim aircraft; tests/jsbsim/conftest.py marks
them ``jsbsim`` (and holds the JSBSim fixtures). Everywhere else no test may need JSBSim, and
none may carry the mark by hand: a test that needs JSBSim moves under tests/jsbsim/.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

import pytest

from tests.helpers import ROOT

pytest_plugins = ["pytester"]  # the plugin's tests run pytest on a user's folder

JSBSIM_DIR = Path(__file__).resolve().parent / "jsbsim"


def pytest_collection_modifyitems(config, items):
    stray = [
        item.nodeid
        for item in items
        if item.get_closest_marker("jsbsim") and JSBSIM_DIR not in Path(item.path).parents
    ]
    if stray:
        raise pytest.UsageError(
            "the jsbsim mark is given by the folder (tests/jsbsim/conftest.py), not by hand: "
            + ", ".join(stray[:5])
        )


@pytest.fixture
def no_user_aircraft(monkeypatch, tmp_path):
    """The test starts with no user aircraft path, linval's own models where they ship, and its
    own probe cache."""
    from linval.paths import AIRCRAFT_PATH_ENV

    monkeypatch.delenv(AIRCRAFT_PATH_ENV, raising=False)
    monkeypatch.delenv("LINVAL_MODELS", raising=False)
    monkeypatch.setenv("LINVAL_CACHE_DIR", str(tmp_path / "cache"))


@contextlib.contextmanager
def _fakes_importable():
    """``PYTHONPATH`` with the checkout first, so that every process can import
    ``tests.helpers.campaign_fakes``: the kill -9 subprocesses, and the fork server (which on
    Python 3.11 ignores the parent's ``sys.path`` when it preloads the runner's module, so that
    without this every restarted worker would import python-control again)."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(
            "PYTHONPATH",
            os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH")) if p),
        )
        yield


@pytest.fixture(scope="module")
def fakes_on_pythonpath():
    """The fake campaign runners importable by every process, for a module's tests
    (``pytestmark = pytest.mark.usefixtures("fakes_on_pythonpath")``)."""
    with _fakes_importable():
        yield


@pytest.fixture(scope="session")
def reference(tmp_path_factory):
    """One clean run of the 12-case fake campaign on the local pool (2 workers): the reference
    the campaign tests compare their own runs with. Read it, copy it; never write into it."""
    from linval.campaign import load_campaign
    from tests.helpers.campaign_fakes import campaign_file, run

    tmp = tmp_path_factory.mktemp("ref")
    with _fakes_importable():
        camp = load_campaign(campaign_file(tmp))
        result = run(camp, tmp / "out")
    return camp, result
