"""The console examples of README.md and docs/*.md, run: docs cannot drift from the code.

Every fenced block marked ``console`` is one test (tests/helpers/docs.py finds and matches
them). Its ``$ `` lines are commands, run one after the other with bash in one fresh
temporary directory (``examples`` and ``jsbsim_models`` linked into it, the ``linval`` of this
interpreter first on PATH, a private probe cache). A command must exit 0 (or 1, the exit status
of a validation that fails), and the lines shown must appear in its output, in order.

A trailing ``# comment`` on a command line is shell syntax, so it is ignored. Blocks that
contain ``python -c`` or other commands run as written.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests.helpers import ROOT
from tests.helpers.docs import _blocks, missing_lines, parse


# -- the examples -------------------------------------------------------------------------------
@pytest.mark.slow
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
