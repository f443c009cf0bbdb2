"""The derivative tables the generator tests build aircraft from (examples/derivatives/)."""

from __future__ import annotations

import dataclasses

from linval.generate import load_spec
from tests.helpers import ROOT

TABLES = ROOT / "examples" / "derivatives"
F104 = TABLES / "cook_f104.toml"
NAVION = TABLES / "nelson_navion.toml"
NAVION_LATERAL = TABLES / "nelson_navion_lateral.toml"


def _spec(**changes):
    spec = load_spec(NAVION)
    return dataclasses.replace(spec, **changes) if changes else spec
