"""One validation case end to end, and the per-worker machinery that makes many of them cheap.

    condition ──trim──▶ OperatingPoint ──linearise + engine fit──▶ augmented LinearModel
    manoeuvre ──fly (JSBSim) − unforced baseline──▶ reference   ──simulate (exact ZOH)──▶ prediction
                                     reference, prediction ──compare──▶ Comparison

A :class:`Validator` keeps one JSBSim :class:`~linval.nonlinear.session.Session` per aircraft,
and per flight condition the trim, the augmented model, its discretisation and the unforced
baseline, so that a campaign or a sweep pays for them once.

Alignment (see :func:`linval.nonlinear.fly.fly` for JSBSim's side): both sides are
perturbations from the same trim on the same time grid; the unforced baseline from that trim is
subtracted from the forced flight (it removes the drift of a rotating Earth and burning fuel);
the linear model is flown on JSBSim's own step with the input samples JSBSim applied over each
step (zero-order hold), discretised exactly so that its own error is nil
(``tests/test_simulate.py``), and sampled where JSBSim recorded.
"""

from __future__ import annotations

import functools
import math
import traceback
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from linval import axes
from linval.errors import EnvelopeError, LinvalError
from linval.inputs import DEFAULT_DURATION, DEFAULT_START, DEFAULT_WIDTH  # noqa: F401
from linval.judge.compare import Comparison, compare, engine_facts
from linval.judge.tolerance import (
    TOLERANCE_SETS,
    ToleranceSet,
    get_tolerance,
    manoeuvre_timing,
    resolve_tolerance,
)
from linval.linear.augment import add_output
from linval.linear.model import LinearModel
from linval.linear.simulate import DiscreteSimulator, simulate
from linval.linear.solve import Mode, modes
from linval.manoeuvres import Manoeuvre, canonical_input
from linval.response import Response
from linval.units import G0

#: Channels recorded on both sides and compared by default for longitudinal inputs (the
#: lateral ones, and the defaults of any input, are looked up by axis in :mod:`linval.axes`).
CHANNELS: tuple[str, ...] = axes.CHANNELS["longitudinal"]
#: Modes whose estimate from the free response is judged, per input: an elevator input excites
#: the short period (and, given time, the phugoid); a throttle input mainly the phugoid.
JUDGED_MODES: dict[str, set[str]] = {
    "eta": {"short period", "phugoid"},
    "epsilon": {"phugoid"},
    "xi": {"dutch roll"},
    "zeta": {"dutch roll"},
}
#: Throttle step for the engine fit the linear model uses [normalised]. Small, because the
#: linear model is the tangent at the trim: JSBSim's turbines are rate-limited ramps, so a 1 %
#: step fits T_tau ≈ 0.014 s with an 81 % fit on the A4 while 0.1 % completes within a frame
#: (T_tau ≈ 0, fit 99.99 %), and only the small-step model makes the nonlinear-minus-linear
#: error vanish like amplitude² (slope 2.0-2.1 for u, h, θ against 0.7-0.9 with the 1 % fit).
#: Pistons are true lags and fit the same T_tau at either step.
ENGINE_STEP = 0.001
#: JSBSim integrates at dt (1/240 s by default, for accuracy: its integration error is first
#: order in dt) and linval records every RECORD_EVERY-th step (120 Hz): ample for responses
#: whose fastest mode is a few rad/s, and reading the channels through the Python binding
#: costs ~1 µs a step next to a 5 µs run(), so recording every step alone would cost 18 %.
RECORD_EVERY = 2


@dataclass(frozen=True, eq=False)
class ConditionModel:
    """Everything linval derives once per flight condition.

    Parameters
    ----------
    op : OperatingPoint
        The trim.
    airframe : LinearModel
        States ``u, w, q, theta``; inputs ``eta`` [rad], ``tau`` [lbf].
    model : LinearModel
        The augmented model: states ``u, w, q, theta, h, tau``; inputs ``eta``, ``epsilon``;
        outputs :data:`CHANNELS`.
    engine : EngineModel
        The engine model chosen (:func:`linval.nonlinear.engine.identify_engine_model`):
        ``model``, and the first-order fit's ``k_tau`` [lbf], ``T_tau`` [s] and quality.
    modes : tuple of Mode
        The augmented model's modes.
    """

    op: Any
    airframe: LinearModel
    model: LinearModel
    engine: Any
    modes: tuple[Mode, ...]
    simulators: dict[float, DiscreteSimulator] = field(default_factory=dict, repr=False)
    source: str | None = None  # the user's model file, when it replaces linval's model

    def simulator(self, dt: float) -> DiscreteSimulator:
        """The model discretised at ``dt``, computed once."""
        key = round(dt, 12)
        if key not in self.simulators:
            self.simulators[key] = DiscreteSimulator(self.model, dt)
        return self.simulators[key]

    def oscillatory_poles(self) -> list[tuple[str, complex]]:
        """Named upper-half-plane poles of the oscillatory modes."""
        out = []
        for m in self.modes:
            if m.name == "engine":  # the engine's own roots (propeller speed): not judged
                continue
            for p in m.eigenvalues:
                if complex(p).imag > 0:
                    out.append((m.name, complex(p)))
        return out

    def summary(self) -> dict[str, Any]:
        """Scalars for tables: trim, engine fit, modes."""
        d: dict[str, Any] = {
            "V0": self.op.V0,
            "alpha_e_deg": math.degrees(self.op.alpha_e),
            "theta_e_deg": math.degrees(self.op.theta_e),
            "elevator_e_deg": math.degrees(self.op.controls["elevator_rad"]),
            "throttle_e": float(np.mean(self.op.controls["throttle"])),
            "k_tau": self.engine.k_tau,
            "T_tau": self.engine.T_tau,
            "engine_fit_percent": self.engine.fit_percent,
            "engine_adequate": bool(getattr(self.engine, "adequate", True)),
            "engine_model": str(getattr(self.engine, "model", "first-order lag")),
            "engine_dt": float(getattr(self.engine, "dt", 0.0) or 0.0) or None,
            "engine_step": float(getattr(self.engine, "step", 0.0) or 0.0) or None,
            # the 6-DoF model of a turning propeller (linval.nonlinear.engine.
            # torque_couples_axes): its name says so in reports
            "linear_model": self.model.name,
            "axes_coupled": bool(self.model.condition.get("axes_coupled", False)),
        }
        for m in self.modes:
            key = m.name.replace(" ", "_")
            d[f"mode.{key}.wn"] = m.wn
            d[f"mode.{key}.zeta"] = m.zeta
        return d


