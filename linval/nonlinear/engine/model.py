"""Which engine model the linear model gets, and the augmented model with the propeller's states.

:func:`identify_engine_model` chooses by the engines' kind and identifies it
(:class:`EngineModel`, with the reason in one line):

* piston or electric engines with fixed-pitch propellers: the propeller-speed model
  (:mod:`.propeller`); so are constant-speed propellers whose blade sits at the trim on the
  pitch stop the governor holds it on (the governor cannot act: a fixed pitch);
* constant-speed propellers whose governor acts at the trim, turboprops: refused
  (:class:`~.frozen.EngineModelError`, with what was measured at the trim);
* turbines: the small-signal lag (:mod:`.lag`) plus the spool's rate limits and T_τ(a)
  (:mod:`.spool`); for one throttle step, :meth:`EngineModel.for_step` adds the equal-area lag
  of that step (:class:`~.spool.EquivalentLag`);
* anything else (rockets, mixed): the first-order lag.

The first-order fit is kept for every engine: its ``k_tau, T_tau`` remain the book's view and
the summary columns. :func:`augmented_propeller_model` builds the augmented model with the
propeller's states (and, on a 6-DoF airframe, the torque's lateral rows;
:func:`torque_couples_axes` says when they matter). A new engine model is a module of this
package plus a branch in :func:`identify_engine_model`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from linval.condition import OperatingPoint
from linval.nonlinear.engine.frozen import (
    MAX_DURATION,
)
from linval.nonlinear.engine.lag import MODEL_LAG, EngineFit, identify_engine
from linval.nonlinear.engine.propeller import (
    MODEL_PROPELLER,
    PropellerSpeedFit,
    check_propeller_model,
    identify_propeller_speed,
)
from linval.nonlinear.engine.spool import (
    MODEL_SPOOL,
    SPOOL_STEPS,
    EquivalentLag,
    SpoolFacts,
    equivalent_lag,
    identify_spool,
)
from linval.nonlinear.lateral import (
    ACCEL_ROW as _ROW6,  # the row of each acceleration in ACCELERATIONS_6DOF
)
from linval.nonlinear.linearize import ensure_at_trim, scratch_session
from linval.nonlinear.session import Session


def torque_couples_axes(session: Session, engine: EngineModel) -> bool:
    """True when the propeller-speed engine's torque couples the lateral motion into the
    longitudinal one: some propeller turns with ``propeller-sense`` ≠ 0 (JSBSim multiplies the
    torque reaction, gyroscopic moment and P-factor by it). A throttle input then rolls and
    yaws the aeroplane, and the gyroscopic moment ``(p, q, r) × I_p Ω`` pitches it; linval
    validates such an aircraft with the 6-DoF model (docs/linearize.md)."""
    if getattr(engine, "propeller", None) is None:
        return False
    return any(
        session.get(f"propulsion/engine[{i}]/propeller-sense") != 0
        for i in range(session.n_engines)
        if session.has(f"propulsion/engine[{i}]/propeller-sense")
    )


@dataclass(frozen=True, eq=False)
class EngineModel:
    """The engine model linval validates with, and why it was chosen.

    The first-order fit (``lag``) is kept for every engine: its ``k_tau, T_tau`` remain the
    book's view and the summary columns. ``model`` says which component
    :func:`linval.validation.model.validation_model` realises.

    Parameters
    ----------
    model : str
        :data:`MODEL_LAG`, :data:`MODEL_PROPELLER` or :data:`MODEL_SPOOL` (a turbine: the lag
        at small signal, or a static gain when the lag is shorter than a frame).
    lag : EngineFit
        The first-order fit at the small step.
    propeller : PropellerSpeedFit, optional
    spool : SpoolFacts, optional
    reason : str
        One line: why this model.
    equivalent : EquivalentLag, optional
        A turbine's lag for one throttle step (:meth:`for_step`): the linear model of that
        step realises ``equivalent.T_model`` instead of the small-signal ``T_tau``.
    """

    model: str
    lag: EngineFit
    propeller: PropellerSpeedFit | None = None
    spool: SpoolFacts | None = None
    reason: str = ""
    equivalent: EquivalentLag | None = None

    # the first-order fit's attributes, so that callers that knew EngineFit keep working
    def __getattr__(self, name):
        if name.startswith("__") or name in (
            "model",
            "lag",
            "propeller",
            "spool",
            "reason",
            "equivalent",
        ):
            raise AttributeError(name)
        return getattr(self.lag, name)

    @property
    def static_gain(self) -> bool:
        """True when the realised thrust lag is shorter than a frame (turbines at small
        signal): the model is then a static gain — lag not resolved at dt."""
        if self.model == MODEL_PROPELLER:
            return False
        if self.equivalent is not None:
            return not self.equivalent.resolved
        return not self.lag.resolved

    @property
    def realised_T_tau(self) -> float:
        """The thrust lag the linear model realises [s]: the step's equivalent lag where
        one was given (:meth:`for_step`), else the small-signal fit's."""
        return self.equivalent.T_model if self.equivalent is not None else self.lag.T_tau

    def for_step(self, session: Session, op: OperatingPoint, step: float) -> EngineModel:
        """This engine model for a throttle ``step``: a turbine gets the equal-area lag of
        that step (:func:`~.spool.equivalent_lag`, flown in a scratch session with the
        airframe frozen); any other engine is returned unchanged."""
        from dataclasses import replace

        if self.model != MODEL_SPOOL or not step:
            return self
        return replace(
            self, equivalent=equivalent_lag(session, op, self.lag, step, spool=self.spool)
        )

    @property
    def states(self) -> tuple[str, ...]:
        """The engine's states in the linear model."""
        return self.propeller.states if self.propeller is not None else ("tau",)

    def describe(self) -> str:
        """One line for consoles and reports."""
        lag = self.lag
        if self.model == MODEL_PROPELLER:
            p = self.propeller
            eig = ", ".join(_fmt_root(z) for z in _upper(p.eigenvalues))
            text = (
                f"propeller speed: states {', '.join(p.states)}; roots {eig} 1/s; "
                f"k_tau {p.k_tau:.5g} lbf; {p.rpm_per_speed:.3g} rpm per ft/s; fit "
                f"{self.model_fit_percent:.1f} % at a {lag.step:g} throttle step"
            )
            if p.governors:  # a constant-speed propeller on its stop: say so
                text += f"; propeller {p.pitch}"
            return text
        if self.equivalent is not None and self.equivalent.resolved:  # a step's own lag
            small = "a static gain at dt" if not lag.resolved else f"T_tau {lag.T_tau:.4g} s"
            text = (
                f"k_tau {lag.k_tau:.5g} lbf (the small-signal fit at a {lag.step:g} throttle "
                f"step: {small}, dt {lag.dt:.4g} s)"
            )
        elif self.static_gain:
            text = (
                f"k_tau {lag.k_tau:.5g} lbf, static gain — lag not resolved at dt "
                f"({lag.dt:.4g} s; fit {lag.fit_percent:.1f} % at a {lag.step:g} step)"
            )
        else:
            text = (
                f"k_tau {lag.k_tau:.5g} lbf, T_tau {lag.T_tau:.4g} s (first-order fit "
                f"{lag.fit_percent:.1f} % at a {lag.step:g} throttle step)"
            )
        if self.spool is not None:
            s = self.spool
            text += (
                f"; spool rate limits +{s.rate_up:.4g} / −{s.rate_down:.4g} lbf/s, "
                f"ramp within one frame below a {s.within_frame_step:.3g} step"
            )
        if self.equivalent is not None:
            text += f"; {self.equivalent.describe()}"
        return text

    def rise_time(self, step: float) -> float:
        """10–90 % rise time of the thrust after a throttle ``step``, airframe frozen [s], as
        JSBSim's engine produces it according to this model.

        Propeller speed: from the realised model. Turbine (with spool facts): the larger of
        the small-signal lag's ``ln 9 · T_τ`` and the ramp's ``0.8 k_τ |a| / R``, R the rate
        limit in the step's direction (the ramp dominates above :attr:`SpoolFacts.
        within_frame_step`). First-order lag: ``ln 9 · T_τ``.
        """
        lag = self.lag
        if self.propeller is not None:
            t = np.arange(0.0, MAX_DURATION, lag.dt)
            y = self.propeller.step_thrust(t, step)
            return float(_rise_time(t, y))
        small = math.log(9.0) * lag.T_tau
        if self.spool is not None:
            R = self.spool.rate_up if step * lag.k_tau > 0 else self.spool.rate_down
            if math.isfinite(R) and R > 0:
                return max(small, 0.8 * abs(lag.k_tau * step) / R)
        return small

    @property
    def model_fit_percent(self) -> float:
        """Normalised fit [%] of the realised model to the recorded throttle step of ``lag``
        (airframe frozen): the first-order fit's for a lag, the propeller-speed model's own
        prediction for that model."""
        if self.propeller is None:
            return self.lag.fit_percent
        y = self.lag.thrust
        pred = self.propeller.step_thrust(self.lag.time, self.lag.step)
        spread = np.linalg.norm(y - y.mean())
        return float(100.0 * (1.0 - np.linalg.norm(pred - y) / spread)) if spread else math.nan

    def to_dict(self) -> dict:
        """JSON-ready; the keys of :meth:`EngineFit.to_dict` plus the model's own."""
        d = self.lag.to_dict()
        e = self.equivalent
        d["model_fit_percent"] = self.model_fit_percent
        d["rise_time_10_90"] = self.rise_time(self.lag.step)
        d.update(
            {
                "model": self.model,
                "reason": self.reason,
                "states": list(self.states),
                "static_gain": self.static_gain,
                "description": self.describe(),
                "propeller": None if self.propeller is None else self.propeller.to_dict(),
                "spool": None if self.spool is None else self.spool.to_dict(),
                # the propeller's pitch in words ("fixed pitch", or a constant-speed
                # propeller on its stop at the trim, modelled as fixed pitch)
                "propeller_pitch": None if self.propeller is None else self.propeller.pitch,
                # a turbine's throttle step: the lag of that step, and how well a
                # first-order lag fits the spool ramp (null where not applicable)
                "equivalent_lag_s": None if e is None else e.T_model,
                "first_order_fit_percent": None if e is None else e.first_order_fit_percent,
                "equivalent_lag": None if e is None else e.to_dict(),
            }
        )
        if self.static_gain:
            d["T_tau_display"] = "static gain — lag not resolved at dt"
        return d


