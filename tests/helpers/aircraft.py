"""User aircraft for the aircraft-path tests: a JSBSim root made of a copy of a bundled one."""

from __future__ import annotations

import shutil
from pathlib import Path


def _bundled():
    from linval.nonlinear.catalogue import BUNDLED_ROOT

    return BUNDLED_ROOT


def _jsbsim_root(tmp_path: Path, name: str = "myjet", base: str = "A4") -> Path:
    """A JSBSim root (aircraft/NAME/NAME.xml, engine/, systems/) holding a renamed copy of a
    bundled aircraft whose engines come from the root's own engine/ folder."""
    root = tmp_path / "root"
    src = _bundled() / "aircraft" / base
    dst = root / "aircraft" / name
    shutil.copytree(src, dst)
    (dst / f"{base}.xml").rename(dst / f"{name}.xml")
    shutil.copytree(_bundled() / "engine", root / "engine")
    (root / "systems").mkdir()
    return root
