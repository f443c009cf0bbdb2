"""The channels linval records and compares: one table, every other channel list derives from it.

Each :class:`Channel` has its name (the key in a :class:`~linval.response.Response`, a summary
column's prefix, a model output's name), its unit in linval's internal units (ft, s, rad,
lbf; the throttle as a fraction of the lever travel), its label, its axis, whether it is an
input, whether JSBSim records it and the linear model compares it by default, and its quiet
floor: the RMS below which a response counts as not excited (a number below it is noise, not a
motion: the linear model of a channel that moves 1e-12 ft/s is not judged on it).

To add a channel: a row here, a JSBSim property to read in :mod:`linval.nonlinear.fly`, and
the model's output row in :mod:`linval.validation.model`.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Channel:
    """One row of :data:`TABLE` (see the module docstring)."""

    name: str
    unit: str
    label: str
    axis: str  #: "longitudinal" or "lateral"
    input: bool = False  #: a control input (elevator, throttle, aileron, rudder)
    recorded: bool = True  #: JSBSim records it in every flight of its axis
    compared: bool = True  #: compared by default for an input of its axis
    drawn: bool = True  #: drawn in a case figure
    quiet_floor: float | None = None  #: RMS below which it is not excited


_L, _Y = "longitudinal", "lateral"

#: Every channel, in the order responses, tables and figures list them.
TABLE: tuple[Channel, ...] = (
    # longitudinal (Cook's body axes, perturbations from the trim)
    Channel("u", "ft/s", "axial velocity u", _L, quiet_floor=1e-6),
    Channel("w", "ft/s", "normal velocity w", _L, drawn=False, quiet_floor=1e-6),
    Channel("alpha", "rad", "incidence α", _L, quiet_floor=1e-9),
    Channel("q", "rad/s", "pitch rate q", _L, quiet_floor=1e-9),
    Channel("theta", "rad", "pitch attitude θ", _L, quiet_floor=1e-9),
    Channel("h", "ft", "height h", _L, quiet_floor=1e-6),
    Channel("gamma", "rad", "flight-path angle γ", _L, quiet_floor=1e-9),
    Channel("tau", "lbf", "thrust τ", _L, quiet_floor=1e-4),
    Channel("az", "ft/s^2", "normal acceleration a_z", _L, quiet_floor=1e-6),
    Channel("V", "ft/s", "airspeed V", _L, compared=False, drawn=False, quiet_floor=1e-6),
    Channel("eta", "rad", "elevator η", _L, input=True, compared=False, drawn=False),
    Channel("epsilon", "1", "throttle ε", _L, input=True, compared=False, drawn=False),
    # lateral-directional (docs/lateral.md)
    Channel(
        "v",
        "ft/s",
        "side velocity v",
        _Y,
        recorded=False,
        compared=False,
        drawn=False,
        quiet_floor=1e-6,
    ),  # the model's state; JSBSim records β
    Channel("beta", "rad", "sideslip β", _Y, quiet_floor=1e-9),
    Channel("p", "rad/s", "roll rate p", _Y, quiet_floor=1e-9),
    Channel("r", "rad/s", "yaw rate r", _Y, quiet_floor=1e-9),
    Channel("phi", "rad", "bank angle φ", _Y, quiet_floor=1e-9),
    Channel("psi", "rad", "heading ψ", _Y, quiet_floor=1e-9),
    Channel("ay", "ft/s^2", "lateral acceleration a_y", _Y, quiet_floor=1e-6),
    Channel("xi", "rad", "aileron ξ", _Y, input=True, compared=False, drawn=False),
    Channel("zeta", "rad", "rudder ζ", _Y, input=True, compared=False, drawn=False),
)

#: Channel by name.
BY_NAME: dict[str, Channel] = {c.name: c for c in TABLE}
#: Units by channel name.
UNITS: dict[str, str] = {c.name: c.unit for c in TABLE}
#: Labels by channel name, for tables and axis labels.
LABELS: dict[str, str] = {c.name: c.label for c in TABLE}
#: Quiet floors by channel name (channels without one use 1e-9).
QUIET_FLOOR: dict[str, float] = {c.name: c.quiet_floor for c in TABLE if c.quiet_floor is not None}
#: The outputs compared by default, per axis.
COMPARED: dict[str, tuple[str, ...]] = {
    axis: tuple(c.name for c in TABLE if c.axis == axis and c.compared) for axis in (_L, _Y)
}
#: What JSBSim records, per axis, in order (outputs, then the inputs).
RECORDED: dict[str, tuple[str, ...]] = {
    axis: tuple(c.name for c in TABLE if c.axis == axis and c.recorded) for axis in (_L, _Y)
}
#: Channels drawn in a case figure, in this order (w is left out: α = w/V0 shows it).
DRAWN: tuple[str, ...] = tuple(c.name for c in TABLE if c.drawn)
#: Every input, in the order panels and tables show them.
INPUT_CHANNELS: tuple[str, ...] = tuple(c.name for c in TABLE if c.input)