def _rise_time(t: np.ndarray, y: np.ndarray) -> float:
    """10–90 % rise time of a step response ``y(t)`` towards its last value [s]."""
    final = float(y[-1])
    if final == 0:
        return math.nan
    r = np.asarray(y) / final
    return float(t[np.argmax(r >= 0.9)] - t[np.argmax(r >= 0.1)])


def _upper(z) -> list[complex]:
    z = [complex(v) for v in z]
    return sorted([v for v in z if v.imag >= 0], key=lambda v: v.real)


def _fmt_root(z: complex) -> str:
    return f"{z.real:.4g} ± {abs(z.imag):.4g}j" if z.imag else f"{z.real:.4g}"


def identify_engine_model(
    session: Session,
    op: OperatingPoint,
    *,
    step: float,
    spool: bool = True,
    curve: bool = True,
    in_place: bool = False,
) -> EngineModel:
    """Choose and identify the engine model of ``op`` (see :class:`EngineModel`).

    * piston or electric engines with fixed-pitch propellers, or constant-speed ones whose
      blade sits at the trim on the pitch stop the governor holds it on: the propeller-speed
      model (fixed pitch);
    * constant-speed propellers whose governor acts at the trim, turboprops: refused
      (:class:`~.frozen.EngineModelError`, with the blade angle and speeds measured there);
    * turbines: the small-signal lag plus (``spool``) the spool rate limits and T_τ(a);
    * anything else (rockets, mixed): the first-order lag.

    Parameters
    ----------
    step : float
        Throttle step of the first-order fit [normalised].
    spool, curve : bool
        For turbines: measure the spool rate limits, and the T_τ(a) curve too.
    in_place : bool
        Passed to :func:`identify_engine` (the other identifications use scratch sessions).
    """
    kinds = {e.kind for e in session.engines}
    if any(e.propeller for e in session.engines):
        # refused before any flight: judged at the trim (a governor on its stop or not)
        if in_place:
            ensure_at_trim(session, op)
            check_propeller_model(session, at_trim=True)
        else:
            check_propeller_model(scratch_session(session, op), at_trim=True)
        lag = identify_engine(session, op, step=step, in_place=in_place)
        prop = identify_propeller_speed(session, op)
        pitch = f"{prop.pitch}; " if prop.governors else "fixed-pitch propeller: "
        return EngineModel(
            MODEL_PROPELLER,
            lag,
            propeller=prop,
            reason=f"{pitch}thrust follows propeller speed, "
            "which has its own torque-balance dynamics",
        )
    lag = identify_engine(session, op, step=step, in_place=in_place)
    if kinds == {"turbine"}:
        facts = (
            identify_spool(session, op, lag, steps=SPOOL_STEPS if curve else (), in_place=in_place)
            if spool
            else None
        )
        return EngineModel(
            MODEL_SPOOL,
            lag,
            spool=facts,
            reason="turbine: N2 seeks its target at a fixed rate; the small-"
            "signal tangent is the fastest lag",
        )
    return EngineModel(MODEL_LAG, lag, reason=f"{'+'.join(sorted(kinds))}: first-order lag")


