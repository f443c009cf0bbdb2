"""Names a package hands on from its submodules, imported on first use.

A package face that imported its submodules eagerly would make every ``import`` of one of them
pay for all (matplotlib for console text, jsbsim for the aircraft catalogue). Instead::

    __getattr__, __dir__ = lazy_names(__name__, {"Name": "package.module", ...})

The first look-up of a name imports its module and keeps the value in the package, so later
look-ups are plain attribute reads.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping
from typing import Any


def lazy_names(
    package: str, where: Mapping[str, str]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The ``__getattr__`` and ``__dir__`` of ``package`` for the names ``where`` maps to
    the modules that define them."""

    def __getattr__(name: str) -> Any:
        module = where.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module), name)
        vars(sys.modules[package])[name] = value  # once: later look-ups find it there
        return value

    def __dir__() -> list[str]:
        return sorted([*vars(sys.modules[package]), *where])

    return __getattr__, __dir__
