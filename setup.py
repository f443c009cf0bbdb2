"""Build hook: the wheel carries linval's JSBSim models and the examples as package data.

``jsbsim_models/`` and ``examples/`` stay at the top of the repository (where the docs and the
tests name them); a non-editable build copies both into ``linval/_data/``, where
:func:`linval.paths.data_dir` finds them when linval runs from a wheel. Everything else is in
``pyproject.toml``.
"""

from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

DATA = ("jsbsim_models", "examples")


class BuildPyWithData(build_py):
    def run(self):
        super().run()
        if getattr(self, "editable_mode", False):
            return  # an editable install reads the repository's own directories
        here = Path(__file__).resolve().parent
        for name in DATA:
            src = here / name
            if not src.is_dir():
                raise SystemExit(f"setup.py: {src} is missing (an sdist must include it)")
            for f in sorted(src.rglob("*")):
                if f.is_file() and "__pycache__" not in f.parts:
                    dst = Path(self.build_lib) / "linval" / "_data" / name / f.relative_to(src)
                    self.mkpath(str(dst.parent))
                    self.copy_file(str(f), str(dst))


setup(cmdclass={"build_py": BuildPyWithData})
