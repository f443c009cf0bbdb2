"""Lateral-directional and 6-DoF linearisation of a JSBSim trim (docs/lateral.md).

The same method as :mod:`linval.nonlinear.linearize`: about the trim (zero sideslip, wings
level), perturb one body-axis state at a time in the initial conditions and read JSBSim's own
accelerations at ``dt = 0`` after ``run_ic`` (plus the fixed-point passes that settle the α̇
and β̇ terms), central differences. Lateral states ``v`` [ft/s], ``p, r`` [rad/s], ``phi``
[rad] (``psi`` on request), rows ``v̇, ṗ, ṙ``; the kinematic rows are the Euler-angle rates
linearised at the trim's bank φe (0 on jets; a full trim banks a propeller aircraft slightly):
``φ̇ = p + tan θe (sin φe q + cos φe r)``, ``θ̇ = cos φe q − sin φe r``, ``ψ̇ = (sin φe q +
cos φe r) / cos θe``. In the lateral model the ψ column is zero: heading enters no lateral
force or moment in still air (JSBSim's rotating Earth adds terms of order 1e-5 that are
dropped). In the 6-DoF model with ψ it is measured like the others: the Coriolis acceleration
``−2 Ω × V`` turns with the heading (at the equator heading north ``ẇ`` changes by ``−2 Ω V0``
per radian, −0.024 ft/s² on the c172p at 100 KTAS), which matters once a propeller's torque
turns the aeroplane.

Inputs ``xi`` (aileron) and ``zeta`` (rudder) [rad] go through the FCS as the elevator does:
the command ``fcs/aileron-cmd-norm`` (``fcs/rudder-cmd-norm``) is stepped ± and the column is
divided by the surface deflection achieved: ``ξ = fcs/left-aileron-pos-rad`` (the property the
rolling-moment tables of every shipped model read; the right aileron is rigged antisymmetric
on some models and not on others, the A4, so it is not used) and ``ζ = fcs/rudder-pos-rad``.
Signs are JSBSim's: positive ξ rolls right on the shipped models (the opposite of Cook's ξ).
Stateless FCS terms (a yaw damper that is a gain on r, as on the 737) are part of the rows,
as in flight; an FCS filter's state is not (its instantaneous gain is), as in
FGLinearization.

``axis="both"`` gives the 6-DoF model, states ``u, w, q, theta, v, p, r, phi (, psi)``, inputs
``eta, tau, xi, zeta``, every row read from every column: its off-diagonal blocks are the
coupling terms, ~0 at a symmetric trim. The thrust column's lateral rows come from the
engines' geometry (:func:`thrust_lateral_derivatives`): zero for symmetric engines.
"""

from __future__ import annotations

import math

import numpy as np

from linval.condition import OperatingPoint
from linval.errors import LinvalError, unknown
from linval.linear.model import LinearModel
from linval.nonlinear.breakpoints import ACCELERATION_ROWS
from linval.nonlinear.linearize import (
    ELEVATOR_CMD_STEP,
    Q_STEP,
    THETA_STEP,
    VELOCITY_STEP_REL,
    BreakpointSearch,
    TrimSnapshot,
    command_pair,
    elevator_column,
    ensure_at_trim,
    model_condition,
    scratch_session,
    thrust_derivatives,
)
from linval.nonlinear.session import Session

#: The axes a JSBSim model can be linearised in.
AXES: tuple[str, ...] = ("longitudinal", "lateral", "both")
LATERAL_STATES: tuple[str, ...] = ("v", "p", "r", "phi")
LATERAL_INPUTS: tuple[str, ...] = ("xi", "zeta")
LONGITUDINAL_STATES: tuple[str, ...] = ("u", "w", "q", "theta")

#: Every acceleration a 6-DoF column reads, in row order u̇ v̇ ẇ ṗ q̇ ṙ.
ACCELERATIONS_6DOF = (
    "accelerations/udot-ft_sec2",
    "accelerations/vdot-ft_sec2",
    "accelerations/wdot-ft_sec2",
    "accelerations/pdot-rad_sec2",
    "accelerations/qdot-rad_sec2",
    "accelerations/rdot-rad_sec2",
)
ACCEL_ROW = {"u": 0, "v": 1, "w": 2, "p": 3, "q": 4, "r": 5}
_STATE_IC = {
    "u": "ic/u-fps",
    "w": "ic/w-fps",
    "q": "ic/q-rad_sec",
    "theta": "ic/theta-rad",
    "v": "ic/v-fps",
    "p": "ic/p-rad_sec",
    "r": "ic/r-rad_sec",
    "phi": "ic/phi-rad",
}
#: Command step of the aileron and rudder [normalised], as the elevator's (~3e-4 rad).
LATERAL_CMD_STEP: float = ELEVATOR_CMD_STEP
_LEFT, _RUDDER = "fcs/left-aileron-pos-rad", "fcs/rudder-pos-rad"

