"""The console examples of README.md and docs/*.md: finding them and matching their output.

Every fenced block marked ``console`` is one example. Its ``$ `` lines are commands; the lines
between two commands are the output shown for the first. The lines shown must appear in the
command's output (stdout and stderr), in order; lines left out of a doc are allowed. Lines are
compared token by token (runs of spaces do not matter):

* numbers agree within :data:`RTOL` (1 %) relative, or one unit in the last digit shown;
* ``…`` in a shown token stands for any text (times, machine paths);
* every other token is equal.

Used by tests/unit/test_docs.py (the matcher itself) and tests/jsbsim/test_docs.py (the
examples run).
"""

from __future__ import annotations

import math
import re

from tests.helpers import ROOT

DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

#: Relative tolerance on every number shown in a console example.
RTOL = 0.01

_FENCE = re.compile(r"^```console[^\n]*\n(.*?)^```", re.M | re.S)
_NUMBER = re.compile(r"^([^\d+\-−.]*)([+\-−]?(?:\d+\.?\d*|\.\d+)(?:[eE][+\-−]?\d+)?)(.*)$")


def _blocks() -> list[tuple[str, int, str]]:
    out = []
    for doc in DOCS:
        text = doc.read_text(encoding="utf-8")
        for m in _FENCE.finditer(text):
            line = text.count("\n", 0, m.start()) + 1
            out.append((doc.relative_to(ROOT).as_posix(), line, m.group(1)))
    return out


def parse(block: str) -> list[tuple[str, list[str]]]:
    """``[(command, [shown output lines])]`` of one console block."""
    steps: list[tuple[str, list[str]]] = []
    for line in block.splitlines():
        if line.startswith("$ "):
            steps.append((line[2:], []))
        elif steps and line.strip() and line.strip() not in ("...", "…"):
            steps[-1][1].append(line)
    return steps


def _num(s: str) -> float:
    return float(s.replace("−", "-"))


def _last_unit(s: str) -> float:
    mant = re.split(r"[eE]", s)[0]
    exp = int(re.split(r"[eE]", s)[1].replace("−", "-")) if re.search(r"[eE]", s) else 0
    decimals = len(mant.split(".")[1]) if "." in mant else 0
    return 10.0 ** (exp - decimals)


def token_matches(shown: str, actual: str) -> bool:
    """One shown token against one actual token (see the module docstring)."""
    if "…" in shown:
        pattern = ".*".join(re.escape(p) for p in shown.split("…"))
        return re.fullmatch(pattern, actual, re.S) is not None
    if shown == actual:
        return True
    ms, ma = _NUMBER.match(shown), _NUMBER.match(actual)
    if not (ms and ma) or ms.group(1) != ma.group(1):
        return False
    a, b = _num(ms.group(2)), _num(ma.group(2))
    close = math.isclose(a, b, rel_tol=RTOL) or abs(a - b) <= _last_unit(ms.group(2)) * (1 + 1e-9)
    return (
        close and token_matches(ms.group(3), ma.group(3)) if ms.group(3) or ma.group(3) else close
    )


def line_matches(shown: str, actual: str) -> bool:
    s, a = shown.split(), actual.split()
    return len(s) == len(a) and all(token_matches(x, y) for x, y in zip(s, a, strict=True))


def missing_lines(shown: list[str], output: str) -> list[str]:
    """The shown lines not found, in order, among the output's lines."""
    lines = output.splitlines()
    i, missing = 0, []
    for want in shown:
        j = i
        while j < len(lines) and not line_matches(want, lines[j]):
            j += 1
        if j == len(lines):
            missing.append(want)
        else:
            i = j + 1
    return missing
