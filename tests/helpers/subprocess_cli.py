"""Running ``linval``'s command line in a child process, so that file descriptor 1 is real (what
a script piping ``--json`` into another program sees)."""

from __future__ import annotations

import os
import subprocess
import sys

from tests.helpers import ROOT

#: The child's program: linval's entry point, importing this checkout.
CLI = "import sys; from linval.cli import main; sys.exit(main())"


def child_env() -> dict[str, str]:
    """The environment with this checkout first on the import path, and without
    ``PYTHONUNBUFFERED`` (which also unbuffers C stdio's stdout, hiding what a buffered
    ``std::cout`` does to a pipe)."""
    path = os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH", "")) if p)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    return {**env, "PYTHONPATH": path}


def run_python(code: str, *argv: str, timeout: float = 300) -> subprocess.CompletedProcess:
    """``python -c code argv…``: its exit status, stdout and stderr (text)."""
    return subprocess.run(
        [sys.executable, "-c", code, *argv],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=child_env(),
        stdin=subprocess.DEVNULL,
    )


def run_linval(*argv: str, timeout: float = 300) -> subprocess.CompletedProcess:
    """``linval argv…`` in a child process."""
    return run_python(CLI, *argv, timeout=timeout)
