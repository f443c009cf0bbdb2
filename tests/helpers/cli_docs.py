"""What README.md and docs/*.md say about the command line, read the way the tests of
``tests/unit/test_docs_cli.py`` check it against :func:`linval.cli.build_parser`.

Two patterns are read (keep new docs to them, or the tests will not see what you wrote):

* **a stated default**: a table row whose first cell is a backticked option and which says
  ``default X`` (``| `--worst N` | ... (default 2) |``), or a backticked option followed by a
  parenthesis that says it (``` `--engine-step EPS` (throttle step of the fit, default
  0.001) ```); options joined by ``/`` before one parenthesis take its comma-separated
  defaults in order (``` `--gain-tol` / `--phase-tol` (its limits, default 1 dB, 5°) ```).
  ``X`` is the word after ``default`` (backticks dropped), compared with the option's
  ``--help`` default: the ``(default X)`` its help text states, else the parser's value.
* **a command line**: a line starting ``linval `` (after ``$ `` or ``.venv/bin/``) in a fenced
  code block or an indented (4-space) code block, and an inline ``` `linval SUB ...` ``` span.
  Everything after ``#``, a pipe or ``&&`` is dropped; upper-case placeholders (``FILE``, ``DIR``,
  ``NAME``) become sample values; a synopsis keeps its ``[optional]`` parts and takes the
  first of each ``a|b`` alternative, and may continue on deeper-indented lines starting
  ``[``, ``-`` or ``(``. An inline span is a mention and need not give the required
  arguments; its options must still exist and take what it gives them. Lines with ``…`` or
  ``...`` (elided arguments) are skipped.
"""

from __future__ import annotations

import argparse
import re
import shlex
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from tests.helpers import ROOT


def doc_files() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def subparsers() -> dict[str, argparse.ArgumentParser]:
    """``linval``'s subcommand parsers by name, built as ``linval`` builds them."""
    from linval.cli import build_parser

    parser = build_parser()
    (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return dict(sub.choices)


_HELP_DEFAULT = re.compile(r"\(default:?\s+([^\s,;:)]+)")


def stated_defaults() -> dict[str, dict[str, str]]:
    """Per option string, per subcommand: the default its ``--help`` states (the ``(default
    X)`` of its help text, else the parser's value; options without one are left out)."""
    out: dict[str, dict[str, str]] = {}
    for name, p in subparsers().items():
        for a in p._actions:
            for opt in a.option_strings:
                if not opt.startswith("--"):
                    continue
                m = _HELP_DEFAULT.search(a.help or "")
                if m:
                    value = m.group(1)
                elif a.default in (None, False, argparse.SUPPRESS) or a.default == []:
                    continue
                else:
                    value = str(a.default)
                out.setdefault(opt, {})[name] = value
    return out


def options() -> dict[str, set[str]]:
    """Every ``--option`` of every subcommand: the subcommands taking it."""
    out: dict[str, set[str]] = {}
    for name, p in subparsers().items():
        for a in p._actions:
            for opt in a.option_strings:
                out.setdefault(opt, set()).add(name)
    return out


@dataclass(frozen=True)
class Stated:
    """``option`` said to default to ``value`` at ``where`` (``file:line``)."""

    where: str
    option: str
    value: str


#: a backticked option: `--engine-step EPS`, `--worst N`
_OPTION = r"`(--[a-z][a-z0-9-]*)[^`]*`"
_DEFAULT = re.compile(r"\bdefault:?\s+`?([^\s`,;:)]+)`?", re.I)
#: options joined by " / " before one parenthesis: `--gain-tol` / `--phase-tol`
_OPTIONS = rf"({_OPTION}(?:\s*/\s*{_OPTION})*)"
#: "default 1 dB, 5°, 0.6": one value per option of such a group, in order
_DEFAULTS = re.compile(r"\bdefaults?:?\s+([^;()]+)", re.I)


def _paragraphs(path: Path) -> Iterator[tuple[int, str, bool]]:
    """``(first line, text, is a table row)``: table rows one by one, other prose joined
    into paragraphs (a parenthesis may wrap), code blocks left out."""
    buf: list[str] = []
    first = 0
    fenced = False
    for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if line.lstrip().startswith("```"):
            fenced = not fenced
        is_row = line.lstrip().startswith("|")
        if fenced or is_row or not line.strip() or line.startswith("    ") or "```" in line:
            if buf:
                yield first, " ".join(buf), False
                buf = []
            if is_row and not fenced:
                yield i, line, True
            continue
        if not buf:
            first = i
        buf.append(line.strip())
    if buf:
        yield first, " ".join(buf), False


def doc_defaults() -> Iterator[Stated]:
    """Every ``default X`` the docs state for an option (the patterns above)."""
    for path in doc_files():
        rel = path.relative_to(ROOT)
        for i, text, is_row in _paragraphs(path):
            where = f"{rel}:{i}"
            if is_row:
                cells = [c.strip() for c in text.strip().strip("|").split("|")]
                m = re.fullmatch(_OPTION, cells[0]) if len(cells) >= 2 else None
                if m:
                    for d in _DEFAULT.finditer(" ".join(cells[1:])):
                        yield Stated(where, m.group(1), d.group(1))
                    continue
            for m in re.finditer(_OPTIONS + r"\s*\((?P<said>[^()]*)\)", text):
                opts = re.findall(_OPTION, m.group(1))
                said = m.group("said")
                d = _DEFAULTS.search(said)
                if len(opts) > 1 and d:  # `--a` / `--b` (..., default 1 dB, 5°)
                    values = [v.split()[0] for v in d.group(1).split(",")]
                    yield from (Stated(where, o, v) for o, v in zip(opts, values, strict=True))
                    continue
                for d in _DEFAULT.finditer(said):
                    yield Stated(where, opts[0], d.group(1))


_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)(e[-+]?\d+)?(/\d+)?")