#: Units of the concise lateral derivatives (per ft/s of v).
LATERAL_UNITS: dict[str, str] = {
    "y_v": "1/s",
    "y_p": "ft/(s·rad)",
    "y_r": "ft/(s·rad)",
    "y_phi": "ft/(s²·rad)",
    "l_v": "rad/(ft·s)",
    "l_p": "1/s",
    "l_r": "1/s",
    "l_phi": "1/s²",
    "n_v": "rad/(ft·s)",
    "n_p": "1/s",
    "n_r": "1/s",
    "n_phi": "1/s²",
    "y_xi": "ft/(s²·rad)",
    "l_xi": "1/s²",
    "n_xi": "1/s²",
    "y_zeta": "ft/(s²·rad)",
    "l_zeta": "1/s²",
    "n_zeta": "1/s²",
}


def _step(name: str, V0: float, scale: float) -> float:
    base = {
        "u": VELOCITY_STEP_REL * V0,
        "w": VELOCITY_STEP_REL * V0,
        "v": VELOCITY_STEP_REL * V0,
        "q": Q_STEP,
        "p": Q_STEP,
        "r": Q_STEP,
        "theta": THETA_STEP,
        "phi": THETA_STEP,
    }[name]
    return base * scale


def _surface(session: Session, which: str) -> float:
    """ξ = ``fcs/left-aileron-pos-rad`` or ζ = ``fcs/rudder-pos-rad`` [rad], as the FCS has
    written them (the properties the aerodynamics of every shipped model read)."""
    prop = _LEFT if which == "xi" else _RUDDER
    if not session.has(prop):
        raise LinvalError(
            f"{session.name}: its flight controls never write {prop}, so "
            f"{'an aileron' if which == 'xi' else 'a rudder'} input in radians "
            "is not defined for this model"
        )
    return session.get(prop)


def _control_column(
    session: Session,
    snap: TrimSnapshot,
    which: str,
    dcmd: float,
    search: BreakpointSearch | None = None,
    rows: list[int] | None = None,
) -> np.ndarray:
    """∂(accelerations)/∂(surface) [per rad], commanding ±dcmd about the trim command (with
    ``search``, the column handed to it too, restricted to ``rows``)."""
    prop = {"xi": "fcs/aileron-cmd-norm", "zeta": "fcs/rudder-cmd-norm"}[which]
    surface = _LEFT if which == "xi" else _RUDDER
    _surface(session, which)  # refuses a surface the FCS never writes
    (a_p, d_p), (a_m, d_m) = command_pair(session, snap.evaluate, prop, surface, dcmd)
    dd = d_p - d_m
    if not abs(dd) > 1e-12:
        raise LinvalError(
            f"{session.name}: the {'aileron' if which == 'xi' else 'rudder'} did "
            f"not move when {prop} was stepped by ±{dcmd:g}; the channel may be "
            "saturated at this trim or not driven by that command"
        )
    if search is not None:
        sel = slice(None) if rows is None else rows
        search.add_control(which, prop, surface, dcmd, a_p[sel], d_p, a_m[sel], d_m)
    return (a_p - a_m) / dd


def inverse_inertia(session: Session) -> np.ndarray:
    """The 2×2 map from rolling and yawing moment [lbf·ft] to ``(ṗ, ṙ)`` [rad/s²].

    JSBSim's property ``inertia/ixz-slugs_ft2`` is the tensor element ``J_xz`` (measured: the
    accelerations JSBSim computes from its own moments match ``[[Ix, J_xz], [J_xz, Iz]]⁻¹`` to
    all digits on the jets), i.e. minus the product of inertia ``I_xz = ∫xz dm`` of Cook's
    equations (:func:`product_of_inertia`).
    """
    ix, iz = session.get("inertia/ixx-slugs_ft2"), session.get("inertia/izz-slugs_ft2")
    jxz = session.get("inertia/ixz-slugs_ft2")
    return np.linalg.inv(np.array([[ix, jxz], [jxz, iz]]))