def validation_model(
    session,
    op,
    airframe: LinearModel,
    engine,
    *,
    coupling: bool = True,
    both_axes: LinearModel | None = None,
) -> LinearModel:
    """The augmented model linval validates with, from the airframe model and the engine fit.

    Cook's eq. 5.133 plus height (:func:`linval.nonlinear.linearize.augmented_model`) with
    the measured thrust derivatives, the output ``az`` and, with ``coupling``, JSBSim's height
    coupling and total-thrust output (:func:`atmosphere_coupling`). States ``u, w, q, theta,
    h, tau``; inputs ``eta, epsilon``; outputs :data:`CHANNELS`.

    ``both_axes`` (a 6-DoF airframe, :func:`linval.nonlinear.lateral.linearize_axis` with
    ``axis="both", heading=True``) replaces ``airframe`` for a propeller-speed engine whose
    torque couples the axes (:func:`linval.nonlinear.engine.torque_couples_axes`): the model
    then also has the lateral states, inputs and outputs (:data:`linval.axes.LATERAL_OUTPUTS`).
    """
    from linval.nonlinear.linearize import augmented_model

    if getattr(engine, "propeller", None) is not None:  # the engine model of issue 14
        from linval.nonlinear.engine import augmented_propeller_model

        model = augmented_propeller_model(op, both_axes or airframe, engine.propeller)
    else:
        both_axes = None
        airframe = with_measured_thrust_derivatives(airframe, engine)
        model = augmented_model(session, op, engine, model=airframe)
    dg_dh = 0.0
    if coupling:
        terms = atmosphere_coupling(session, op, lateral=both_axes is not None)
        model = with_atmosphere_coupling(model, terms)
        dg_dh = terms["g_h"]
    # Output rows last: a_z is built from the final ẇ row (height column and thrust terms
    # included), so it cannot miss a term that an augmentation added to A after it.
    model = with_normal_acceleration(model, op, dg_dh=dg_dh)
    return model if both_axes is None else axes.with_lateral_outputs(model, op)


def with_measured_thrust_derivatives(airframe: LinearModel, engine) -> LinearModel:
    """Replace the geometric thrust column ``x_τ, z_τ, m_τ`` by the measured one.

    The engine fit measures how the airframe's accelerations change per lbf of thrust change
    (settled throttle step, airframe frozen). That includes what the thrust line alone misses:
    propeller slipstream over the tail and power effects in the aerodynamic tables. On the
    c172p they reverse the sign of m_τ (geometric +6.7e-4, measured −1.1e-3 rad/(s²·lbf)); on
    jets they agree with the geometry. The geometric values stay in ``condition``.
    """
    measured = getattr(engine, "accel_per_lbf", None) or {}
    if "tau" not in airframe.inputs or not all(k in measured for k in ("x_tau", "z_tau", "m_tau")):
        return airframe
    B = airframe.B
    j = airframe.input_index("tau")
    geometric = {
        k: float(B[airframe.state_index(s), j])
        for k, s in (("x_tau", "u"), ("z_tau", "w"), ("m_tau", "q"))
    }
    for k, s in (("x_tau", "u"), ("z_tau", "w"), ("m_tau", "q")):
        B[airframe.state_index(s), j] = measured[k]
    return airframe.with_matrices(
        B=B,
        condition={
            "thrust_derivatives_geometric": geometric,
            "thrust_derivatives": {k: float(measured[k]) for k in geometric},
        },
    )


def with_normal_acceleration(model: LinearModel, op, *, dg_dh: float = 0.0) -> LinearModel:
    """Add the output ``az``: specific force along body z at the c.g. [ft/s², down positive].

    In body axes ``ẇ = Z/m + g cos θ cos φ + q U − p V``, so the specific force an
    accelerometer measures (JSBSim's ``forces/fbz-total-lbs`` over mass) is, perturbed about
    wings-level trim, ``az = ẇ − Ue q + g sin θe θ − cos θe Δg``. Its C row is the model's
    *final* ``ẇ`` row — every column, the height and thrust ones included — less the kinematic
    term ``Ue q``, the attitude-gravity term and, in the height column, the gravity gradient
    ``cos θe ∂g/∂h`` (``dg_dh`` [1/s²]; the rest of ``z_h`` is aerodynamic: thinner air, less
    lift). Its D row is ``ẇ``'s B row. Build it after every augmentation that touches A.
    """
    iw = model.state_index("w")
    c = model.A[iw].copy()
    c[model.state_index("q")] -= op.Ue
    c[model.state_index("theta")] = 0.0  # θ enters ẇ through gravity only
    if "psi" in model.states:  # ψ through the Coriolis acceleration only (6-DoF models)
        c[model.state_index("psi")] = 0.0
    if "h" in model.states:
        c[model.state_index("h")] -= math.cos(op.theta_e) * dg_dh
    d = model.B[iw].copy()
    return add_output(model, "az", c, d, unit="ft/s^2")


#: Height step for the density/gravity-gradient derivatives [ft]: the atmosphere is smooth in
#: h (exponential-like density), so a central difference over ±5 ft is exact to ~1e-8 and
#: far above rounding (forces change by ~1e-4 relative).
HEIGHT_STEP_FT = 5.0
#: Relative velocity step for the thrust sensitivities (as the linearisation uses).
VELOCITY_STEP_REL = 1e-4