def _number(word: str) -> float | None:
    """``0.01`` → 0.01, ``5°`` / ``20s`` → 5 / 20 (a unit after the number), ``1/240`` → its
    value; else None."""
    m = _NUMBER.match(word)
    if not m or (m.end() < len(word) and word[m.end()].isdigit()):
        return None
    num, _, den = m.group(0).partition("/")
    return float(num) / float(den) if den else float(num)


def same_value(documented: str, stated: str) -> bool:
    """``0.01`` vs ``0.001``: numbers compared as numbers (units dropped), the rest as words."""
    a, b = documented.strip("`'\"."), stated.strip("`'\"")
    x, y = _number(a), _number(b)
    if x is not None and y is not None:
        return x == y
    return a == b


# -- command lines ----------------------------------------------------------------------------
#: placeholder → a value that parses where the placeholder stands
PLACEHOLDERS = {
    "FILE": "file.toml",
    "FILE.toml": "file.toml",
    "TABLE": "table.toml",
    "DIR": "dir",
    "DIR/NAME": "dir/name",
    "NAME": "name",
    "EPS": "0.001",
    "N": "2",
    "KT": "250",
    "FT": "15000",
    "MACH": "0.7",
    "M": "0.7",
    "AIRCRAFT": "A4",
    "CAMPAIGN.toml": "campaign.toml",
    "ADDRESS": "tcp://host:8786",
    "SECONDS": "60",
}


def _synopsis(text: str) -> str:
    """``run FILE [--out DIR] (--mach M | --kcas KT)`` → ``run FILE --out DIR --mach M``:
    optional parts kept, the first of each alternative taken (``up|down`` → ``up``)."""
    text = re.sub(r"\(([^()|]*)\|[^()]*\)", r"\1", text)
    text = text.replace("[", " ").replace("]", " ")
    return re.sub(r"(\S+?)\|\S+", r"\1", text)


@dataclass(frozen=True)
class CommandLine:
    """``text`` at ``where``; ``inline``: a mention in prose (``linval sweep``), which need
    not give the required arguments; ``shown``: the line the docs show after it when that is
    linval's one-line error (an example of a refusal: it may be the parser's)."""

    where: str
    text: str
    inline: bool = False
    shown: str | None = None

    def argv(self) -> list[str]:
        words = shlex.split(self.text)[1:]  # without "linval"
        return [PLACEHOLDERS.get(w, w) for w in words]


def _command(text: str) -> str | None:
    text = text.strip()
    for prefix in ("$ ", ".venv/bin/"):
        if text.startswith(prefix):
            text = text[len(prefix) :]
    if not text.startswith("linval "):
        return None
    text = _synopsis(text)
    for cut in (" #", " | ", " && ", " > ", " 2>"):
        text = text.split(cut)[0]
    text = text.strip().rstrip(";,.")
    if "…" in text or "..." in text:
        return None
    words = text.split()
    if len(words) < 2 or not re.fullmatch(r"[a-z][a-z-]*", words[1]):
        return None  # output ("linval check: A4 ...") or prose ("linval (own)", "COMMAND")
    return text


def doc_command_lines() -> Iterator[CommandLine]:
    """Every documented ``linval ...`` command line (the pattern above)."""
    for path in doc_files():
        rel = path.relative_to(ROOT)
        fence = None  # the open fence's language ("console", "sh", ""), None outside one
        lines = path.read_text(encoding="utf-8").splitlines()
        for i, line in enumerate(lines, 1):
            where = f"{rel}:{i}"
            if line.lstrip().startswith("```"):
                fence = line.strip()[3:].strip() if fence is None else None
                continue
            if fence is not None or line.startswith("    "):
                if fence == "console" and not line.startswith("$ "):
                    continue  # a console block's output
                indent = len(line) - len(line.lstrip())
                for nxt in lines[i:]:  # a synopsis continued on deeper-indented lines
                    if len(nxt) - len(nxt.lstrip()) <= indent or not nxt.strip():
                        break
                    if nxt.lstrip()[0] not in "[-(":
                        break
                    line += " " + nxt.strip()
                after = lines[i].strip() if i < len(lines) else ""
                shown = after if re.match(r"linval [a-z-]+: error: ", after) else None
                for part in re.split(r"&&|;", line):
                    cmd = _command(part)
                    if cmd:
                        yield CommandLine(where, cmd, shown=shown)
                continue
            for m in re.finditer(r"`(linval [^`]+)`", line):
                cmd = _command(m.group(1))
                if cmd:
                    yield CommandLine(where, cmd, inline=True)
