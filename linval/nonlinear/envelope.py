"""The flight envelope: limits beyond which a flight stops being a small-perturbation experiment.

:func:`envelope` builds the :class:`Envelope` of an aircraft about a trim: the incidence range
of its aerodynamic tables capped at sane stall limits (:data:`STALL_ALPHA_MAX`,
:data:`STALL_ALPHA_MIN`), a height above the terrain (:data:`GROUND_MARGIN_FT`), an overspeed
Mach, and the divergence bounds on speed and pitch rate. :func:`linval.nonlinear.fly.fly`
checks the last sample of every block of :data:`CHECK_BLOCK_S` as it flies
(:func:`last_sample_check`: a diverging flight stops soon) and the whole record, vectorised, at
the end (:func:`outside_envelope`, and :func:`first_violation` to say where and why): the flight is
cut at its first sample outside, whatever the block.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from linval.condition import OperatingPoint
from linval.nonlinear.session import Session

#: The envelope is checked on the last sample of every block of this many seconds, and on the
#: whole record, vectorised, at the end: a flight is truncated at its first sample outside the
#: envelope whatever the block; the block bounds how far a diverging flight runs on.
CHECK_BLOCK_S = 1.0
#: Absolute stall limit [rad] when the aerodynamic tables reach further (or say nothing).
STALL_ALPHA_MAX = math.radians(25.0)
STALL_ALPHA_MIN = math.radians(-15.0)
#: Height above the terrain counted as ground contact [ft].
GROUND_MARGIN_FT = 50.0
#: Divergence: speed perturbation beyond this fraction of V0, or pitch rate beyond [rad/s].
DIVERGED_SPEED_FRACTION = 0.5
DIVERGED_Q = 2.0
#: Overspeed: Mach above the aerodynamic tables' range, or trim Mach + this margin if larger.
OVERSPEED_MARGIN_MACH = 0.3


@dataclass(frozen=True)
class Envelope:
    """Limits beyond which a flight stops being a small-perturbation experiment.

    Parameters
    ----------
    alpha_min, alpha_max : float
        Incidence limits [rad]: the aerodynamic tables' range capped at the sane limits.
    h_min_ft : float
        Lowest height above sea level allowed [ft] (terrain + margin).
    mach_max : float
        Highest Mach number allowed [1].
    v_max : float
        ``mach_max`` as a true airspeed with the trim's speed of sound [ft/s] (what is
        checked: one property read less per step; the speed of sound hardly moves in a
        small-perturbation flight).
    v_dev_max : float
        Largest |V − V0| before the flight counts as diverged [ft/s].
    q_max : float
        Largest |q| before the flight counts as diverged [rad/s].
    """

    alpha_min: float
    alpha_max: float
    h_min_ft: float
    mach_max: float
    v_dev_max: float
    v_max: float = math.inf
    q_max: float = DIVERGED_Q


def _table_ranges(xml: Path) -> dict[str, tuple[float, float]]:
    """Range of the row breakpoints of every aerodynamic table, by independent variable."""
    out: dict[str, tuple[float, float]] = {}
    try:
        aero = ET.parse(xml).getroot().find("aerodynamics")
    except (ET.ParseError, OSError):
        return out
    if aero is None:
        return out
    for table in aero.iter("table"):
        row = [v for v in table.findall("independentVar") if v.get("lookup", "row") == "row"]
        data = table.find("tableData")
        if not row or data is None or not data.text:
            continue
        var = (row[0].text or "").strip()
        lines = [ln.split() for ln in data.text.strip().splitlines() if ln.split()]
        ncol = len(table.findall("independentVar"))
        first = lines[1:] if ncol >= 2 and len(lines) > 1 else lines
        try:
            bps = [float(ln[0]) for ln in first]
        except ValueError:
            continue
        lo, hi = out.get(var, (math.inf, -math.inf))
        out[var] = (min(lo, min(bps)), max(hi, max(bps)))
    return out


def envelope(session: Session, op: OperatingPoint) -> Envelope:
    """The :class:`Envelope` of ``session``'s aircraft about ``op`` (from its aero tables)."""
    key = ("envelope", op.condition)
    if key in session.cache:
        return session.cache[key]
    ranges = _table_ranges(Path(session.info.path))
    a_lo, a_hi = ranges.get("aero/alpha-rad", (-math.inf, math.inf))
    if "aero/alpha-deg" in ranges:
        d_lo, d_hi = ranges["aero/alpha-deg"]
        a_lo, a_hi = max(a_lo, math.radians(d_lo)), min(a_hi, math.radians(d_hi))
    m_hi = ranges.get("velocities/mach", (0.0, 0.0))[1]
    terrain = (
        session.get("position/terrain-elevation-asl-ft")
        if session.has("position/terrain-elevation-asl-ft")
        else 0.0
    )
    mach_max = max(m_hi, op.states["mach"] + OVERSPEED_MARGIN_MACH)
    env = Envelope(
        alpha_min=max(a_lo, STALL_ALPHA_MIN),
        alpha_max=min(a_hi, STALL_ALPHA_MAX),
        h_min_ft=terrain + GROUND_MARGIN_FT,
        mach_max=mach_max,
        v_dev_max=DIVERGED_SPEED_FRACTION * op.V0,
        v_max=mach_max * op.V0 / op.states["mach"],
    )
    session.cache[key] = env
    return env


