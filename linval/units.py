"""Physical constants and unit factors, each defined once (linval works in US units: ft, s, rad).

Every module that needs standard gravity, the degree or the knot takes it from here; the
linear toolkit's ``g`` arguments default to :data:`G0` and a derivative table's ``g`` key too.
"""

from __future__ import annotations

import math

#: One degree [rad].
DEG = math.pi / 180.0
#: Standard gravity [ft/s²] (the book's US-units value).
G0 = 32.174
#: One knot [ft/s].
KT = 1.6878099


# -- presentation ------------------------------------------------------------------------------
#: Display units: internal unit -> (display unit, factor).
#: Internal unit -> (display unit, factor) for console text: angles in degrees.
DISPLAY = {"rad": ("deg", 1 / DEG), "rad/s": ("deg/s", 1 / DEG)}


def format_value(v: float, unit: str) -> str:
    """``v`` in its display unit, four significant figures (``0.01 rad`` -> ``"0.573 deg"``)."""
    du, k = DISPLAY.get(unit, (unit, 1.0))
    return f"{v * k:.4g} {du}"
