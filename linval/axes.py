"""The axis as data: which channels, modes and linear model belong to which inputs.

Longitudinal inputs (elevator ``eta``, throttle ``epsilon``) and lateral-directional ones
(aileron ``xi``, rudder ``zeta``) go through the same validation pipeline
(:mod:`linval.validate`); what differs is looked up here by axis, never written twice:

* :data:`AXIS_OF_INPUT` and :func:`axis_of` — the axis a manoeuvre drives;
* :data:`CHANNELS` — the channels compared by default per axis;
* :data:`MODE_CHANNELS` — the channels whose free response the mode estimate reads;
* :func:`lateral_validation_model` and :func:`with_lateral` — the lateral model of a trim and
  the block-diagonal model that carries both axes (states of either axis never feed the other,
  so the longitudinal transfer functions are unchanged).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np

from linval.errors import LinvalError

if TYPE_CHECKING:  # the model class imports python-control: only where a model is built
    from linval.linear.model import LinearModel

AXES: tuple[str, ...] = ("longitudinal", "lateral", "both")
AXIS_OF_INPUT: dict[str, str] = {
    "eta": "longitudinal",
    "epsilon": "longitudinal",
    "xi": "lateral",
    "zeta": "lateral",
}
#: Channels recorded on both sides and compared by default, per axis.
CHANNELS: dict[str, tuple[str, ...]] = {
    "longitudinal": ("u", "w", "alpha", "q", "theta", "h", "gamma", "tau", "az"),
    "lateral": ("beta", "p", "r", "phi", "psi", "ay"),
}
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


def lateral_validation_model(session, op) -> LinearModel:
    """The lateral model linval validates with, at the trim ``op`` of ``session``.

    :func:`linval.nonlinear.lateral.linearize_axis` (``in_place``: the session is an
    analysis instance) with ψ, outputs ``beta = v/V0`` [rad], ``p, r`` [rad/s], ``phi, psi``
    [rad] and ``ay`` [ft/s²], the body-y specific force at the c.g.
    ``a_y = v̇ + Ue r − We p − g′ cos θe φ`` (what JSBSim's ``forces/fby-total-lbs`` over the
    mass is: the φ column of v̇ is gravity alone), with its D row.
    """
    from linval.linear.model import LinearModel
    from linval.nonlinear.lateral import linearize_axis

    m = linearize_axis(session, op, "lateral", heading=True, in_place=True)
    outputs, C, D, units = lateral_outputs(m, op)
    return LinearModel.from_matrices(
        m.A,
        m.B,
        C,
        D,
        states=m.states,
        inputs=m.inputs,
        outputs=outputs,
        units=units,
        name=m.name,
        condition=m.condition,
    )


#: The lateral outputs of linval's models, in order (:func:`lateral_outputs`).
LATERAL_OUTPUTS: tuple[str, ...] = ("beta", "p", "r", "phi", "psi", "ay")


def lateral_outputs(m: LinearModel, op) -> tuple[list[str], np.ndarray, np.ndarray, dict]:
    """The C and D rows of :data:`LATERAL_OUTPUTS` for a model with the states ``v, p, r,
    phi, psi`` (lateral or 6-DoF, engine states or not): ``beta = v/V0``, the rates and
    angles, and ``a_y = v̇ + Ue r − We p − g′ cos θe φ`` from the model's *final* ``v̇`` row
    (θ and φ enter v̇ through gravity only, which an accelerometer does not feel).

    Returns
    -------
    outputs, C, D, units
    """
    A, B = m.A, m.B
    iv, ip, ir, iphi = (m.state_index(s) for s in ("v", "p", "r", "phi"))
    n = len(m.states)
    rows = {name: np.eye(n)[m.state_index(name)] for name in ("p", "r", "phi", "psi")}
    beta = np.zeros(n)
    beta[iv] = 1.0 / op.V0
    ay = A[iv].copy()
    ay[ir] += op.Ue
    ay[ip] -= op.We
    ay[iphi] = 0.0
    if "theta" in m.states:  # 6-DoF: θ through gravity, ψ through the Coriolis term only
        ay[m.state_index("theta")] = 0.0
    ay[m.state_index("psi")] = 0.0
    C = np.array([beta, rows["p"], rows["r"], rows["phi"], rows["psi"], ay])
    D = np.zeros((len(LATERAL_OUTPUTS), len(m.inputs)))
    D[-1] = B[iv]
    return list(LATERAL_OUTPUTS), C, D, {"ay": "ft/s^2", "beta": "rad"}


def with_lateral_outputs(model: LinearModel, op) -> LinearModel:
    """``model`` (6-DoF) with the outputs :data:`LATERAL_OUTPUTS` appended; build it after
    every augmentation that touches A, as ``az``."""
    from linval.linear.augment import add_output

    names, C, D, units = lateral_outputs(model, op)
    for name, c, d in zip(names, C, D, strict=True):
        model = add_output(model, name, c, d, unit=units.get(name, ""))
    return model


def with_lateral(longitudinal: LinearModel, lateral: LinearModel) -> LinearModel:
    """The block-diagonal model of both axes: states, inputs and outputs of each, in order.

    Raises
    ------
    LinvalError
        If the two share a state, input or output name.
    """
    from scipy.linalg import block_diag

    from linval.linear.model import LinearModel

    for kind in ("states", "inputs", "outputs"):
        common = set(getattr(longitudinal, kind)) & set(getattr(lateral, kind))
        if common:
            raise LinvalError(
                f"cannot combine the axes: both models have the {kind} {sorted(common)}"
            )
    return LinearModel.from_matrices(
        block_diag(longitudinal.A, lateral.A),
        block_diag(longitudinal.B, lateral.B),
        block_diag(longitudinal.C, lateral.C),
        block_diag(longitudinal.D, lateral.D),
        states=[*longitudinal.states, *lateral.states],
        inputs=[*longitudinal.inputs, *lateral.inputs],
        outputs=[*longitudinal.outputs, *lateral.outputs],
        units={**longitudinal.units, **lateral.units},
        name=longitudinal.name.replace("augmented", "augmented, both axes"),
        condition={**lateral.condition, **longitudinal.condition, "lateral": lateral.condition},
    )
