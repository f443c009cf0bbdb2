"""What the README's install commands install (issue 29, item 6): the pytest plugin ships with
linval, pytest does not, so the README's quickstart installs the ``[pytest]`` extra and says so;
a plain ``pip install .`` collects no checks (no pytest to collect them)."""

from __future__ import annotations

import re
import tomllib

from tests.helpers import ROOT


def _extras() -> dict[str, list[str]]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    return project["optional-dependencies"]


def _has_pytest(deps: list[str]) -> bool:
    return any(re.match(r"pytest\b", d) for d in deps)


def test_the_pytest_extra_installs_pytest_and_pytest_is_no_dependency():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert not _has_pytest(project["dependencies"])  # linval runs without pytest
    assert "linval" in project["entry-points"]["pytest11"]
    assert _has_pytest(_extras()["pytest"])


def test_the_readme_quickstart_installs_pytest_and_names_the_extra():
    readme = (ROOT / "README.md").read_text()
    quick = readme.split("## Quickstart", 1)[1].split("```sh", 1)[1].split("```", 1)[0]
    first = next(ln for ln in quick.splitlines() if "pip install" in ln)
    m = re.search(r'pip install "?\.(?:\[([\w,]+)\])?"?', first)
    assert m, first
    extras = _extras()
    assert m.group(1) and any(_has_pytest(extras[e]) for e in m.group(1).split(",")), first
    checks = readme.split("**Your own pytest checks.**", 1)[1].split("\n\n", 1)[0]
    assert "`[pytest]` extra" in checks, checks
