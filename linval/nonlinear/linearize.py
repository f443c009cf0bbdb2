"""Linearisation in the book's states: central differences of JSBSim's own accelerations.

About a trim (:func:`linval.nonlinear.trim.trim`), :func:`linearize` perturbs one body-axis
state at a time, ``u, w`` [ft/s], ``q`` [rad/s], ``θ`` [rad], and the elevator, and reads
JSBSim's accelerations ``u̇, ẇ`` [ft/s²] and ``q̇`` [rad/s²] without integrating anything:
the perturbed state is written to the initial conditions (``ic/…``) and ``run_ic`` evaluates
every model once at ``dt = 0``. The result is Cook's concise model (eq. 4.67, docs/theory.md §1)

    [u̇ ẇ q̇ θ̇]ᵀ = A [u w q θ]ᵀ + B [η τ]ᵀ

in body axes, with the thrust column ``τ`` [lbf] from the engines' geometry
(:func:`thrust_derivatives`). :func:`augmented_model` adds height, the engine lag of
:mod:`linval.nonlinear.engine.lag` and the outputs ``α, γ`` (eq. 5.133).

Facts this relies on (measured on jsbsim 1.3.3, see docs/linearize.md):

* ``run_ic`` from the trimmed state reproduces the trim accelerations to 1e-13 and keeps the
  engine state (N2, RPM), the FCS and the fuel: perturbing ``ic/u-fps`` changes thrust only
  through its speed dependence at fixed spool speed, as the τ model wants.
* It runs the models twice at ``dt = 0`` and further ``dt = 0`` passes change nothing, so the
  α̇ terms of the aerodynamics (``aero/alphadot-rad_sec`` from the current ``ẇ``) are at their
  fixed point: the rows are those of the explicit form ``A = M⁻¹A'`` (Cook's concise ones).
* No wind: body velocities ``velocities/u-fps`` equal ``velocities/u-aero-fps``. The θ column
  is gravity alone (``x_θ = −g cos θe``, ``z_θ = −g sin θe``), which the tests check.
* The elevator command reaches the surface within ``run_ic`` on every model tried (direct
  linkages and the rate-limited f15 alike); the B column is divided by the surface deflection
  actually achieved (``fcs/elevator-pos-rad``), so the asymmetric command scaling does not
  matter.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from linval.condition import FlightCondition, OperatingPoint
from linval.errors import ConditionError, LinvalError, TrimError
from linval.linear.augment import add_engine_lag, add_gamma, add_height, add_output
from linval.linear.model import LinearModel
from linval.nonlinear.breakpoints import (
    ACCELERATION_ROWS,
    Column,
    Table,
    attribute,
    find_kinks,
    scan_tables,
    variables,
)
from linval.nonlinear.session import Session

#: States and inputs of the airframe model, in the book's order.
STATES: tuple[str, ...] = ("u", "w", "q", "theta")
INPUTS: tuple[str, ...] = ("eta", "tau")

#: Velocity step as a fraction of V0 [1]. 1e-4·V0 is ~0.07 ft/s at 700 ft/s (Δα ≈ 0.006°,
#: ΔM ≈ 1e-4): JSBSim's tables interpolate linearly, so a central difference is exact unless a
#: breakpoint falls inside ±h, and this step makes that rare; rounding costs only
#: ~1e-15·|a|/h ≈ 1e-13 relative. The tests show A moves < 1e-6 when all steps are halved
#: or doubled.
VELOCITY_STEP_REL: float = 1e-4
#: Pitch-rate step [rad/s]: the q-derivative terms (q c̄/2V) are linear, so any small step is
#: exact; 1e-4 rad/s keeps the kinematic ``Ue q`` change (~0.07 ft/s²) far above rounding.
Q_STEP: float = 1e-4
#: Pitch-attitude step [rad]: θ enters only through gravity (sin/cos), whose central-difference
#: error is h²/6 ≈ 2e-9 relative at 1e-4 rad.
THETA_STEP: float = 1e-4
#: Elevator command step [normalised]: ~3e-4 rad of surface on every model; small against the
#: distance of the trim command from the ±1 clip.
ELEVATOR_CMD_STEP: float = 1e-3

#: Extra dt = 0 passes allowed after run_ic for the α̇ fixed point, and when to stop: a change
#: below 1e-13·(|a| + 1) is rounding (the c172p needs 2-3 passes, the jets 1).
MAX_FIXED_POINT_PASSES: int = 20
FIXED_POINT_RTOL: float = 1e-13

ACCELERATIONS = (
    "accelerations/udot-ft_sec2",
    "accelerations/wdot-ft_sec2",
    "accelerations/qdot-rad_sec2",
)
#: Initial-condition property written for each trimmed-state property (set in this order:
#: attitude before body velocities, since ic setters rotate velocities with the attitude).
_IC = (
    ("ic/lat-geod-rad", "position/lat-geod-rad"),
    ("ic/long-gc-rad", "position/long-gc-rad"),
    ("ic/h-sl-ft", "position/h-sl-ft"),
    ("ic/phi-rad", "attitude/phi-rad"),
    ("ic/theta-rad", "attitude/theta-rad"),
    ("ic/psi-true-rad", "attitude/psi-rad"),
    ("ic/u-fps", "velocities/u-fps"),
    ("ic/v-fps", "velocities/v-fps"),
    ("ic/w-fps", "velocities/w-fps"),
    ("ic/p-rad_sec", "velocities/p-rad_sec"),
    ("ic/q-rad_sec", "velocities/q-rad_sec"),
    ("ic/r-rad_sec", "velocities/r-rad_sec"),
)
_STATE_IC = {"u": "ic/u-fps", "w": "ic/w-fps", "q": "ic/q-rad_sec", "theta": "ic/theta-rad"}
#: How far the session may be from ``op`` before linearize refuses (re-trims) [ft/s, rad].
_AT_TRIM_TOL = 1e-9

#: Units of the concise derivatives (docs/theory.md §1; Cook's concise notation).
CONCISE_UNITS: dict[str, str] = {
    "x_u": "1/s",
    "x_w": "1/s",
    "x_q": "ft/(s·rad)",
    "x_theta": "ft/(s²·rad)",
    "z_u": "1/s",
    "z_w": "1/s",
    "z_q": "ft/(s·rad)",
    "z_theta": "ft/(s²·rad)",
    "m_u": "rad/(ft·s)",
    "m_w": "rad/(ft·s)",
    "m_q": "1/s",
    "m_theta": "1/s²",
    "x_eta": "ft/(s²·rad)",
    "z_eta": "ft/(s²·rad)",
    "m_eta": "1/s²",
    "x_tau": "ft/(s²·lbf)",
    "z_tau": "ft/(s²·lbf)",
    "m_tau": "rad/(s²·lbf)",
}


@dataclass(frozen=True)
class Steps:
    """Finite-difference steps (each a central difference ``±step``).

    Parameters
    ----------
    u, w : float
        Body velocity steps [ft/s].
    q : float
        Pitch-rate step [rad/s].
    theta : float
        Pitch-attitude step [rad].
    elevator_cmd : float
        Elevator command step [normalised]; the derivative is taken per radian of surface
        actually achieved.
    """

    u: float
    w: float
    q: float
    theta: float
    elevator_cmd: float

    @classmethod
    def default(cls, V0: float) -> Steps:
        """The documented defaults for trim speed ``V0`` [ft/s]."""
        dv = VELOCITY_STEP_REL * float(V0)
        return cls(u=dv, w=dv, q=Q_STEP, theta=THETA_STEP, elevator_cmd=ELEVATOR_CMD_STEP)

    def scaled(self, factor: float) -> Steps:
        """Every step times ``factor`` (for the halve/double convergence check)."""
        f = float(factor)
        return Steps(self.u * f, self.w * f, self.q * f, self.theta * f, self.elevator_cmd * f)


# -- holding and restoring the trimmed state --------------------------------------------------
class TrimSnapshot:
    """The trimmed airframe state as initial conditions, to evaluate or restore with run_ic.

    Captured from the session's current state; :meth:`evaluate` writes it with one state
    offset and returns the accelerations at ``dt = 0``; :meth:`restore` writes it unchanged.
    The FCS commands, engine state and fuel are not touched (``run_ic`` keeps them).

    Writing ``ic/…`` leaves traces no later write removes (a 1e-11 ft/s IC wind, rounding of
    α): a re-trim of that session is then no longer bit-identical to the first trim, which
    :func:`linval.nonlinear.trim.reset_to_trim` refuses. Hence :func:`linearize` works in a
    scratch session unless told ``in_place=True``.
    """

    def __init__(self, session: Session, accelerations: tuple[str, ...] = ACCELERATIONS):
        self.session = session
        self._ic = [(session.node(ic), session.get(src)) for ic, src in _IC]
        # which accelerations evaluate() returns (the lateral and 6-DoF models read six)
        self._acc = [session.node(p) for p in accelerations]
        self.values = {ic: v for (ic, _), (_, v) in zip(_IC, self._ic, strict=True)}
        self.passes_converged = True

    def _write(self, offsets: Mapping[str, float] | None = None) -> None:
        offsets = offsets or {}
        for (ic, _), (node, value) in zip(_IC, self._ic, strict=True):
            node.set_double_value(value + offsets.get(ic, 0.0))

    def evaluate(self, offsets: Mapping[str, float] | None = None) -> np.ndarray:
        """Accelerations ``[u̇, ẇ, q̇]`` [ft/s², ft/s², rad/s²] at the trim plus ``offsets``
        (ic property → increment), evaluated by ``run_ic`` without integrating.

        The aerodynamics read α̇ computed from the *previous* pass's ``ẇ``, so each pass is
        one step of a fixed-point iteration (contraction ~1e-2 per pass on the c172p, whose
        ``M_ẇ`` is large). ``run_ic`` makes two passes; further ``dt = 0`` passes follow until
        the accelerations stop changing (:data:`FIXED_POINT_RTOL`), so the result does not
        depend on what was evaluated before.
        """
        fdm = self.session.fdm
        self._write(offsets)
        fdm.run_ic()
        acc = np.array([n.get_double_value() for n in self._acc])
        dt = fdm.get_delta_t()
        done = False
        fdm.suspend_integration()
        try:
            for _ in range(MAX_FIXED_POINT_PASSES):
                fdm.run()
                new = np.array([n.get_double_value() for n in self._acc])
                done = bool(np.all(np.abs(new - acc) <= FIXED_POINT_RTOL * (np.abs(new) + 1.0)))
                acc = new
                if done:
                    break
        finally:
            fdm.resume_integration()
            fdm.set_dt(dt)
        self.passes_converged = self.passes_converged and done
        return acc

    def restore(self) -> None:
        """Back to the captured airframe state (``run_ic``)."""
        self._write()
        self.session.fdm.run_ic()


def _same_aircraft(session: Session, op: OperatingPoint) -> None:
    if op.condition.aircraft.lower() != session.name.lower():
        raise ConditionError(
            f"operating point {op.label} is for {op.condition.aircraft!r} but "
            f"the session holds {session.name!r}; trim it in a session of "
            f"{op.condition.aircraft!r}"
        )


def ensure_at_trim(session: Session, op: OperatingPoint) -> None:
    """Re-trim ``session`` to ``op`` unless it already sits there (airframe states within
    1e-9 ft/s or rad).

    Raises
    ------
    ConditionError
        If the session belongs to another aircraft.
    TrimError
        If the re-trim fails or refuses.
    """
    _same_aircraft(session, op)
    here = {
        "u": "velocities/u-fps",
        "w": "velocities/w-fps",
        "q": "velocities/q-rad_sec",
        "theta": "attitude/theta-rad",
    }
    if any(abs(session.get(p) - op.states[k]) > _AT_TRIM_TOL for k, p in here.items()):
        from linval.nonlinear.trim import reset_to_trim

        reset_to_trim(session, op)


def scratch_session(session: Session, op: OperatingPoint) -> Session:
    """A new session of the same aircraft and dt, trimmed at ``op`` (bit-identically).

    Costs one load and one trim, and leaves ``session`` untouched.

    Raises
    ------
    ConditionError
        If ``op`` belongs to another aircraft.
    TrimError
        If the fresh trim does not reproduce ``op`` (``op`` came from another dt, or from a
        session whose configuration was changed after loading).
    """
    from linval.nonlinear.trim import trim

    _same_aircraft(session, op)
    scratch = session.clone()  # same dt and integrator choice
    if op.dt and op.dt != scratch.dt:
        scratch = Session(session.name, dt=op.dt)
        scratch.integrators = dict(session.integrators)
        scratch.apply_integrators()
    fresh = trim(scratch, op.condition)
    if any(fresh.states[k] != op.states[k] for k in ("u", "w", "q", "theta", "h")):
        raise TrimError(
            f"a fresh trim of {op.label} does not reproduce the operating point "
            "given (was it trimmed with another dt or a modified session?); pass "
            "in_place=True to work on the session as it is",
            op.residuals,
        )
    return scratch


# -- the linearisation ---------------------------------------------------------------------------
def fg_linearization(session: Session, condition: FlightCondition | None = None):
    """``jsbsim.FGLinearization``'s matrices (:class:`~linval.nonlinear.session.
    FGLinearizationResult`), the cross-check of :func:`linearize`.

    With ``condition`` it runs in a scratch session of the same aircraft and ``dt``, trimmed at
    ``condition`` (bit-identical to trimming it in ``session``), and ``session`` is not touched
    at all; without it, it runs in ``session`` about its current state
    (:meth:`Session.fg_linearization`, whose notes say what that costs the session).
    """
    if condition is None:
        return session.fg_linearization()
    from linval.nonlinear.trim import trim

    scratch = session.clone()
    trim(scratch, condition)
    return scratch.fg_linearization()


def _resolve_steps(op: OperatingPoint, steps: Steps | Mapping[str, float] | float | None) -> Steps:
    base = Steps.default(op.V0)
    if steps is None:
        return base
    if isinstance(steps, Steps):
        return steps
    if isinstance(steps, int | float):
        return base.scaled(steps)
    valid = ("u", "w", "q", "theta", "elevator_cmd")
    bad = [k for k in steps if k not in valid]
    if bad:
        from linval.errors import unknown

        raise LinvalError(unknown("finite-difference step", bad[0], valid))
    return replace(base, **{k: float(v) for k, v in steps.items()})


def linearize(
    session: Session,
    op: OperatingPoint,
    *,
    steps: Steps | Mapping[str, float] | float | None = None,
    in_place: bool = False,
) -> LinearModel:
    """The longitudinal small-perturbation model of ``op`` in body axes (Cook eq. 4.67).

    Parameters
    ----------
    session : Session
        A session of ``op``'s aircraft. By default it is not touched: the differences are
        taken in a scratch session trimmed at ``op`` (:func:`scratch_session`).
    op : OperatingPoint
        The trim to linearise about.
    steps : Steps, mapping, float or None
        Finite-difference steps: ``None`` for :meth:`Steps.default`, a factor applied to the
        defaults, a mapping overriding some of them (``{"u": 0.1}``) or a :class:`Steps`.
    in_place : bool
        Work in ``session`` itself (re-trimmed first if it is not at ``op``). Faster, and the
        session is left at the trimmed airframe state, but its initial conditions now hold the
        trim (see :class:`TrimSnapshot`), so :func:`~linval.nonlinear.trim.reset_to_trim` of
        it may refuse afterwards: for one-shot use such as ``linval linearize``.

    Returns
    -------
    LinearModel
        States ``u, w`` [ft/s], ``q`` [rad/s], ``theta`` [rad]; inputs ``eta`` (elevator
        surface [rad]) and ``tau`` (total thrust perturbation [lbf]); outputs = states. Its
        ``condition`` holds ``V0, Ue, We`` [ft/s], ``theta_e, alpha_e, gamma_e`` [rad],
        ``altitude_ft``, ``mach``, ``aircraft``, ``mass`` [slug], ``Iyy`` [slug·ft²],
        ``steps`` and ``trim`` (the OperatingPoint).

    Raises
    ------
    LinvalError
        If the elevator does not move when commanded (no elevator, or a saturated trim).
    """
    st = _resolve_steps(op, steps)
    if in_place:
        ensure_at_trim(session, op)
        work = session
    else:
        work = scratch_session(session, op)
    snap = TrimSnapshot(work)
    A = np.zeros((4, 4))
    B = np.zeros((4, 2))
    try:
        rows = [ACCELERATION_ROWS[a] for a in ACCELERATIONS]
        search = BreakpointSearch(work, snap.evaluate, rows)
        for j, name in enumerate(STATES):
            h = getattr(st, name)
            key = _STATE_IC[name]
            plus, minus = snap.evaluate({key: h}), snap.evaluate({key: -h})
            A[:3, j] = (plus - minus) / (2 * h)
            search.add_state(name, key, h, plus, minus)
        A[3, 2] = 1.0  # θ̇ = q (wings level)
        B[:3, 0] = elevator_column(work, snap, st.elevator_cmd, search=search)
        found = search.found(op)
    finally:
        snap.restore()
    td = thrust_derivatives(work, op)
    B[:3, 1] = (td["x_tau"], td["z_tau"], td["m_tau"])
    cond = model_condition(work, op)
    cond["steps"] = st
    cond["fixed_point_converged"] = snap.passes_converged
    cond["breakpoints"] = found
    return LinearModel.from_matrices(
        A, B, states=STATES, inputs=INPUTS, name=f"{op.label} (JSBSim, body axes)", condition=cond
    )


def elevator_column(
    session: Session,
    snap: TrimSnapshot,
    dcmd: float,
    *,
    search: BreakpointSearch | None = None,
    rows: list[int] | None = None,
) -> np.ndarray:
    """∂[u̇ ẇ q̇]/∂η per radian of surface, commanding ±dcmd about the trim command (with
    ``search``, the column ``eta`` is handed to it too, its ``rows`` of the accelerations)."""
    (a_p, e_p), (a_m, e_m) = command_pair(
        session, snap.evaluate, "fcs/elevator-cmd-norm", "fcs/elevator-pos-rad", dcmd
    )
    de = e_p - e_m
    if not abs(de) > 1e-12 and "no fcs/elevator-pos-rad" in session.info.pitch_channel:
        raise LinvalError(
            f"{session.name}: its flight controls never write fcs/elevator-pos-rad (pitch "
            f"channel: {session.info.pitch_channel}), so an elevator input in radians is not "
            "defined for this model; linearise an aircraft whose elevator is a surface in "
            "radians (`linval aircraft` marks them 'direct')"
        )
    if not abs(de) > 1e-12:
        raise LinvalError(
            f"{session.name}: the elevator did not move when fcs/elevator-cmd-norm was "
            f"stepped by ±{dcmd:g} (fcs/elevator-pos-rad stayed at {e_p:.6g} rad); the pitch "
            "channel may be saturated at this trim or not driven by that command; try another "
            "speed or steps={'elevator_cmd': ...}"
        )
    if search is not None:
        sel = slice(None) if rows is None else rows
        search.add_control(
            "eta",
            "fcs/elevator-cmd-norm",
            "fcs/elevator-pos-rad",
            dcmd,
            a_p[sel],
            e_p,
            a_m[sel],
            e_m,
        )
    return (a_p - a_m) / de


def command_pair(
    session: Session,
    evaluate: Callable[..., np.ndarray],
    command: str,
    surface: str,
    dcmd: float,
) -> tuple[tuple[np.ndarray, float], tuple[np.ndarray, float]]:
    """``((f+, surface+), (f−, surface−))``: ``evaluate()`` with ``command`` at ±dcmd about its
    current value, and the surface position it reached (NaN where ``surface`` does not
    exist); the command is restored."""
    cmd = session.node(command)
    c0 = cmd.get_double_value()
    pos = session.node(surface) if session.has(surface) else None
    out = []
    try:
        for sign in (1.0, -1.0):
            cmd.set_double_value(c0 + sign * dcmd)
            acc = evaluate()
            out.append((acc, pos.get_double_value() if pos is not None else math.nan))
    finally:
        cmd.set_double_value(c0)
    return out[0], out[1]


# -- breakpoints at the trim ---------------------------------------------------------------------
class _TableProbe:
    """The aircraft's tables (:func:`~linval.nonlinear.breakpoints.scan_tables`) and the
    property nodes of their variables and owners in one session (one probe per session)."""

    def __init__(self, session: Session):
        info = session.info
        self.tables: tuple[Table, ...] = scan_tables(
            info.path, info.based_on, info.engine_dir, info.systems_dir
        )
        names = list(variables(self.tables)) + [t.owner for t in self.tables if t.owner]
        self.nodes = {n: session.node(n) for n in dict.fromkeys(names) if session.has(n)}

    @classmethod
    def of(cls, session: Session) -> _TableProbe:
        if session not in _PROBES:
            _PROBES[session] = cls(session)
        return _PROBES[session]

    def read(self) -> dict[str, float]:
        return {n: node.get_double_value() for n, node in self.nodes.items()}


_PROBES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
#: The surfaces the control columns are taken per radian of.
SURFACES = ("fcs/elevator-pos-rad", "fcs/left-aileron-pos-rad", "fcs/rudder-pos-rad")


class BreakpointSearch:
    """The breakpoints a linearisation's trim sits on (:mod:`linval.nonlinear.breakpoints`).

    Built at the trim: it evaluates ``f(x0)`` once (``evaluate({})``). Each column's ``±h``
    evaluations are handed over as they are made (:meth:`add_state`, :meth:`add_control`);
    :meth:`found` judges them and re-evaluates only the suspect columns at ``±h/2``, reading
    the tables' variables there, and (where a breakpoint is found) the trim once more to read
    them at ``x0`` and name the table.

    ``evaluate(offsets)`` returns the rows named ``rows`` (accelerations, thrust) at the trim
    plus ``offsets``; ``only(row, column)`` limits the entries judged.
    """

    def __init__(
        self,
        session: Session,
        evaluate: Callable[..., np.ndarray],
        rows: Sequence[str],
        *,
        only: Callable[[str, str], bool] | None = None,
    ):
        self.session, self.evaluate, self.rows, self.only = session, evaluate, tuple(rows), only
        self.columns: list[Column] = []
        self.f0 = np.asarray(evaluate({}), dtype=float)
        self.probe = _TableProbe.of(session)
        self.v0: dict[str, float] | None = None  # the variables at the trim, once needed
        # the surfaces at the trim commands, read now: a later evaluation leaves a surface
        # where the last command put it (an interconnect moves the rudder with the aileron)
        self.surfaces = {p: session.get(p) for p in SURFACES if session.has(p)}

    def add_state(self, name: str, ic: str, h: float, plus, minus) -> None:
        """The column of state ``name`` (initial condition ``ic``, step ``h``)."""

        def half():
            p = np.asarray(self.evaluate({ic: h / 2}))
            col.context["vp"] = self.probe.read()
            m = np.asarray(self.evaluate({ic: -h / 2}))
            col.context["vm"] = self.probe.read()
            return p, m, h / 2, -h / 2

        col = Column(name, np.asarray(plus), np.asarray(minus), h, -h, half)
        self.columns.append(col)

    def add_control(
        self, name: str, command: str, surface: str, dcmd: float, plus, pos_plus, minus, pos_minus
    ) -> None:
        """The column of control ``name``: ``command`` stepped ±dcmd, per unit of
        ``surface`` (one of :data:`SURFACES`)."""
        x0 = self.surfaces.get(surface, math.nan)
        reads: list[dict[str, float]] = []

        def at_trim():
            out = np.asarray(self.evaluate({}))
            reads.append(self.probe.read())
            return out

        def half():
            (p, sp), (m, sm) = command_pair(self.session, at_trim, command, surface, dcmd / 2)
            col.context.update(vp=reads[0], vm=reads[1])
            return p, m, sp - x0, sm - x0

        col = Column(name, np.asarray(plus), np.asarray(minus), pos_plus - x0, pos_minus - x0, half)
        self.columns.append(col)

    def found(self, op: OperatingPoint) -> list[dict[str, Any]]:
        """The breakpoint records (``[]`` where smooth; keys in
        :meth:`linval.nonlinear.breakpoints.Kink.to_dict`)."""
        mach = float(op.states.get("mach", math.nan))
        out = []
        kinks = find_kinks(self.rows, self.f0, self.columns, only=self.only)
        if kinks and self.v0 is None:  # back at the trim (deterministic) to read them
            self.evaluate({})
            self.v0 = self.probe.read()
        for kink, col in kinks:
            _, _, dxp, dxm = col.halved()
            named = attribute(
                kink,
                self.probe.tables,
                self.v0 or {},
                col.context.get("vp", {}),
                col.context.get("vm", {}),
                (dxp, dxm),
                mach=mach,
            )
            out.append(named.to_dict())
        return out


def model_condition(session: Session, op: OperatingPoint) -> dict[str, Any]:
    """The ``condition`` mapping every JSBSim-side LinearModel carries (units in brackets in
    :func:`linearize`)."""
    return {
        "aircraft": session.name,
        "label": op.label,
        "V0": op.V0,
        "Ue": op.Ue,
        "We": op.We,
        "theta_e": op.theta_e,
        "alpha_e": op.alpha_e,
        "gamma_e": op.gamma_e,
        "altitude_ft": op.states.get("h", op.condition.altitude_ft),
        "mach": op.states.get("mach", float("nan")),
        "mass": op.mass_slug,
        "Iyy": op.iyy_slugft2,
        "trim": op,
    }


# -- thrust derivatives ----------------------------------------------------------------------------
def thrust_derivatives(
    session: Session, op: OperatingPoint, *, weights: tuple[float, ...] | None = None
) -> dict[str, float]:
    """Accelerations per pound of total thrust perturbation, from the engines' geometry.

    For each thruster at body position ``(x, z)`` relative to the c.g. [ft] (x forward,
    z down) inclined at ``κ`` (JSBSim ``pitch-angle-rad``, thrust nose-up positive) and
    ``ψ_T`` (``yaw-angle-rad``), the unit force is ``(cos κ cos ψ_T, ·, −sin κ)`` and its pitching
    moment ``z cos κ cos ψ_T + x sin κ``; with the share ``w_i`` of the perturbation carried by
    engine i::

        x_τ = Σ w_i cos κ_i cos ψ_i / m,   z_τ = −Σ w_i sin κ_i / m,
        m_τ = Σ w_i (z_i cos κ_i cos ψ_i + x_i sin κ_i) / I_y

    Parameters
    ----------
    session : Session
        At the trim of ``op`` (the c.g. is read live).
    op : OperatingPoint
        Supplies the mass [slug] and I_y [slug·ft²].
    weights : tuple of float, optional
        Share of a thrust perturbation per engine (summing to 1); default equal shares, which
        is what a throttle perturbation of identical engines gives.

    Returns
    -------
    dict
        ``x_tau, z_tau`` [ft/(s²·lbf)] and ``m_tau`` [rad/(s²·lbf)].

    Notes
    -----
    Aerodynamic thrust effects (propeller slipstream over the tail, as in the c172p) are not
    geometry and are not included; :class:`linval.nonlinear.engine.lag.EngineFit` carries the
    measured values for comparison.
    """
    n = session.n_engines
    if n == 0:
        return {"x_tau": 0.0, "z_tau": 0.0, "m_tau": 0.0}
    w = np.full(n, 1.0 / n) if weights is None else np.asarray(weights, dtype=float)
    if w.shape != (n,) or not math.isclose(float(w.sum()), 1.0, rel_tol=1e-9):
        raise LinvalError(f"thrust weights must be {n} shares summing to 1, got {weights!r}")
    x_tau = z_tau = m_num = 0.0
    for i, eng in enumerate(session.engines):
        x, _y, z = session.engine_arm_ft(i)
        fx = math.cos(eng.pitch_rad) * math.cos(eng.yaw_rad)
        fz = -math.sin(eng.pitch_rad)
        x_tau += w[i] * fx
        z_tau += w[i] * fz
        m_num += w[i] * (z * fx - x * fz)
    return {
        "x_tau": x_tau / op.mass_slug,
        "z_tau": z_tau / op.mass_slug,
        "m_tau": m_num / op.iyy_slugft2,
    }


# -- concise derivatives -------------------------------------------------------------------------
def concise_derivatives(model: LinearModel) -> dict[str, float]:
    """Cook's concise derivatives of a body-axis model in ``u, w, q, theta`` (units in
    :data:`CONCISE_UNITS`).

    Works for the model of :func:`linearize` (thrust as the input ``tau``) and for an
    augmented one (thrust as the state ``tau``); derivatives the model does not have are
    left out.

    Returns
    -------
    dict
        ``x_u … m_theta``, ``x_eta, z_eta, m_eta``, ``x_tau, z_tau, m_tau``.
    """
    A, B = model.A, model.B
    rows = {"x": model.state_index("u"), "z": model.state_index("w"), "m": model.state_index("q")}
    out: dict[str, float] = {}
    for r, i in rows.items():
        for s in STATES:
            out[f"{r}_{s}"] = float(A[i, model.state_index(s)])
    for r, i in rows.items():
        if "eta" in model.inputs:
            out[f"{r}_eta"] = float(B[i, model.input_index("eta")])
    for r, i in rows.items():
        if "tau" in model.inputs:
            out[f"{r}_tau"] = float(B[i, model.input_index("tau")])
        elif "tau" in model.states:
            out[f"{r}_tau"] = float(A[i, model.state_index("tau")])
    order = list(CONCISE_UNITS)
    return {k: out[k] for k in sorted(out, key=order.index)}


# -- augmented model -------------------------------------------------------------------------------
def augmented_model(
    session: Session,
    op: OperatingPoint,
    engine_fit,
    *,
    model: LinearModel | None = None,
    in_place: bool = False,
) -> LinearModel:
    """Cook's augmented model (eq. 5.133 plus height) of ``op``.

    Parameters
    ----------
    session : Session
        The session of ``op`` (see :func:`linearize` for ``in_place``).
    op : OperatingPoint
    engine_fit : EngineFit
        From :func:`linval.nonlinear.engine.lag.identify_engine`: supplies ``k_tau`` [lbf] and
        ``T_tau`` [s].
    model : LinearModel, optional
        The airframe model of :func:`linearize`, if already computed.
    in_place : bool
        Passed to :func:`linearize` when ``model`` is not given.

    Returns
    -------
    LinearModel
        States ``u, w, q, theta, h, tau``; inputs ``eta`` [rad], ``epsilon`` [normalised
        throttle, all engines together]; outputs ``u, w, alpha, q, theta, h, gamma, tau`` with
        ``α = (Ue w − We u)/V0²`` and ``γ = θ − α``.
    """
    base = linearize(session, op, in_place=in_place) if model is None else model
    m = add_height(base)
    m = add_engine_lag(
        m, engine_fit.k_tau, engine_fit.T_tau, thrust_input="tau", throttle_input="epsilon"
    )
    n = len(m.states)
    alpha = np.zeros(n)
    alpha[m.state_index("u")] = -op.We / op.V0**2
    alpha[m.state_index("w")] = op.Ue / op.V0**2
    m = add_output(m, "alpha", alpha, unit="rad")
    m = add_gamma(m)
    order = ["u", "w", "alpha", "q", "theta", "h", "gamma", "tau"]
    rows = [m.output_index(o) for o in order]
    C, D = m.C[rows], m.D[rows]
    cond = {**m.condition, "engine": engine_fit}
    return LinearModel.from_matrices(
        m.A,
        m.B,
        C,
        D,
        states=m.states,
        inputs=m.inputs,
        outputs=order,
        units=m.units,
        name=f"{op.label} (JSBSim, augmented)",
        condition=cond,
    )
