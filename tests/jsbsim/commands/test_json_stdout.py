"""Every ``--json`` command's stdout parses, on the aircraft whose loading makes JSBSim talk.

The Camel's ``automixture`` system makes JSBSim's XML parser warn (``<product> should have at
least 2 argument(s)``) while the aircraft loads; before linval.commands._common.json_document
those lines came first on stdout and ``--json`` was not JSON. Run in a child process, so that
file descriptor 1 is a real pipe.
"""

from __future__ import annotations

import json
import os
from concurrent.futures import ThreadPoolExecutor

import pytest

from tests.helpers.subprocess_cli import run_linval

CAMEL = ("Camel", "--altitude", "3000", "--ktas", "90")
WARNING = "<product> should have at least 2 argument(s)"


@pytest.mark.parametrize(
    "argv",
    [
        ("linearize", *CAMEL),
        ("validate", *CAMEL, "--amplitude", "0.5deg"),
        ("engine", *CAMEL),
        ("trim", *CAMEL),
    ],
    ids=["linearize", "validate", "engine", "trim"],
)
def test_camel_json_is_json_and_the_warnings_go_to_stderr(argv):
    proc = run_linval(*argv, "--json")
    assert proc.returncode == 0, proc.stderr[-2000:]
    doc = json.loads(proc.stdout)
    assert isinstance(doc, dict) and doc
    assert WARNING in proc.stderr  # said, on stderr: redirected, not silenced
    assert WARNING not in proc.stdout


def test_bundled_f104_linearize_json_parses():
    """linval's own fixed copy of the f104 (jsbsim_models/)."""
    proc = run_linval("linearize", "f104", "--altitude", "10000", "--mach", "0.6", "--json")
    assert proc.returncode == 0, proc.stderr[-2000:]
    doc = json.loads(proc.stdout)
    assert doc["aircraft"] == "f104"


#: Conditions tried in turn for every aircraft (the first that trims is used).
TRY = (
    ("--altitude", "3000", "--ktas", "90"),
    ("--altitude", "5000", "--ktas", "150"),
    ("--altitude", "20000", "--mach", "0.6"),
)


def _linearize_json(name: str, tries=TRY) -> tuple[str, str]:
    """``linval linearize NAME --json`` at the first condition of ``tries`` that trims:
    ("json", "") when stdout parsed, ("refused", last stderr line) when every condition was
    refused with an error and nothing on stdout; anything else is ("broken", why)."""
    why = ""
    for cond in tries:
        proc = run_linval("linearize", name, *cond, "--json")
        if proc.returncode == 0:
            try:
                json.loads(proc.stdout)
            except ValueError as exc:
                return "broken", f"stdout is not JSON ({exc}): {proc.stdout[:200]!r}"
            return "json", ""
        if proc.stdout.strip():
            return "broken", f"refused, yet stdout has {proc.stdout[:200]!r}"
        why = (proc.stderr.strip().splitlines() or ["(no message)"])[-1]
        if not why.startswith("linval linearize: error:"):
            return "broken", f"status {proc.returncode} without linval's one-line error: {why}"
    return "refused", why


@pytest.mark.slow
def test_every_aircraft_linearize_json_parses_or_refuses_cleanly():
    """Over every aircraft `linval aircraft` lists: ``--json`` stdout is the document, or empty
    with linval's one-line error on stderr. Measured with all three conditions
    (LINVAL_EVERY_CONDITION=1, 4 min on 2 cores): 61 aircraft, 24 parse, 37 refuse — 31
    trim at none of the three conditions, 5 would abort JSBSim (the probe's refusal), the T38
    has no elevator in radians; none broken."""
    proc = run_linval("aircraft", "--json")
    assert proc.returncode == 0, proc.stderr
    names = sorted({row["name"] for row in json.loads(proc.stdout)})
    # one condition an aircraft in the suite (what is checked, the document or a clean refusal
    # on an empty stdout, holds for either outcome); LINVAL_EVERY_CONDITION=1 tries all three
    tries = TRY if os.environ.get("LINVAL_EVERY_CONDITION") else TRY[:1]
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = dict(
            zip(names, pool.map(lambda n: _linearize_json(n, tries), names), strict=True)
        )
    broken = {n: why for n, (kind, why) in results.items() if kind == "broken"}
    assert not broken, broken
    parsed = [n for n, (kind, _) in results.items() if kind == "json"]
    print(f"{len(names)} aircraft: {len(parsed)} parse, {len(names) - len(parsed)} refuse")
    for n, (kind, why) in sorted(results.items()):
        if kind == "refused":
            print(f"  {n}: {why[:160]}")
    assert "Camel" in parsed and len(parsed) >= (20 if tries is TRY else 5)  # 24 and 8 measured
