"""The console examples of README.md and docs/*.md, run: docs cannot drift from the code.

Every fenced block marked ``console`` is one test. Its ``$ `` lines are commands, run one after
the other with bash in one fresh temporary directory (``examples`` and ``jsbsim_models`` linked
into it, the ``linval`` of this interpreter first on PATH, a private probe cache); the lines
between two commands are the output shown for the first. A command must exit 0 (or 1, the
exit status of a validation that fails), and the lines shown must appear in its output (stdout
and stderr), in order; lines left out of a doc are allowed. Lines are compared token by token
(runs of spaces do not matter):

* numbers agree within :data:`RTOL` (1 %) relative, or one unit in the last digit shown;
* ``…`` in a shown token stands for any text (times, machine paths);
* every other token is equal.

A trailing ``# comment`` on a command line is shell syntax, so it is ignored. Blocks that
contain ``python -c`` or other commands run as written.
"""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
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


# -- the matcher itself -------------------------------------------------------------------------
def test_matcher_tolerates_numbers_within_one_percent_and_nothing_else():
    assert line_matches("q  ±2 deg/s  0.05115 deg/s  3.01", "q ±2 deg/s 0.05116 deg/s 3.01")
    assert line_matches("in … s", "in 12.7 s")
    assert line_matches("(hides …)", "(hides /a/b/f104.xml)")
    assert line_matches("T_tau 0.0001162 s", "T_tau 0.0001163 s")  # one unit in the last digit
    assert not line_matches("q  0.05115 deg/s", "q 0.05215 deg/s")  # 2 %
    assert not line_matches("pass", "FAIL")
    assert not line_matches("ωn 4.0219 rad/s", "ωn 4.0219 rad")
    assert not line_matches("a b", "a b c")
    assert line_matches("−0.0352, −0.440", "-0.0352, -0.4401")
    assert missing_lines(["a 1", "c 3"], "a 1.001\nb 2\nc 3\n") == []
    assert missing_lines(["c 3", "a 1"], "a 1\nc 3\n") == ["a 1"]  # order matters


def test_the_docs_have_console_examples():
    docs = {d for d, _, _ in _blocks()}
    assert "README.md" in docs and len(_blocks()) >= 3


# -- the examples -------------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.jsbsim
@pytest.mark.parametrize(
    ("doc", "line", "block"), _blocks(), ids=[f"{d}:{n}" for d, n, _ in _blocks()]
)
def test_console_example(doc, line, block, tmp_path):
    for name in ("examples", "jsbsim_models"):
        (tmp_path / name).symlink_to(ROOT / name)
    env = {
        **os.environ,
        "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
        "LINVAL_CACHE_DIR": str(tmp_path / ".cache"),
        "COLUMNS": "100",
    }
    env.pop("LINVAL_AIRCRAFT_PATH", None)
    env.pop("LINVAL_MODELS", None)
    for command, shown in parse(block):
        cmd = re.sub(
            r"^(\.venv/bin/)?(linval|pytest|python)\b",
            lambda m: {
                "linval": "linval",
                "pytest": f"{sys.executable} -m pytest",
                "python": sys.executable,
            }[m.group(2)],
            command,
        )
        proc = subprocess.run(
            ["bash", "-c", f"set -o pipefail; {cmd}"],
            cwd=tmp_path,
            env=env,
            capture_output=True,
            text=True,
            timeout=600,
        )
        output = proc.stdout + proc.stderr
        assert proc.returncode in (0, 1), (
            f"{doc}:{line}: `{command}` exited {proc.returncode}:\n{output[-3000:]}"
        )
        missing = missing_lines(shown, output)
        assert not missing, (
            f"{doc}:{line}: `{command}` no longer prints (in this order):\n"
            + "\n".join(missing)
            + "\n--- it printed:\n"
            + output[-4000:]
        )
