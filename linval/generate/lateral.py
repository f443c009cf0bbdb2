"""A derivative table's lateral part: from a ``linval tf`` lateral file or an inline ``[lateral]``.

:func:`lateral_table` returns the lateral derivatives (unprimed, per ft/s of v) and where they
came from, after checking that their flight condition is the longitudinal table's and their
inertia ``[jsbsim]``'s. Called by :func:`linval.generate.spec.load_spec`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from linval.errors import ConfigError, unknown
from linval.generate.table import (
    CONDITION_RTOL,
    G_STANDARD,
    LATERAL_KEYS,
    LATERAL_TABLE_KEYS,
    number,
    read_toml,
)


def lateral_table(
    data: Mapping[str, Any],
    js: Mapping[str, Any],
    path: Path,
    condition: Mapping[str, float],
    inertia: dict[str, float],
) -> tuple[dict[str, float], str]:
    """The lateral derivatives of a table: ``[jsbsim] lateral = "FILE"`` (a ``linval tf``
    lateral model file, relative to the table) or an inline ``[lateral]`` table.

    Returns the derivatives (:data:`LATERAL_KEYS`, unprimed, per ft/s of v) and their source
    (the file name, or ``"[lateral]"``), or ``({}, "")`` for a longitudinal-only table. The
    lateral table's flight condition must be the longitudinal one's (``V0``, ``theta_e``,
    ``gamma_e``, ``g`` to :data:`CONDITION_RTOL`, the defaults of a ``linval tf`` file for
    missing ones) and its inertia ``[jsbsim]``'s; ``inertia`` is completed from it.
    """
    f = str(path)
    ref = js.get("lateral")
    if ref is not None and "lateral" in data:
        raise ConfigError(
            f,
            "jsbsim.lateral",
            "give the lateral derivatives as a file "
            "(jsbsim.lateral) or as a [lateral] table, not both",
        )
    if ref is None and "lateral" not in data:
        return {}, ""
    if ref is None:
        t, lf, prefix, source = data["lateral"], f, "lateral", "[lateral]"
        if not isinstance(t, dict):
            raise ConfigError(f, "lateral", "must be a table ([lateral])")
        t = {"axis": "lateral", **t}
    else:
        if not isinstance(ref, str) or not ref:
            raise ConfigError(
                f,
                "jsbsim.lateral",
                f"must be a file name (a lateral derivative "
                f"table, relative to {path.name}), got {ref!r}",
            )
        lpath = path.parent / ref
        lf, prefix, source = str(lpath), "derivatives", Path(ref).name
        t = read_toml(lpath, referenced_by=(f, "jsbsim.lateral")).get("derivatives")
        if not isinstance(t, dict):
            raise ConfigError(
                lf,
                "derivatives",
                'a lateral derivative table needs a [derivatives] table with axis = "lateral"',
            )
    if t.get("axis") != "lateral":
        raise ConfigError(
            lf,
            f"{prefix}.axis",
            f'must be "lateral" for lateral derivatives, got {t.get("axis")!r}',
        )
    if t.get("notation", "american") != "american":
        raise ConfigError(
            lf, f"{prefix}.notation", unknown("notation", str(t.get("notation")), ["american"])
        )
    inputs = t.get("inputs", ["xi", "zeta"])
    if not isinstance(inputs, list) or not set(inputs) <= {"xi", "zeta"}:
        raise ConfigError(
            lf,
            f"{prefix}.inputs",
            f"the generated aircraft has the inputs xi (aileron) and zeta (rudder); got {inputs!r}",
        )
    valid = {*(f"{r}{c}" for r in "YLN" for c in ("v", "p", "r", "beta", *inputs))}
    for key in t:
        if key not in valid and key not in LATERAL_TABLE_KEYS:
            raise ConfigError(
                lf,
                f"{prefix}.{key}",
                unknown("lateral derivative", key, (*valid, *LATERAL_TABLE_KEYS)),
            )
    got = {k: number(lf, f"{prefix}.{k}", t[k]) for k in valid if k in t}
    # the lateral table must describe the longitudinal table's flight condition (a missing
    # key: a linval tf file's default, or, inline, the longitudinal table's own value)
    file_defaults = {"theta_e": 0.0, "gamma_e": 0.0, "g": G_STANDARD}
    for key, want in condition.items():
        deg = key in ("theta_e", "gamma_e")
        if key in t:
            have = number(lf, f"{prefix}.{key}", t[key])
            have = math.radians(have) if deg else have
        elif ref is None:
            continue
        elif key in file_defaults:
            have = file_defaults[key]
        else:
            raise ConfigError(lf, f"{prefix}.{key}", "missing")
        if not abs(have - want) <= CONDITION_RTOL * max(1.0, abs(want)):
            a, b = (math.degrees(have), math.degrees(want)) if deg else (have, want)
            unit = " deg" if deg else ""
            raise ConfigError(
                lf,
                f"{prefix}.{key}",
                f"{key} = {a!r}{unit} differs from "
                f"{path.name}'s {b!r}{unit}: the lateral and longitudinal "
                "derivatives must describe one flight condition",
            )
    for key, jkey in (("Ix", "Ixx"), ("Iz", "Izz"), ("Ixz", "Ixz")):
        if key in t:
            have = number(lf, f"{prefix}.{key}", t[key])
            if jkey in js and not math.isclose(have, inertia[jkey], rel_tol=CONDITION_RTOL):
                raise ConfigError(
                    lf,
                    f"{prefix}.{key}",
                    f"{key} = {have!r} differs from "
                    f"jsbsim.{jkey} = {inertia[jkey]!r} in {path.name}",
                )
            inertia[jkey] = have
    from linval.linear.lateral import per_side_velocity

    got = per_side_velocity(got, condition["V0"], file=lf, prefix=f"{prefix}.")
    primed = t.get("primed", False)
    if not isinstance(primed, bool):
        raise ConfigError(lf, f"{prefix}.primed", f"must be true or false, got {primed!r}")
    if primed and inertia["Ixz"]:
        # unprime: L = L′ − (Ixz/Ix) N′, N = N′ − (Ixz/Iz) L′ (the inverse of linear.primed)
        ix, iz, ixz = inertia["Ixx"], inertia["Izz"], inertia["Ixz"]
        if not (ix > 0 and iz > 0):
            raise ConfigError(f, "jsbsim.Ixx", "primed derivatives with Ixz ≠ 0 need Ixx and Izz")
        for c in ("v", "p", "r", "xi", "zeta"):
            lp, np_ = got.get(f"L{c}", 0.0), got.get(f"N{c}", 0.0)
            got[f"L{c}"], got[f"N{c}"] = lp - ixz / ix * np_, np_ - ixz / iz * lp
    return {k: got.get(k, 0.0) for k in LATERAL_KEYS}, source