def outside_envelope(block: np.ndarray, col: dict[str, int], env: Envelope, trim_v: float) -> bool:
    """Fast test: does any sample of ``block`` leave ``env``? (two reductions, no copies)

    A NaN anywhere makes its column's min and max NaN and an infinity makes one of them
    infinite, so "every extreme is finite" is "every sample is finite".
    """
    lo, hi = block.min(axis=0), block.max(axis=0)
    a, v, q = col["alpha"], col["V"], col["q"]
    return bool(
        not (np.isfinite(lo).all() and np.isfinite(hi).all())
        or hi[a] > env.alpha_max
        or lo[a] < env.alpha_min
        or lo[col["h"]] < env.h_min_ft
        or hi[v] > env.v_max
        or max(hi[v] - trim_v, trim_v - lo[v]) > env.v_dev_max
        or max(hi[q], -lo[q]) > env.q_max
    )


def first_violation(
    block: np.ndarray, col: dict[str, int], env: Envelope, trim_v: float, t: np.ndarray
):
    """(index, kind, message) of the first sample in ``block`` outside ``env``, or None."""
    a, h = block[:, col["alpha"]], block[:, col["h"]]
    checks = (
        ("diverged", ~np.all(np.isfinite(block), axis=1), "non-finite state"),
        (
            "stall",
            (a > env.alpha_max) | (a < env.alpha_min),
            f"incidence left {math.degrees(env.alpha_min):.1f}..{math.degrees(env.alpha_max):.1f}"
            " deg (stall or beyond the aerodynamic tables)",
        ),
        ("ground", h < env.h_min_ft, f"height fell below {env.h_min_ft:.0f} ft (ground)"),
        ("overspeed", block[:, col["V"]] > env.v_max, f"Mach exceeded {env.mach_max:.2f}"),
        (
            "diverged",
            (np.abs(block[:, col["V"]] - trim_v) > env.v_dev_max)
            | (np.abs(block[:, col["q"]]) > env.q_max),
            f"speed moved by more than {env.v_dev_max:.0f} ft/s or |q| > {env.q_max:g} rad/s",
        ),
    )
    best = None
    for kind, bad, msg in checks:
        idx = np.flatnonzero(bad)
        if idx.size and (best is None or idx[0] < best[0]):
            best = (int(idx[0]), kind, msg)
    if best is None:
        return None
    i, kind, msg = best
    return i, kind, f"{kind} at t = {t[i]:.3f} s: {msg}"


def last_sample_check(env: Envelope, v_trim: float, a: int, h: int, v: int, q: int):
    """``check(row) -> bool``: is this one sample (a sequence of reads, with α, h, V and q at
    indices ``a, h, v, q``) outside ``env``, or not finite?"""
    a_lo, a_hi, h_min, v_max = env.alpha_min, env.alpha_max, env.h_min_ft, env.v_max
    v_lo, v_hi, q_max = v_trim - env.v_dev_max, v_trim + env.v_dev_max, env.q_max
    isfinite, fsum = math.isfinite, math.fsum

    def check(row) -> bool:
        return not (
            a_lo <= row[a] <= a_hi
            and row[h] >= h_min
            and row[v] <= v_max
            and v_lo <= row[v] <= v_hi
            and -q_max <= row[q] <= q_max
            and isfinite(fsum(row))
        )

    return check