def atmosphere_coupling(session, op, *, lateral: bool = False) -> dict[str, float]:
    """Sensitivities JSBSim has that Cook's model leaves out, by central differences at trim.

    * ``x_h, z_h, m_h``: ∂(u̇, ẇ, q̇)/∂h [1/s², 1/s², rad/(ft·s²)] — the density and gravity
      gradients. Cook's height is a pure integrator; in JSBSim a climb thins the air, which
      couples h back into the phugoid (on the A4 at M0.7 the phugoid frequency moves by 12 %
      and a doublet's u and h responses are 7.5 % and 11 % off without it).
    * ``T_u, T_w, T_h``: ∂(total thrust)/∂(u, w, h) at fixed throttle and spool speed [lbf per
      ft/s or ft], so the linear model's thrust output is the *total* thrust perturbation that
      JSBSim reports, not only the throttle-driven lag state τ.
    * ``g_h``: ∂g/∂h [1/s²], the gravity gradient alone (about −2g/R), which an accelerometer
      does not feel: :func:`with_normal_acceleration` takes it out of ``z_h``.
    * with ``lateral``: ``y_h, l_h, n_h`` too, ∂(v̇, ṗ, ṙ)/∂h (a propeller's torque thins
      with the air).
    """
    from linval.nonlinear.lateral import _ACC6, _ROW
    from linval.nonlinear.linearize import _ACC, TrimSnapshot, ensure_at_trim

    ensure_at_trim(session, op)
    snap = TrimSnapshot(session, _ACC6 if lateral else _ACC)
    rows = (
        {
            k: _ROW[s]
            for k, s in (
                ("x_h", "u"),
                ("z_h", "w"),
                ("m_h", "q"),
                ("y_h", "v"),
                ("l_h", "p"),
                ("n_h", "r"),
            )
        }
        if lateral
        else {"x_h": 0, "z_h": 1, "m_h": 2}
    )
    thrust_nodes = [
        session.node(f"propulsion/engine[{i}]/thrust-lbs") for i in range(session.n_engines)
    ]
    gravity = session.node("accelerations/gravity-ft_sec2")

    def both(offsets):
        acc = snap.evaluate(offsets)
        return acc, sum(n.get_double_value() for n in thrust_nodes)

    out: dict[str, float] = {}
    try:
        dv = VELOCITY_STEP_REL * op.V0
        for state, ic, step in (
            ("h", "ic/h-sl-ft", HEIGHT_STEP_FT),
            ("u", "ic/u-fps", dv),
            ("w", "ic/w-fps", dv),
        ):
            ap, tp = both({ic: step})
            gp = gravity.get_double_value()
            am, tm = both({ic: -step})
            if state == "h":
                dacc = (ap - am) / (2 * step)
                out.update({k: float(dacc[i]) for k, i in rows.items()})
                out["g_h"] = float((gp - gravity.get_double_value()) / (2 * step))
            out[f"T_{state}"] = float((tp - tm) / (2 * step))
    finally:
        snap.restore()
    return out


def with_atmosphere_coupling(model: LinearModel, coupling: Mapping[str, float]) -> LinearModel:
    """Put the height column (x_h, z_h, m_h) into A and the speed/height terms into ``tau``."""
    A, C = model.A, model.C
    ih = model.state_index("h")
    for row, key in (
        ("u", "x_h"),
        ("w", "z_h"),
        ("q", "m_h"),
        ("v", "y_h"),
        ("p", "l_h"),
        ("r", "n_h"),
    ):
        if key in coupling and row in model.states:
            A[model.state_index(row), ih] = coupling[key]
    if "tau" in model.outputs:
        it = model.output_index("tau")
        for st in ("u", "w", "h"):
            C[it, model.state_index(st)] += coupling[f"T_{st}"]
    return model.with_matrices(A=A, C=C, condition={"atmosphere_coupling": dict(coupling)})


@dataclass(frozen=True, eq=False)
class ValidationResult:
    """One case: the comparison, both responses, the condition's model and what happened."""

    case: Mapping[str, Any]
    condition_model: ConditionModel
    comparison: Comparison
    nonlinear: Response
    linear: Response
    event: Mapping[str, Any] | None = None
    decomposition: Any = None  # linval.decompose.Decomposition, with --decompose

    @property
    def passed(self) -> bool:
        return self.comparison.passed and self.event is None

    @property
    def diagnosis(self) -> str | None:
        """The case's diagnosis (``holds``, ``nonlinear``, ``model``, ``not excited``), when
        the error was decomposed."""
        return self.decomposition.diagnosis if self.decomposition is not None else None

    def to_dict(self) -> dict[str, Any]:
        """The ``validate --json`` form."""
        c = self.comparison
        return {
            "case": dict(self.case),
            "trim": self.condition_model.summary(),
            "engine": engine_facts(self.condition_model.engine, c),
            "test": c.test,
            "verdict": c.verdict,
            "modes": [
                {"name": m.name, "wn": m.wn, "zeta": m.zeta} for m in self.condition_model.modes
            ],
            "channels": [self._channel_dict(r) for r in c.channels],
            "estimated_modes": [m.to_dict() for m in c.modes],
            "tolerance": c.tolerance.name,
            "event": dict(self.event) if self.event else None,
            "pass": self.passed,
            **(
                {
                    "diagnosis": self.diagnosis,
                    "decomposition": {
                        "flights": self.decomposition.flights,
                        "model_threshold": self.decomposition.model_threshold,
                        **dict(self.decomposition.meta),
                    },
                }
                if self.decomposition is not None
                else {}
            ),
            **({"model_file": self.condition_model.source} if self.condition_model.source else {}),
        }

    def _channel_dict(self, r) -> dict[str, Any]:
        d = r.to_dict()
        if self.decomposition is not None:
            try:
                d.update(self.decomposition.channel(r.name).to_dict())
            except KeyError:
                pass
        return d


def manoeuvre_from_spec(spec: Mapping[str, Any], duration: float | None = None) -> Manoeuvre:
    """Build a :class:`Manoeuvre` from ``{"input", "shape", "amplitude", "start", "width"}``.

    ``amplitude`` is a string with its unit (``"0.5deg"``, ``"0.01rad"``, ``"2%"``: preferred)
    or a number in the input's unit (rad for ``eta``, normalised for ``epsilon``). Checked by
    :func:`linval.inputs.manoeuvre`; raises :class:`~linval.errors.InputError`.
    """
    from linval.inputs import manoeuvre_from_spec as checked

    return checked(spec, duration)


