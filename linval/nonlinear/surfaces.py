"""The control surfaces at a trim: command → surface maps, and the travel left either way.

The FCS maps a normalised command to the surface through an asymmetric scale (positive side ×
max deflection, negative side × |min|), so :func:`elevator_map` measures the static command →
surface map at the trim by probing the FCS with the airframe frozen, at every kink
(:class:`ElevatorMap`, cached per condition); :func:`linval.nonlinear.fly.fly` inverts it, so
the surface moves by the requested radians exactly (to round-off) for direct-linkage aircraft.
:func:`lateral_map` does the same for the aileron and the rudder (:data:`LATERAL_CONTROLS`),
and :func:`lateral_surface_travel` gives a surface's trim position and its limits, which the
input checks (:func:`linval.inputs.check_at_trim`) hold a manoeuvre within.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from linval.condition import OperatingPoint
from linval.errors import PropertyError
from linval.nonlinear.session import Session
from linval.nonlinear.trim import restore_trim

#: Elevator probe: frames run per command (direct linkages settle in one) and the settling test.
_PROBE_MAX_FRAMES = 480
_PROBE_SETTLED = 1e-13


@dataclass(frozen=True, eq=False)
class ElevatorMap:
    """Static map from ``fcs/elevator-cmd-norm`` to ``fcs/elevator-pos-rad`` at a trim.

    Parameters
    ----------
    cmd : ndarray
        Elevator commands probed, increasing [1].
    rad : ndarray
        Surface position reached for each [rad], strictly monotone.
    """

    cmd: np.ndarray
    rad: np.ndarray

    def command_for(self, eta_abs) -> np.ndarray:
        """Commands that put the surface at ``eta_abs`` [rad], clipped to the reachable range."""
        order = np.argsort(self.rad)
        return np.interp(eta_abs, self.rad[order], self.cmd[order])

    @property
    def range_rad(self) -> tuple[float, float]:
        """Reachable surface positions [rad]."""
        return float(self.rad.min()), float(self.rad.max())


def elevator_map(session: Session, op: OperatingPoint) -> ElevatorMap:
    """Measure the elevator command → surface map at ``op`` (cached per condition).

    The airframe is frozen (``FGPropagate`` disabled), every probe command is held until the
    surface settles, and the session is restored to the trim afterwards. The probe grid holds
    every kink of a piecewise-linear FCS scale: the command that zeroes the trim sum (the
    asymmetric scale's corner) and those that reach ±1 (the clip).
    """
    if not session.has("fcs/elevator-pos-rad"):
        raise PropertyError(
            f"{session.name} has no fcs/elevator-pos-rad; linval can only fly "
            "aircraft whose elevator is in radians (see `linval aircraft`)"
        )
    return _surface_map(
        session,
        op,
        "fcs/elevator-cmd-norm",
        "fcs/elevator-pos-rad",
        op.controls["pitch_trim_cmd_norm"],
    )


def lateral_map(session: Session, op: OperatingPoint, which: str) -> ElevatorMap:
    """The aileron (``which="xi"``) or rudder (``"zeta"``) command → surface map at ``op``,
    measured as :func:`elevator_map` measures the elevator's (the same class of map)."""
    cmd, pos, trim_prop = LATERAL_CONTROLS[which]
    for prop in (cmd, pos):
        if not session.has(prop):
            raise PropertyError(
                f"{session.name} has no {prop}; linval cannot fly "
                f"{'an aileron' if which == 'xi' else 'a rudder'} input in "
                "radians on it"
            )
    cached = session.cache.get(("surface_map", cmd, op.condition, op.dt))
    if cached is not None:
        return cached
    restore_trim(session, op)  # the trim's own roll/yaw trim command is the map's kink
    trim_cmd = session.get(trim_prop) if session.has(trim_prop) else 0.0
    return _surface_map(session, op, cmd, pos, trim_cmd)


def lateral_surface_travel(
    session: Session, op: OperatingPoint, which: str
) -> tuple[float, float, float]:
    """``(trim position, lowest, highest)`` of the aileron (``"xi"``) or rudder (``"zeta"``)
    surface at ``op`` [rad] (the map's reachable range; cached with it)."""
    smap = lateral_map(session, op, which)
    key = ("surface_trim", which, op.condition, op.dt)
    if key not in session.cache:
        restore_trim(session, op)
        session.cache[key] = session.get(LATERAL_CONTROLS[which][1])
    lo, hi = smap.range_rad
    return session.cache[key], lo, hi


def _surface_map(
    session: Session, op: OperatingPoint, cmd_prop: str, pos_prop: str, trim_cmd: float
) -> ElevatorMap:
    """Probe ``cmd_prop`` → ``pos_prop`` with the airframe frozen (cached per condition)."""
    key = ("surface_map", cmd_prop, op.condition, op.dt)
    cached = session.cache.get(key)
    if cached is not None:
        return cached
    grid = np.concatenate(
        [np.linspace(-1.0, 1.0, 41), [0.0, -trim_cmd, 1 - trim_cmd, -1 - trim_cmd]]
    )
    grid = np.unique(np.clip(grid, -1.0, 1.0))
    restore_trim(session, op)
    cmd = session.node(cmd_prop)
    pos = session.node(pos_prop)
    propagate = "simulation/models/FGPropagate/enabled"
    rad = np.empty_like(grid)
    session.set(propagate, 0)
    try:
        for i, c in enumerate(grid):
            cmd.set_double_value(float(c))
            last = math.inf
            for _ in range(_PROBE_MAX_FRAMES):
                session.fdm.run()
                now = pos.get_double_value()
                if abs(now - last) <= _PROBE_SETTLED:
                    break
                last = now
            rad[i] = now
    finally:
        cmd.set_double_value(0.0)
        session.set(propagate, 1)
        restore_trim(session, op)
    # keep the strictly monotone part (flat saturated ends carry no information)
    keep = np.concatenate([[True], np.abs(np.diff(rad)) > 1e-12])
    if keep.sum() < 2 or np.ptp(rad) < 1e-6:
        raise PropertyError(
            f"{cmd_prop} does not move {pos_prop} on {session.name} "
            f"(it stays at {rad[0]:.4g} rad over the whole command range): its FCS drives "
            "another property, so linval cannot command the elevator in radians; pick an "
            "aircraft with a direct pitch channel (`linval aircraft --direct`)"
        )
    emap = ElevatorMap(grid[keep], rad[keep])
    session.cache[key] = emap
    return emap


#: The lateral inputs: command property and surface property (the surface is what the
#: aerodynamics read, see linval.nonlinear.lateral), and the trim command summed with it.
LATERAL_CONTROLS = {
    "xi": ("fcs/aileron-cmd-norm", "fcs/left-aileron-pos-rad", "fcs/roll-trim-cmd-norm"),
    "zeta": ("fcs/rudder-cmd-norm", "fcs/rudder-pos-rad", "fcs/yaw-trim-cmd-norm"),
}
