"""``--json``: stdout is the document (linval.commands._common.json_document), whatever else
writes to stdout while it is built — Python, the file descriptor, C stdio's buffer."""

from __future__ import annotations

import json

from tests.helpers.subprocess_cli import run_python

CHILD = r"""
import ctypes, os, sys
from linval.commands._common import json_document, print_json
with json_document():
    print("python noise")
    os.write(1, b"fd noise\n")
    ctypes.CDLL(None).printf(b"c noise\n")  # buffered: fd 1 is a pipe
    print_json({"a": [1, 2.5, None], "b": float("nan")})
    print("more python noise")
print("after")
"""


def test_everything_but_the_document_goes_to_stderr():
    proc = run_python(CHILD)
    assert proc.returncode == 0, proc.stderr
    document, after = proc.stdout.rsplit("}\n", 1)
    assert json.loads(document + "}") == {"a": [1, 2.5, None], "b": None}
    assert after == "after\n"  # stdout is plain stdout again afterwards
    for noise in ("python noise", "fd noise", "c noise", "more python noise"):
        assert noise in proc.stderr, noise
        assert noise not in proc.stdout, noise
