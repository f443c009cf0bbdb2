"""The command line the docs describe is the one ``linval`` parses (no JSBSim: parsers only).

What is read, and how, is in :mod:`tests.helpers.cli_docs`: every ``default X`` stated for an
``--option`` against its ``--help`` default, and every documented ``linval ...`` command line
through ``argparse`` (``parse_args`` only; nothing runs).
"""

from __future__ import annotations

import argparse
import contextlib
import io

from tests.helpers.cli_docs import (
    doc_command_lines,
    doc_defaults,
    options,
    same_value,
    stated_defaults,
)


def test_every_default_the_docs_state_is_the_one_help_states():
    helped = stated_defaults()
    known = options()
    stated = list(doc_defaults())
    assert len(stated) >= 8  # the pattern still finds the docs' option tables
    wrong = []
    for s in stated:
        if s.option not in known:
            wrong.append(f"{s.where}: {s.option} is no option of any subcommand")
        elif not any(same_value(s.value, v) for v in helped.get(s.option, {}).values()):
            wrong.append(f"{s.where}: {s.option} default {s.value}; --help: {helped.get(s.option)}")
    assert wrong == []


def _parse(argv: list[str], *, strict: bool) -> str:
    """The parse error of ``linval ARGV`` ("" if it parses); not ``strict``: required
    arguments may be left out (a mention such as ``linval sweep``)."""
    from linval.cli import build_parser

    parser = build_parser()
    if not strict:
        (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        for p in sub.choices.values():
            for a in p._actions:
                a.required = False
                if not a.option_strings and a.nargs is None:
                    a.nargs = "?"  # a positional: may be left out
            for g in p._mutually_exclusive_groups:
                g.required = False
    err = io.StringIO()
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            parser.parse_args(argv)
    except SystemExit as exc:
        return err.getvalue().strip() if exc.code else ""
    return ""


def test_every_documented_command_line_parses():
    lines = list(doc_command_lines())
    assert sum(not c.inline for c in lines) >= 40  # the pattern still finds the examples
    wrong = []
    for c in lines:
        argv = c.argv()
        if c.inline and len(argv) > 1 and not argv[1].startswith("-"):
            error = _parse(argv, strict=False)  # `linval tf f104_example58`: positionals given
        else:
            error = _parse(argv, strict=not c.inline)
        if error and error != c.shown:  # a refusal the docs show is the one given
            wrong.append(f"{c.where}: linval {' '.join(argv)}: {error}")
    assert wrong == []


def test_every_option_of_every_command_is_named_in_the_docs():
    import re

    from tests.helpers.cli_docs import doc_files

    text = " ".join(p.read_text(encoding="utf-8") for p in doc_files())
    missing = sorted(
        f"{opt} ({', '.join(sorted(subs))})"
        for opt, subs in options().items()
        if opt.startswith("--")
        and opt != "--help"
        and not re.search(re.escape(opt) + r"(?![a-z0-9-])", text)
    )
    assert missing == []


def test_reports_md_option_table_is_linval_reports_options():
    import re

    from tests.helpers import ROOT
    from tests.helpers.cli_docs import subparsers

    text = (ROOT / "docs" / "reports.md").read_text(encoding="utf-8")
    documented = set(re.findall(r"^\| `(--[a-z-]+)", text, re.M))
    parser = subparsers()["report"]
    taken = {o for a in parser._actions for o in a.option_strings if o.startswith("--")}
    assert documented == taken - {"--help"}