class Validator:
    """Runs validation cases, keeping sessions and per-condition models across them.

    Parameters
    ----------
    dt : float, optional
        JSBSim time step [s] (default :data:`linval.nonlinear.session.DEFAULT_DT`). Results are
        recorded at every step.
    engine_step : float
        Throttle step used to identify ``k_tau, T_tau`` [normalised].
    coupling : bool
        Add JSBSim's height coupling (density/gravity gradient) and the thrust's speed and
        height dependence to the book's model (default); off gives Cook's model unchanged.
    """

    def __init__(
        self,
        dt: float | None = None,
        engine_step: float | None = None,
        coupling: bool = True,
        record_every: int | None = None,
    ):
        from linval.inputs import time_step
        from linval.nonlinear.session import DEFAULT_DT

        self.dt = DEFAULT_DT if dt is None else time_step(dt)
        self.engine_step = float(engine_step or ENGINE_STEP)
        self.coupling = bool(coupling)
        self.record_every = int(record_every or RECORD_EVERY)
        self.record_dt = self.record_every * self.dt
        self._sessions: dict[str, Any] = {}
        self._models: dict[str, ConditionModel] = {}
        self._baselines: dict[tuple, Response] = {}
        self._tolerances: dict[tuple, tuple[Any, ToleranceSet]] = {}
        self._parent: Validator | None = None
        self._refined: Validator | None = None
        #: JSBSim flights flown so far (forced and baselines), for sweeps' and benchmarks'
        #: accounting.
        self.flights = 0

    # -- cached pieces -------------------------------------------------------------------------
    def session(self, aircraft: str):
        """The flight session of ``aircraft`` (one per aircraft, kept across cases).

        Flights and analysis (linearisation, engine identification) use separate JSBSim
        instances: the analysis writes initial conditions, freezes propagation and evaluates
        at dt = 0, and none of that may leak into a flight. Re-trimming the flight instance is
        bit-identical whatever was flown before.
        """
        from linval.nonlinear.session import Session

        key = aircraft.lower()
        if key not in self._sessions:
            self._sessions[key] = Session(aircraft, dt=self.dt)
        return self._sessions[key]

    def analysis_session(self, aircraft: str):
        """A new JSBSim instance of ``aircraft`` for one condition's analysis (a clone of the
        flight session's loaded model: loading costs milliseconds)."""
        return self.session(aircraft).clone()

    @staticmethod
    def _key(condition) -> str:
        try:
            return _condition_key(condition)
        except TypeError:  # an unhashable condition-like object: no memo
            return _condition_key.__wrapped__(condition)

    def refined(self) -> Validator:
        """This validator at half the time step, recording on the same time grid.

        It shares this validator's condition models (trim, linearisation, engine fit: none
        depends on dt), flies its own JSBSim instances at ``dt/2`` and the linear model on
        that step: what a Richardson estimate of JSBSim's integration error needs.
        """
        if self._refined is None:
            r = Validator(
                dt=self.dt / 2,
                engine_step=self.engine_step,
                coupling=self.coupling,
                record_every=2 * self.record_every,
            )
            r._parent = self
            self._refined = r
        return self._refined

    def prepare(
        self, condition, model: str | LinearModel | None = None, *, axis: str = "longitudinal"
    ) -> ConditionModel:
        """Trim, linearise and identify the engine for ``condition`` (cached).

        With ``model`` (a model file path or a :class:`LinearModel`), that model replaces
        linval's linearisation; the trim and the engine fit stay linval's (see
        :func:`user_condition_model`). For a lateral ``axis`` (or ``"both"``) linval's model
        also carries the lateral block (:mod:`linval.axes`).
        """
        if self._parent is not None:
            return self._parent.prepare(condition, model, axis=axis)
        if axis != "longitudinal" and model is None:
            return self._prepare_lateral(condition)
        if model is not None:
            key = ("user", self._key(condition), _model_key(model))
            if key not in self._models:
                self._models[key] = user_condition_model(self.prepare(condition), model)
            return self._models[key]
        from linval.nonlinear.engine import identify_engine_model, torque_couples_axes
        from linval.nonlinear.linearize import linearize

        key = self._key(condition)
        if key not in self._models:
            # A fresh analysis instance per condition: the analysis writes initial conditions
            # that leave traces in the last bits of a later trim of the same instance (1e-15
            # on the A4), and the model must depend on the condition alone — not on which
            # conditions a worker happened to analyse before — for reruns to be bit-identical.
            s = self.analysis_session(condition.aircraft)
            op = self._trim(s, condition)
            # the analysis session is ours alone: no scratch copies needed
            airframe = linearize(s, op, in_place=True)
            step = self.engine_step
            th = float(np.max(op.controls["throttle"])) if op.controls["throttle"] else 0.0
            if th + step > 1.0:  # at full throttle identify with a step down
                step = -step
            # turbines: rate limits yes, the T_τ(a) curve (0.5 s) only in `linval engine`
            engine = identify_engine_model(s, op, step=step, curve=False, in_place=True)
            both, uncoupled = None, None
            if torque_couples_axes(s, engine):  # a propeller's torque: the 6-DoF model
                from linval.nonlinear.lateral import linearize_axis

                try:
                    both = linearize_axis(s, op, "both", heading=True, in_place=True)
                except LinvalError as exc:  # no aileron or rudder linval can move
                    uncoupled = (
                        f"the propeller's torque couples the axes, but the 6-DoF "
                        f"model cannot be built ({exc}): the longitudinal model is "
                        "used, without that coupling"
                    )
            model = validation_model(
                s, op, airframe, engine, coupling=self.coupling, both_axes=both
            )
            if uncoupled:
                model.condition["axes_note"] = uncoupled
            self._models[key] = ConditionModel(op, airframe, model, engine, modes(model))
        return self._models[key]

    def _prepare_lateral(self, condition) -> ConditionModel:
        """The longitudinal condition model with the lateral block added (cached)."""
        key = ("lateral", self._key(condition))
        if key not in self._models:
            cm = self.prepare(condition)
            if "p" in cm.model.states:  # already of both axes (a propeller's torque)
                return cm
            s = self.analysis_session(condition.aircraft)  # fresh, as prepare() explains
            lateral = axes.lateral_validation_model(s, self._trim(s, condition))
            model = axes.with_lateral(cm.model, lateral)
            self._models[key] = ConditionModel(cm.op, cm.airframe, model, cm.engine, modes(model))
        return self._models[key]

    def _trim(self, session, condition):
        from linval.nonlinear.trim import trim

        return trim(session, condition)

    def _flight_trim(self, condition):
        """The trim in the flight session (cached); it must equal the analysis trim."""
        key = ("flight", self._key(condition))
        if key not in self._models:
            op = self._trim(self.session(condition.aircraft), condition)
            ref = self.prepare(condition).op
            if op.states != ref.states:
                raise LinvalError(
                    f"the flight and analysis trims of {condition.label} differ; "
                    "JSBSim is not deterministic here"
                )
            self._models[key] = op
        return self._models[key]

    def baseline(self, condition, duration: float, lateral: bool = False) -> Response:
        """The unforced flight from the trim (cached per condition, duration and whether the
        lateral channels are recorded)."""
        from linval.nonlinear.fly import fly

        key = (self._key(condition), round(duration, 9), bool(lateral))
        if key not in self._baselines:
            s = self.session(condition.aircraft)
            self._baselines[key] = fly(
                s,
                self._flight_trim(condition),
                Manoeuvre({}, duration),
                record_dt=self.record_dt,
                baseline=True,
                lateral=lateral,
            )
            self.flights += 1
        return self._baselines[key]

    # -- one case ------------------------------------------------------------------------------
    def fly_pair(
        self, condition, manoeuvre: Manoeuvre, *, model: str | LinearModel | None = None
    ) -> tuple[Response, Response, dict | None]:
        """Fly JSBSim (minus the baseline) and the linear model through ``manoeuvre``."""
        from linval.nonlinear.fly import fly

        axis = axes.axis_of(manoeuvre.inputs)
        cm = self.prepare(condition, model, axis=axis)
        check_model_inputs(cm, manoeuvre)
        s = self.session(condition.aircraft)
        lateral = axis != "longitudinal"
        forced = fly(
            s, self._flight_trim(condition), manoeuvre, record_dt=self.record_dt, lateral=lateral
        )
        self.flights += 1
        event = forced.meta.get("event")
        base = self.baseline(condition, manoeuvre.duration, lateral)
        if forced.n != base.n:
            base = _truncate(base, forced.n)
        nonlinear = forced.minus(base, source="jsbsim").with_meta(
            **{k: v for k, v in forced.meta.items()}
        )
        linear = self._linear(cm, manoeuvre, forced)
        return nonlinear, linear, event

    def _linear(self, cm: ConditionModel, manoeuvre: Manoeuvre, forced: Response) -> Response:
        """The linear model flown on JSBSim's own step, then sampled where JSBSim recorded.

        The linear model runs at the integration step ``dt`` with the input samples JSBSim
        applied over each step (``signal(t_k)``; zero over the first step, before which the
        trim's derivatives were computed), so it is exact for any input shape, then keeps
        every ``record_every``-th sample. Saturation of the surface is JSBSim's nonlinearity
        and is not given to the linear model.
        """
        every = self.record_every
        n_fine = (forced.n - 1) * every + 1
        t_fine = np.arange(n_fine) * self.dt
        inputs = {
            k: v
            for k, v in manoeuvre.sample(t_fine).items()
            if k in cm.model.inputs or k in manoeuvre.inputs
        }  # undriven axis: absent
        for v in inputs.values():
            v[0] = 0.0
        # The thrust is taken one step later than the other outputs, to JSBSim's frame order:
        # its propulsion runs after the FCS within a frame, so the thrust recorded at t_n has
        # already responded to the throttle applied from t_n (the force acting over
        # [t_n, t_n+1)): in the discrete model, the lag state after the step, τ[n+1]. (On the
        # A4 without it a 0.002 throttle step shows a 13.5 lbf "error" of 17 lbf in the very
        # first sample and nowhere else.) Only the recorded samples are computed.
        lin = simulate(
            cm.model, t_fine, inputs, simulator=cm.simulator(self.dt), every=every, lead=("tau",)
        )
        return Response(forced.time, lin.values, lin.names, lin.units, lin.source, lin.meta)

    def validate(
        self,
        condition,
        manoeuvre: Manoeuvre,
        *,
        tolerance: str | ToleranceSet | Mapping | None = None,
        channels: Sequence[str] | None = None,
        case: Mapping[str, Any] | None = None,
        model: str | LinearModel | None = None,
        decompose: bool = False,
        model_threshold: float | None = None,
        report_modes: bool = True,
    ) -> ValidationResult:
        """Fly one case and compare; leaving the envelope is reported in ``event``.

        Parameters
        ----------
        model : str or LinearModel, optional
            A linear model (file) to validate instead of linval's own linearisation.
        decompose : bool
            Also split the error into its nonlinear, model and integration parts
            (:mod:`linval.decompose`: four more flights and one at dt/2).
        model_threshold : float, optional
            Fraction of a channel's linear peak above which its model part is diagnosed
            "model" (default :data:`linval.decompose.MODEL_ERROR_FRACTION`).
        report_modes : bool
            Also estimate the modes the tolerance reports but does not judge (see
            :func:`linval.judge.compare.compare`; campaign cases do not).
        """
        from linval._blas import single_thread

        with single_thread():
            return self._validate(
                condition,
                manoeuvre,
                tolerance=tolerance,
                channels=channels,
                case=case,
                model=model,
                decompose=decompose,
                model_threshold=model_threshold,
                report_modes=report_modes,
            )

    def _validate(
        self,
        condition,
        manoeuvre: Manoeuvre,
        *,
        tolerance,
        channels,
        case,
        model,
        decompose,
        model_threshold,
        report_modes=True,
    ) -> ValidationResult:
        from linval.decompose import check_threshold
        from linval.inputs import check_flight, mirrored

        threshold = check_threshold(model_threshold)
        cm = self.prepare(condition, model, axis=axes.axis_of(manoeuvre.inputs))
        check_flight(self, condition, manoeuvre)  # the travel left at this trim, before flying
        if decompose:
            check_flight(
                self,
                condition,
                mirrored(manoeuvre),
                note="the decomposition also flies the input at the opposite sign",
            )
        nonlinear, linear, event = self.fly_pair(condition, manoeuvre, model=model)
        chans = _channels_of(cm, channels, nonlinear, manoeuvre.inputs)
        comparison = self._compare(
            cm, manoeuvre, nonlinear, linear, event, tolerance, chans, report_modes
        )
        result = ValidationResult(dict(case or {}), cm, comparison, nonlinear, linear, event)
        if decompose:
            result = replace(
                result,
                decomposition=self._decompose(condition, manoeuvre, result, model, threshold),
            )
        return result

    def _compare(
        self,
        cm: ConditionModel,
        manoeuvre: Manoeuvre,
        nonlinear: Response,
        linear: Response,
        event,
        tolerance,
        chans: Sequence[str],
        report_modes: bool = True,
    ) -> Comparison:
        driven = set(manoeuvre.inputs)
        tol = self._tolerance(tolerance, driven, manoeuvre)
        judge = set().union(*(JUDGED_MODES[i] for i in driven)) if driven else set()
        return compare(
            nonlinear,
            linear,
            channels=chans,
            tolerance=tol,
            linear_poles=axes.poles_for(cm.oscillatory_poles(), driven, cm.modes),
            free_from=_input_end(manoeuvre),
            judge_modes=judge,
            meta={"event": event} if event else None,
            mode_channels=axes.mode_channels(driven),
            report_modes=report_modes,
        )

    def _tolerance(self, tolerance, driven: set[str], manoeuvre: Manoeuvre) -> ToleranceSet:
        """``effective_tolerance(get_tolerance(tolerance), driven, manoeuvre)``, kept per set
        (a shipped name, a set object, a table's content), driven inputs and manoeuvre timing:
        a campaign's cases share a few, and resolving the set again was 50 µs (warm) of every
        case. A tolerance file is read again each time (it may have changed)."""
        if (
            tolerance is None
            or isinstance(tolerance, ToleranceSet)
            or (isinstance(tolerance, str) and tolerance in TOLERANCE_SETS)
        ):
            base = get_tolerance(tolerance)
            what: tuple = ("set", id(base))
        elif isinstance(tolerance, Mapping):
            import json

            base, what = tolerance, ("table", json.dumps(tolerance, sort_keys=True, default=str))
        else:
            return effective_tolerance(get_tolerance(tolerance), driven, manoeuvre)
        key = (what, frozenset(driven), manoeuvre_timing(manoeuvre))
        hit = self._tolerances.get(key)
        if hit is None:
            if len(self._tolerances) >= 256:
                self._tolerances.clear()
            # the source is kept with the result: alive, no other set can take its id
            hit = self._tolerances[key] = (
                base,
                effective_tolerance(get_tolerance(tolerance), driven, manoeuvre),
            )
        return hit[1]

    def _decompose(
        self, condition, manoeuvre: Manoeuvre, result: ValidationResult, model, threshold: float
    ):
        """The error of ``result`` (flown at ``manoeuvre``) split into its parts."""
        from linval.decompose import Decomposition, error_model, parts_and_signals, worst

        chans = [r.name for r in result.comparison.channels]
        flights = {1.0: (result.nonlinear, result.linear)}
        events = {}
        for k in (-1.0, 0.5, -0.5):
            nl, lin, ev = self.fly_pair(condition, manoeuvre.scaled(k), model=model)
            flights[k] = (nl, lin)
            if ev:
                events[k] = ev
        fine = self.refined()
        before = fine.flights
        nl2, lin2, ev2 = fine.fly_pair(condition, manoeuvre, model=model)
        if ev2:
            events["dt/2"] = ev2
        n_flights = 3 + (fine.flights - before)  # ±a/2 and −a at dt; +a (and baseline) at dt/2
        if events or result.event:
            what = ", ".join(f"{k}×a" if isinstance(k, float) else k for k in events) or "+a"
            return Decomposition(
                1.0,
                (),
                "nonlinear",
                n_flights,
                threshold,
                {"note": f"not decomposed: the flight at {what} left the envelope"},
            )
        n = min(r[0].n for r in flights.values())
        n = min(n, nl2.n)
        cut = lambda r: {c: r[c][:n] for c in chans}  # noqa: E731
        pair = lambda k: (cut(flights[k][0]), cut(flights[k][1]))  # noqa: E731
        em = error_model(
            (0.5, pair(0.5), pair(-0.5)),
            (1.0, pair(1.0), pair(-1.0)),
            (1.0, cut(nl2), cut(lin2)),
            chans,
        )
        parts, signals = [], {}
        time = result.nonlinear.time[:n]
        for r in result.comparison.channels:
            m = r.metrics
            # sized on what the rule judges: its record window, or a thrust step's steady change
            steady = (r.details or {}).get("steady_window")
            window = steady or getattr(r.tolerance, "window", None)
            select = (
                None
                if window is None
                else ((time >= window[0] - 1e-9) & (time <= window[1] + 1e-9))
            )
            cp, signals[r.name] = parts_and_signals(
                em,
                r.name,
                m.unit,
                1.0,
                result.nonlinear[r.name][:n],
                result.linear[r.name][:n],
                excited=m.excited,
                failed=r.passed is False,
                threshold=threshold,
                select=select,
                steady=steady is not None,
            )
            parts.append(cp)
        judged = {r.name for r in result.comparison.channels if r.passed is not None}
        pool = [p.diagnosis for p in parts if p.name in judged] or [p.diagnosis for p in parts]
        return Decomposition(
            1.0,
            tuple(parts),
            worst(pool),
            n_flights,
            threshold,
            signals=signals,
            time=result.nonlinear.time[:n],
        )

    def sweep(
        self,
        condition,
        input: str,
        shape: str,
        amplitudes: Iterable[float],
        *,
        start: float = DEFAULT_START,
        width: float | None = None,
        duration: float | None = None,
        tolerance=None,
        channels: Sequence[str] | None = None,
        model: str | LinearModel | None = None,
        decompose: bool = True,
        model_threshold: float | None = None,
        dense: bool = False,
    ):
        """Amplitude sweep of one input shape: errors, validity limits, small-amplitude slope.

        With ``decompose`` (default) the error is split at the two smallest amplitudes
        (:func:`linval.sweep.sweep`): model errors are flagged and the validity limits judge
        the nonlinear part alone. ``result.meta["flights"]`` counts the JSBSim flights flown
        (baselines included).
        """
        from linval.inputs import check_flight, sweep_amplitudes
        from linval.sweep import sweep

        inp = canonical_input(input)
        amplitudes = sweep_amplitudes(amplitudes, inp)
        # the set resolved for the input only (which channels a sweep judges); each flight
        # resolves the base set itself, with that flight's record windows and step times
        base = get_tolerance(tolerance)
        tol = effective_tolerance(base, {inp})
        axis = axes.axis_of({inp})
        chans = _channels_of(
            self.prepare(condition, model, axis=axis), channels, _ALL_CHANNELS, {inp}
        )
        fine = self.refined()
        before = self.flights + fine.flights

        def manoeuvre(a: float) -> Manoeuvre:
            return manoeuvre_from_spec(
                {"input": inp, "shape": shape, "amplitude": a, "start": start, "width": width},
                duration,
            )

        for a in {max(amplitudes), min(amplitudes)}:  # bisection stays between grid points
            check_flight(self, condition, manoeuvre(a))

        def evaluate(a: float, validator: Validator = self) -> Comparison:
            r = validator.validate(
                condition, manoeuvre(a), tolerance=base, channels=chans, model=model
            )
            if r.event:
                ev = r.event
                raise EnvelopeError(ev.get("message", ev["kind"]), ev["kind"], ev["time"])
            return r.comparison

        from linval.manoeuvres import INPUTS

        res = sweep(
            evaluate,
            amplitudes,
            channels=chans,
            tolerance=tol,
            input=inp,
            unit=INPUTS[inp],
            refined=(lambda a: evaluate(a, fine)) if decompose else None,
            model_threshold=model_threshold,
            dense=dense,
        )
        res.meta["flights"] = self.flights + fine.flights - before
        return res


