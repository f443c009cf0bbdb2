"""The axis as data: which channels and modes belong to which inputs.

Longitudinal inputs (elevator ``eta``, throttle ``epsilon``) and lateral-directional ones
(aileron ``xi``, rudder ``zeta``) go through the same validation pipeline
(:mod:`linval.validation.validator`); what differs is looked up here by axis, never written
twice:

* :data:`AXIS_OF_INPUT` and :func:`axis_of` — the axis a manoeuvre drives;
* :data:`CHANNELS` and :func:`channels_for` — the channels compared by default per axis (from
  :mod:`linval.channels`);
* :data:`MODE_CHANNELS` and :func:`mode_channels` — the channels whose free response the mode
  estimate reads;
* :data:`MODE_AXIS` and :func:`poles_for` — the linear poles a flight of that axis looks for.

The models of an axis are built in :mod:`linval.validation.model`
(:func:`~linval.validation.model.lateral_validation_model`, and
:func:`~linval.validation.model.with_lateral`, the block-diagonal model that carries both axes:
states of either axis never feed the other, so the longitudinal transfer functions are
unchanged).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

from linval.channels import COMPARED

if TYPE_CHECKING:  # the model class imports python-control: only where a model is built
    pass

AXES: tuple[str, ...] = ("longitudinal", "lateral", "both")
AXIS_OF_INPUT: dict[str, str] = {
    "eta": "longitudinal",
    "epsilon": "longitudinal",
    "xi": "lateral",
    "zeta": "lateral",
}
#: Channels recorded on both sides and compared by default, per axis.
CHANNELS: dict[str, tuple[str, ...]] = COMPARED
#: Channels of the free response used to estimate the oscillatory modes, per axis.
MODE_CHANNELS: dict[str, tuple[str, ...]] = {
    "longitudinal": ("u", "alpha", "q", "theta"),
    "lateral": ("beta", "p", "r", "phi"),
}


#: The axis each named mode belongs to (modes named otherwise count as longitudinal, as
#: every mode did before the lateral axis).
MODE_AXIS: dict[str, str] = {
    "dutch roll": "lateral",
    "roll": "lateral",
    "spiral": "lateral",
    "heading": "lateral",
}


#: Real modes estimated from a free response (reported next to their eigenvalue).
REAL_ESTIMATED: tuple[str, ...] = ("roll", "spiral")


def poles_for(poles: Iterable[tuple[str, complex]], inputs: Iterable[str], modes=()):
    """The named linear poles whose mode belongs to the axis ``inputs`` drive (the mode
    estimate of a lateral flight looks for the Dutch roll, not the short period), plus the
    real roots of :data:`REAL_ESTIMATED` among ``modes`` (``Mode`` objects) for that axis."""
    axis = axis_of(inputs)

    def mine(name: str) -> bool:
        return axis == "both" or MODE_AXIS.get(name, "longitudinal") == axis

    out = [(n, p) for n, p in poles if mine(n)]
    out += [
        (m.name, complex(m.eigenvalues[0]))
        for m in modes
        if m.name in REAL_ESTIMATED and mine(m.name) and len(m.eigenvalues) == 1
    ]
    return out


def axis_of(inputs: Iterable[str]) -> str:
    """``"longitudinal"``, ``"lateral"`` or ``"both"`` for a set of canonical input names
    (longitudinal when none is driven)."""
    axes = {AXIS_OF_INPUT[i] for i in inputs}
    if len(axes) == 2:
        return "both"
    return axes.pop() if axes else "longitudinal"


def channels_for(inputs: Iterable[str]) -> tuple[str, ...]:
    """The default compared channels of a manoeuvre driving ``inputs``."""
    axis = axis_of(inputs)
    if axis == "both":
        return CHANNELS["longitudinal"] + CHANNELS["lateral"]
    return CHANNELS[axis]


def mode_channels(inputs: Iterable[str]) -> tuple[str, ...]:
    """The channels the mode estimate reads for a manoeuvre driving ``inputs``."""
    axis = axis_of(inputs)
    if axis == "both":
        return MODE_CHANNELS["longitudinal"] + MODE_CHANNELS["lateral"]
    return MODE_CHANNELS[axis]


#: Modes whose estimate from the free response is judged, per input: an elevator input excites
#: the short period (and, given time, the phugoid); a throttle input mainly the phugoid.
JUDGED_MODES: dict[str, set[str]] = {
    "eta": {"short period", "phugoid"},
    "epsilon": {"phugoid"},
    "xi": {"dutch roll"},
    "zeta": {"dutch roll"},
}
