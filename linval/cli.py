"""The ``linval`` command: thin; every subcommand lives in :mod:`linval.commands`.

Each module in ``linval.commands`` exposes ``register(subparsers)``, which adds its parser and
sets ``func`` (a callable taking the parsed arguments and returning an exit status).
"""

from __future__ import annotations

import argparse
import importlib
import sys

from linval import __version__
from linval.errors import LinvalError

#: Subcommand modules, in the order ``linval --help`` lists them.
COMMANDS = (
    "tf",
    "aircraft",
    "trim",
    "linearize",
    "engine",
    "validate",
    "freq",
    "run",
    "report",
    "jsbsim_model",
)


class DefaultsOnceFormatter(argparse.HelpFormatter):
    """Help that states each option's default once.

    An option whose help text already says its default (``(default up)``, ``(default 1/240:
    ...)``) is left alone; otherwise a non-trivial default (not None, not False, not a
    suppressed one) is appended as ``(default X)``, the style the help texts use.
    """

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if (
            "default" in text.lower()
            or default is None
            or default is False
            or default is argparse.SUPPRESS
            or not action.option_strings
            or isinstance(action, argparse._VersionAction | argparse._HelpAction)
        ):
            return text
        return f"{text} (default {default})"


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (the usage is one ``--help`` away)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="linval",
        description="How far does a linear small-perturbation model hold? "
        "Linear models (Cook §5.7) against JSBSim.",
    )
    parser.add_argument("--version", action="version", version=f"linval {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"linval.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"linval.commands.{name}":
                raise
            continue  # not built yet
        module.register(sub)
    for p in sub.choices.values():
        p.formatter_class = DefaultsOnceFormatter
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        if getattr(args, "aircraft_path", None):
            from linval.paths import add_aircraft_path

            add_aircraft_path(args.aircraft_path)
        if getattr(args, "json", False):  # stdout is the document: JSBSim's output to stderr
            from linval.commands._common import json_document

            with json_document():
                return int(args.func(args) or 0)
        return int(args.func(args) or 0)
    except LinvalError as exc:
        print(f"linval {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"linval {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `linval ... | head`: the reader left; not an error of ours
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