def augmented_propeller_model(
    op: OperatingPoint, airframe, fit: PropellerSpeedFit, *, height: bool = True
):
    """The augmented model with the propeller-speed engine (states ``u, w, q, theta, h,
    rpm[, map]``; inputs ``eta, epsilon``; outputs ``u, w, alpha, q, theta, h, gamma, tau``
    and the engine states).

    A 6-DoF ``airframe`` (:func:`linval.nonlinear.lateral.linearize_axis` with ``axis="both"``:
    states ``v, p, r, phi[, psi]`` too, inputs ``xi, zeta`` too) gets the engine's lateral rows
    as well (:attr:`PropellerSpeedFit.K6`: the torque reaction through the engine power and
    the thrust's arms), so that a throttle input rolls and yaws the aeroplane and the
    airframe's cross terms (the propeller's gyroscopic moment, P-factor) bring that back into
    the longitudinal states; the lateral states stay in the model, not in its outputs.

    The airframe derivatives of :func:`linval.nonlinear.linearize.linearize` are taken with
    the engine state held (``run_ic`` keeps rpm and manifold pressure), which is what this
    model needs: the speed dependence of thrust at fixed Ω is in the airframe's ``x_u``, the
    rest comes through Ω. ``height=False`` drops the engine's density dependence (the E
    column of h), so that height stays Cook's pure integrator (``linearize --book``).
    """
    from linval.linear.augment import add_engine_states, add_gamma, add_height, add_output
    from linval.linear.model import LinearModel

    m = add_height(airframe)
    E = fit.E if height else np.column_stack([fit.E[:, :3], np.zeros(len(fit.states))])
    if "p" in airframe.states and fit.K_lat is not None:  # 6-DoF: the torque rolls and yaws
        rows = tuple(sorted(_ROW6, key=_ROW6.get))
        direct = np.zeros(6)
        direct[[_ROW6["v"], _ROW6["p"], _ROW6["r"]]] = fit.b_lat
        m = add_engine_states(
            m,
            fit.states,
            fit.A,
            fit.b,
            E,
            fit.K6,
            fit.c_tau,
            units=fit.units,
            kind=MODEL_PROPELLER,
            K_rows=rows,
            direct=direct,
        )
    else:
        m = add_engine_states(
            m, fit.states, fit.A, fit.b, E, fit.K, fit.c_tau, units=fit.units, kind=MODEL_PROPELLER
        )
    # the propeller's thrust at fixed rpm changes with q too (it sees u + q z_p); u, w and h
    # terms are added with the rest of JSBSim's coupling (linval.validation.validator)
    C = m.C
    C[m.output_index("tau"), m.state_index("q")] += fit.thrust_uwqh[2]
    m = m.with_matrices(C=C)
    alpha = np.zeros(len(m.states))
    alpha[m.state_index("u")] = -op.We / op.V0**2
    alpha[m.state_index("w")] = op.Ue / op.V0**2
    m = add_output(m, "alpha", alpha, unit="rad")
    m = add_gamma(m)
    order = ["u", "w", "alpha", "q", "theta", "h", "gamma", "tau", *fit.states]
    rows = [m.output_index(o) for o in order]
    return LinearModel.from_matrices(
        m.A,
        m.B,
        m.C[rows],
        m.D[rows],
        states=m.states,
        inputs=m.inputs,
        outputs=order,
        units=m.units,
        name=f"{op.label} (JSBSim, augmented, propeller speed)"
        if "p" not in m.states
        else f"{op.label} (JSBSim, 6-DoF augmented, propeller speed; the propeller's "
        "torque couples the axes)",
        condition={**m.condition, "engine": fit, "axes_coupled": "p" in m.states},
    )