#: Names a user's model may use: states, inputs and outputs (with their units).
MODEL_STATES = (
    "u",
    "w",
    "alpha",
    "q",
    "theta",
    "h",
    "tau",
    "v",
    "beta",
    "p",
    "r",
    "phi",
    "psi",
    "phi_dot",
    "psi_dot",
)
MODEL_INPUTS = ("eta", "epsilon", "xi", "zeta")
#: Outputs a user's model may have: every channel linval records, either axis.
MODEL_OUTPUTS = axes.CHANNELS["longitudinal"] + axes.CHANNELS["lateral"]


def user_condition_model(base: ConditionModel, model: str | LinearModel) -> ConditionModel:
    """A :class:`ConditionModel` whose linear model is the user's, at linval's trim.

    The file is a ``linval tf`` model file (matrices or a derivative table). States and inputs
    use linval's names (:data:`MODEL_STATES`: ``w`` or ``alpha`` [rad], ``tau`` [lbf];
    :data:`MODEL_INPUTS`: ``eta``, ``xi``, ``zeta`` [rad], ``epsilon`` [throttle fraction]);
    outputs are matched by name against :data:`MODEL_OUTPUTS` (either axis; a lateral model
    such as a ``[laplace]`` file in beta, phi, psi with rates p, r is validated with aileron
    or rudder inputs). The trim, and the engine fit shown beside it, stay
    linval's: what is judged is the user's model of the perturbations about that trim.
    """
    from linval.errors import ModelError, unknown
    from linval.linear.modelfile import load_model

    source = None
    if not isinstance(model, LinearModel):
        source = str(model)
        model = load_model(model)
    for kind, names, valid in (
        ("state", model.states, MODEL_STATES),
        ("input", model.inputs, MODEL_INPUTS),
        ("output", model.outputs, MODEL_OUTPUTS),
    ):
        for n in names:
            if n not in valid:
                raise ModelError(
                    source,
                    f"model.{kind}s",
                    f"{unknown(kind, n, valid)}; linval's {kind}s are {', '.join(valid)}",
                )
    if not set(model.outputs) & set(MODEL_OUTPUTS):
        raise ModelError(
            source, "model.outputs", f"no output linval records (valid: {', '.join(MODEL_OUTPUTS)})"
        )
    return ConditionModel(
        base.op,
        base.airframe,
        model,
        base.engine,
        modes(model),
        source=source or model.name or "user model",
    )