def product_of_inertia(session: Session) -> float:
    """Cook's ``I_xz = ∫xz dm`` in body axes [slug·ft²] (``−inertia/ixz-slugs_ft2``)."""
    return -session.get("inertia/ixz-slugs_ft2")


def thrust_lateral_derivatives(
    session: Session, op: OperatingPoint, *, weights: tuple[float, ...] | None = None
) -> dict[str, float]:
    """Side force, rolling and yawing accelerations per pound of total thrust perturbation.

    For thruster i at ``(x, y, z)`` from the c.g. [ft] (x fwd, y right, z down) along the unit
    vector ``f = (cos κ cos ψ_T, cos κ sin ψ_T, −sin κ)``, the moment is ``r × f``:
    ``L = y f_z − z f_y``, ``N = x f_y − y f_x``. With shares ``w_i`` (default equal)::

        y_τ = Σ w_i f_y / m,   (l_τ, n_τ) = J⁻¹ Σ w_i (L_i, N_i)

    (:func:`inverse_inertia`: the primed form). Zero for engines placed and aimed
    symmetrically; not zero for an engine off the centre line or a single engine out of line.

    Returns
    -------
    dict
        ``y_tau`` [ft/(s²·lbf)], ``l_tau, n_tau`` [rad/(s²·lbf)].
    """
    n = session.n_engines
    if n == 0:
        return {"y_tau": 0.0, "l_tau": 0.0, "n_tau": 0.0}
    w = np.full(n, 1.0 / n) if weights is None else np.asarray(weights, dtype=float)
    fy_sum, L, N = 0.0, 0.0, 0.0
    for i, eng in enumerate(session.engines):
        x, y, z = session.engine_arm_ft(i)
        fx = math.cos(eng.pitch_rad) * math.cos(eng.yaw_rad)
        fy = math.cos(eng.pitch_rad) * math.sin(eng.yaw_rad)
        fz = -math.sin(eng.pitch_rad)
        fy_sum += w[i] * fy
        L += w[i] * (y * fz - z * fy)
        N += w[i] * (x * fy - y * fx)
    lp, np_ = inverse_inertia(session) @ np.array([L, N])
    return {"y_tau": fy_sum / op.mass_slug, "l_tau": float(lp), "n_tau": float(np_)}


