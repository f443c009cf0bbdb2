"""Helpers shared by test files (no test file imports another): the checkout's paths here,
the rest in the modules beside this one."""

from pathlib import Path

#: The tests folder and the checkout it sits in.
TESTS = Path(__file__).resolve().parents[1]
ROOT = TESTS.parent