def check_model_inputs(cm: ConditionModel, manoeuvre: Manoeuvre) -> None:
    """Refuse a manoeuvre that drives an input the linear model does not have."""
    from linval.errors import ModelError

    missing = [i for i in manoeuvre.inputs if i not in cm.model.inputs]
    if missing:
        raise ModelError(
            cm.source,
            "model.inputs",
            f"no input {missing[0]!r} for this "
            f"manoeuvre (the model's inputs: {', '.join(cm.model.inputs)})",
        )


class _AllChannels:
    """Stands for a response that has every channel (for choosing channels before a flight)."""

    def __contains__(self, name: object) -> bool:
        return True


_ALL_CHANNELS = _AllChannels()


def _channels_of(
    cm: ConditionModel,
    channels: Sequence[str] | None,
    nonlinear: Response | _AllChannels,
    driven: Iterable[str] = (),
) -> list[str]:
    """The channels to compare: those asked for (default all of the axis the ``driven``
    inputs belong to, :func:`linval.axes.channels_for`) that both sides have."""
    from linval.errors import ModelError

    if channels is not None and cm.source:
        for c in channels:
            if c not in cm.model.outputs:
                raise ModelError(
                    cm.source,
                    "model.outputs",
                    f"no output {c!r} (the model's outputs: {', '.join(cm.model.outputs)})",
                )
    return [
        c
        for c in (channels or axes.channels_for(driven))
        if c in nonlinear and c in cm.model.outputs
    ]