def linearize_axis(
    session: Session,
    op: OperatingPoint,
    axis: str = "lateral",
    *,
    heading: bool = False,
    step_scale: float = 1.0,
    in_place: bool = False,
) -> LinearModel:
    """The lateral (or 6-DoF) small-perturbation model of ``op`` in body axes.

    Parameters
    ----------
    session : Session
        A session of ``op``'s aircraft (untouched unless ``in_place``; see
        :func:`linval.nonlinear.linearize.linearize`).
    op : OperatingPoint
        The trim (zero sideslip, wings level).
    axis : {"lateral", "both"}
        ``"lateral"``: states ``v, p, r, phi``, inputs ``xi, zeta``. ``"both"``: states
        ``u, w, q, theta, v, p, r, phi``, inputs ``eta, tau, xi, zeta``.
    heading : bool
        Add ψ [rad] (its column is zero, its row ``ψ̇ = r / cos θe``).
    step_scale : float
        Every finite-difference step times this (for the convergence checks).
    in_place : bool
        Work in ``session`` itself.

    Returns
    -------
    LinearModel
        Outputs = states; ``condition`` as :func:`~linval.nonlinear.linearize.linearize`'s
        plus ``Ixx, Izz`` and Cook's product ``Ixz`` [slug·ft²] and ``axis``.

    Raises
    ------
    LinvalError
        An unknown axis, or a surface that does not move when commanded.
    """
    if axis not in ("lateral", "both"):
        raise LinvalError(
            unknown("axis for linearize_axis", axis, ("lateral", "both"))
            + "; the longitudinal model is linval.nonlinear.linearize()"
        )
    if in_place:
        ensure_at_trim(session, op)
        work = session
    else:
        work = scratch_session(session, op)
    states = [*(LONGITUDINAL_STATES if axis == "both" else ()), *LATERAL_STATES]
    inputs = [*(("eta", "tau") if axis == "both" else ()), *LATERAL_INPUTS]
    rows = [ACCEL_ROW[s] for s in states if s in ACCEL_ROW]  # dynamic rows, in state order
    snap = TrimSnapshot(work, ACCELERATIONS_6DOF)
    n = len(states) + (1 if heading else 0)
    A = np.zeros((n, n))
    B = np.zeros((n, len(inputs)))
    dyn = [states.index(s) for s in states if s in ACCEL_ROW]
    try:
        names = [ACCELERATION_ROWS[ACCELERATIONS_6DOF[r]] for r in rows]
        search = BreakpointSearch(work, lambda o=None: snap.evaluate(o)[rows], names)
        for j, name in enumerate(states):
            h = _step(name, op.V0, step_scale)
            key = _STATE_IC[name]
            plus, minus = snap.evaluate({key: h}), snap.evaluate({key: -h})
            A[dyn, j] = ((plus - minus) / (2 * h))[rows]
            search.add_state(name, key, h, plus[rows], minus[rows])
        psi_col = None
        if heading and axis == "both":  # the rotating Earth's Coriolis terms (see the docstring)
            h = _step("phi", op.V0, step_scale)
            plus = snap.evaluate({"ic/psi-true-rad": h})
            minus = snap.evaluate({"ic/psi-true-rad": -h})
            psi_col = (plus - minus) / (2 * h)
            search.add_state("psi", "ic/psi-true-rad", h, plus[rows], minus[rows])
        for k, inp in enumerate(inputs):
            if inp == "eta":
                # six accelerations per radian of elevator (the longitudinal checks apply)
                col = elevator_column(
                    work, snap, ELEVATOR_CMD_STEP * step_scale, search=search, rows=rows
                )
            elif inp == "tau":
                continue
            else:
                col = _control_column(work, snap, inp, LATERAL_CMD_STEP * step_scale, search, rows)
            B[dyn, k] = col[rows]
        found = search.found(op)
    finally:
        snap.restore()
    te = op.theta_e
    # the trim's bank: 0 on jets; a full trim banks a propeller aircraft slightly against its
    # torque (c172p 0.043°), and then r enters θ̇ and q enters φ̇ and ψ̇ (−sin φe r in θ̇)
    pe = float(op.states.get("phi", 0.0))
    sp, cp = math.sin(pe), math.cos(pe)
    ip, ir, iphi = states.index("p"), states.index("r"), states.index("phi")
    A[iphi, ip] = 1.0
    A[iphi, ir] = math.tan(te) * cp  # φ̇ = p + tan θ (q sin φ + r cos φ) at p = q = r = 0
    if axis == "both":
        iq, ith = states.index("q"), states.index("theta")
        A[iphi, iq] = math.tan(te) * sp
        A[ith, iq], A[ith, ir] = cp, -sp  # θ̇ = q cos φ − r sin φ
        lon = thrust_derivatives(work, op)
        lat = thrust_lateral_derivatives(work, op)
        kt = inputs.index("tau")
        for s, key in (("u", "x_tau"), ("w", "z_tau"), ("q", "m_tau")):
            B[states.index(s), kt] = lon[key]
        for s, key in (("v", "y_tau"), ("p", "l_tau"), ("r", "n_tau")):
            B[states.index(s), kt] = lat[key]
    if heading:
        A[n - 1, ir] = cp / math.cos(te)  # ψ̇ = (q sin φ + r cos φ) / cos θ
        if axis == "both":
            A[n - 1, states.index("q")] = sp / math.cos(te)
            A[dyn, n - 1] = psi_col[rows]
        states.append("psi")
    cond = model_condition(work, op)
    cond.update(
        axis=axis,
        step_scale=float(step_scale),
        fixed_point_converged=snap.passes_converged,
        breakpoints=found,
        Ixx=work.get("inertia/ixx-slugs_ft2"),
        Izz=work.get("inertia/izz-slugs_ft2"),
        Ixz=product_of_inertia(work),
    )
    label = "lateral" if axis == "lateral" else "6-DoF"
    return LinearModel.from_matrices(
        A,
        B,
        states=states,
        inputs=inputs,
        name=f"{op.label} (JSBSim, {label}, body axes)",
        condition=cond,
    )