def _model_key(model: str | LinearModel) -> str:
    if isinstance(model, LinearModel):
        return f"id:{id(model)}"
    import hashlib
    from pathlib import Path

    try:  # the path too: the model's source is reported by name
        return f"{Path(model).resolve()}:{hashlib.sha256(Path(model).read_bytes()).hexdigest()}"
    except OSError:
        return str(model)  # load_model names the problem


def effective_tolerance(
    tol: ToleranceSet, driven: Iterable[str], manoeuvre: Manoeuvre | None = None
) -> ToleranceSet:
    """The tolerance set as it applies to a manoeuvre driving the inputs ``driven``.

    A set with named tests (``part60``, ``linval``) applies the test of the manoeuvre's kind,
    with its record windows and step times taken from ``manoeuvre``; a set without judges
    thrust for throttle inputs only (:func:`linval.judge.compare.resolve_tolerance`).
    """
    return resolve_tolerance(tol, driven, *manoeuvre_timing(manoeuvre))


def _truncate(r: Response, n: int) -> Response:
    return Response(r.time[:n], r.values[:, :n], r.names, r.units, r.source, r.meta)


def _input_end(manoeuvre: Manoeuvre) -> float | None:
    ends = [s.end for s in manoeuvre.inputs.values()]
    return max(ends) if ends else None


# -- the campaign runner -----------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class CaseOutcome:
    """What a campaign stores for one case (see :mod:`linval.campaign`)."""

    status: str  # "ok" | "failed" | "out-of-envelope"
    summary: dict[str, Any]
    histories: Response | None
    error: str | None


@functools.lru_cache(maxsize=1024)
def _condition_key(condition) -> str:
    """The cache key of a (frozen, hashable) flight condition: its canonical JSON, computed
    once per condition (five times a case otherwise: 0.4 ms of an A4 case)."""
    import json

    return json.dumps(condition.to_dict(), sort_keys=True)


def condition_from_case(case: Mapping[str, Any]):
    """The :class:`FlightCondition` of a campaign case dict."""
    from linval.condition import FlightCondition

    cond = {k: v for k, v in dict(case.get("condition", {})).items() if v is not None}
    return FlightCondition(aircraft=str(case["aircraft"]), **cond)


def run_case(case: Mapping[str, Any], cache: dict) -> CaseOutcome:
    """Run one campaign case; never raises for a case's own failure.

    ``cache`` is the worker's dict: the :class:`Validator` lives in it across cases.
    """
    v = cache.get("validator")
    if v is None or (case.get("dt") and abs(v.dt - float(case["dt"])) > 1e-12):
        v = cache["validator"] = Validator(dt=case.get("dt"))
    try:
        condition = condition_from_case(case)
        kind = case.get("kind", "validate")
        if kind == "sweep":
            return _run_sweep_case(v, condition, case)
        if kind == "frequency":
            from linval.frequency import run_frequency_case

            return run_frequency_case(v, condition, case)
        m = manoeuvre_from_spec(case["manoeuvre"], case.get("duration"))
        # the record keeps the verdict; the report estimates every mode from the histories
        r = v.validate(
            condition,
            m,
            tolerance=case.get("tolerance"),
            case=case,
            model=_case_model(case),
            report_modes=False,
        )
    except LinvalError as exc:
        return CaseOutcome("failed", {"error_type": type(exc).__name__}, None, str(exc))
    except Exception as exc:  # a bug or a JSBSim exception: record it, keep the campaign going
        tb = traceback.format_exc(limit=3)
        return CaseOutcome(
            "failed", {"error_type": type(exc).__name__}, None, f"{type(exc).__name__}: {exc}\n{tb}"
        )
    summary = _case_summary(r)
    hist = _histories(r)
    if r.event:
        return CaseOutcome(
            "out-of-envelope",
            summary,
            hist,
            f"{r.event['kind']} at t = {r.event['time']:.2f} s: {r.event.get('message', '')}",
        )
    return CaseOutcome("ok", summary, hist, None)


def _case_model(case: Mapping[str, Any]) -> str | None:
    """The user's model file of a campaign case, if it names one."""
    m = case.get("model")
    return str(m["file"]) if isinstance(m, Mapping) else (str(m) if m else None)


def _case_summary(r: ValidationResult) -> dict[str, Any]:
    d: dict[str, Any] = {"pass": bool(r.passed)}
    worst, worst_margin = None, -1.0
    d["test"] = r.comparison.test
    d["verdict"] = r.comparison.verdict
    for ch in r.comparison.channels:
        m = ch.metrics
        for key in (
            "peak_error",
            "t_peak_error",
            "rms_error",
            "fit_percent",
            "tic",
            "peak_value_error",
            "peak_time_error",
        ):
            d[f"{m.name}.{key}"] = _f(getattr(m, key))
        d.update(ch.summary_fields())
        if ch.tolerance is not None and ch.margin is not None:
            if ch.margin > worst_margin:
                worst, worst_margin = m.name, ch.margin
    d["worst_channel"] = worst
    d["worst_margin"] = _f(worst_margin)
    d.update(r.condition_model.summary())
    if r.condition_model.source:
        d["model_file"] = r.condition_model.source
    return d


def _histories(r: ValidationResult) -> Response:
    nl, lin = r.nonlinear, r.linear
    names, units, rows = [], [], []
    for ch in r.comparison.channels:
        for tag, resp in (("nonlinear", nl), ("linear", lin)):
            names.append(f"{tag}.{ch.name}")
            units.append(resp.unit(ch.name))
            rows.append(resp[ch.name])
    from linval.manoeuvres import INPUTS

    for inp in INPUTS:
        if inp in nl:
            names.append(f"input.{inp}")
            units.append(nl.unit(inp))
            rows.append(nl[inp])
    return Response(nl.time, np.array(rows), tuple(names), tuple(units), "case")


def _run_sweep_case(v: Validator, condition, case: Mapping[str, Any]) -> CaseOutcome:
    from linval.sweep import geometric_grid

    man = dict(case["manoeuvre"])
    sw = dict(case.get("sweep") or {})
    amps = sw.get("amplitudes")
    if isinstance(amps, Mapping):
        amps = geometric_grid(
            float(amps["min"]),
            float(amps["max"]),
            int(amps.get("n", 6)),
            bool(sw.get("both_signs", True)),
        )
    elif amps is None:
        inp = canonical_input(man.get("input", "eta"))
        amps = default_amplitudes(inp, bool(sw.get("both_signs", True)))
    res = v.sweep(
        condition,
        man.get("input", "eta"),
        man.get("shape", "doublet"),
        amps,
        start=float(man.get("start", DEFAULT_START)),
        width=man.get("width"),
        duration=case.get("duration"),
        tolerance=case.get("tolerance"),
        model=_case_model(case),
    )
    d: dict[str, Any] = {}
    for ch in res.channels:
        lim = res.limits[ch]
        d[f"{ch}.validity_limit"] = _f(lim.limit)
        d[f"{ch}.limit_bound"] = f"{lim.bound_positive}/{lim.bound_negative}"
        d[f"{ch}.slope"] = _f(res.slope[ch])
        d[f"{ch}.slope_relative"] = _f(res.slope_relative[ch])
        d[f"{ch}.model_error_percent"] = _f(res.model_error_percent.get(ch))
        d[f"{ch}.model_error"] = res.model_error.get(ch)
    limits = [res.limits[c].limit for c in res.channels if res.limits[c].limit is not None]
    d["validity_limit"] = min(limits) if limits else None
    d["model_error_channels"] = ",".join(c for c in res.channels if res.model_error.get(c))
    d["flights"] = res.meta.get("flights")
    d.update(v.prepare(condition).summary())
    return CaseOutcome("ok", d, None, None)


def default_amplitudes(input: str, both_signs: bool = True) -> list[float]:
    """The default sweep grid: elevator, aileron and rudder 0.02°…5°, throttle 0.002…0.3
    (8 points each sign)."""
    inp = canonical_input(input)
    angle = (math.radians(0.02), math.radians(5.0))
    lo, hi = {"eta": angle, "xi": angle, "zeta": angle, "epsilon": (0.002, 0.3)}[inp]
    from linval.sweep import geometric_grid

    return geometric_grid(lo, hi, 8, both_signs)


def _f(x):
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


__all__ = [
    "CHANNELS",
    "G0",
    "CaseOutcome",
    "ConditionModel",
    "ValidationResult",
    "Validator",
    "manoeuvre_from_spec",
    "run_case",
    "with_normal_acceleration",
]
