"""The engine as JSBSim models it at a trim: what the linear model's engine states are.

One module a model, all flying the frozen airframe (:mod:`.frozen`: the engine alone, the
airframe's state held, so thrust responds to the throttle and nothing else):

* :mod:`.lag` — Cook's first-order thrust lag τ, identified from a throttle step
  (:func:`identify_engine`, :func:`engine_sweep`);
* :mod:`.propeller` — a piston or turboprop propeller's speed state and its coupling
  (:func:`identify_propeller_speed`), and a constant-speed propeller's governor at the trim
  (:func:`governor_state`: on its pitch stop, a fixed pitch);
* :mod:`.spool` — a turbine's spool: rate limits and the steady curve (:func:`identify_spool`),
  and the equal-area lag of one throttle step (:func:`equivalent_lag`, :func:`area_lag`);
* :mod:`.model` — which of them the linear model gets (:func:`identify_engine_model`) and the
  augmented model with the propeller's states (:func:`augmented_propeller_model`).

A new engine model is a module here plus a branch in :func:`identify_engine_model`.
"""

from linval.nonlinear.engine.frozen import (
    MAX_DURATION,
    MIN_DURATION,
    PRE_FRAMES,
    RESTORE_RTOL,
    SETTLE_RTOL,
    SETTLE_WINDOW,
    TAIL_FACTOR,
    EngineModelError,
)
from linval.nonlinear.engine.lag import (
    ADEQUATE_FIT_PERCENT,
    DEFAULT_STEP,
    MODEL_LAG,
    SWEEP_STEPS,
    EngineFit,
    engine_sweep,
    fit_first_order,
    identify_engine,
)
from linval.nonlinear.engine.model import (
    EngineModel,
    augmented_propeller_model,
    identify_engine_model,
    torque_couples_axes,
)
from linval.nonlinear.engine.propeller import (
    GOVERNOR_MIN_RPM,
    MODEL_PROPELLER,
    PROP_ID_DURATION,
    PROP_ID_HEIGHT_FT,
    PROP_ID_MAX_RESIDUAL,
    PROP_ID_Q,
    PROP_ID_SPEED_REL,
    PROP_ID_THROTTLE,
    GovernorState,
    PropellerInfo,
    PropellerSpeedFit,
    check_propeller_model,
    governor_state,
    identify_propeller_speed,
    propeller_info,
)
from linval.nonlinear.engine.spool import (
    MODEL_SPOOL,
    SPOOL_RATE_DURATION,
    SPOOL_RATE_STEP,
    SPOOL_STEPS,
    EquivalentLag,
    SpoolFacts,
    area_lag,
    equivalent_lag,
    identify_spool,
)

__all__ = [
    "ADEQUATE_FIT_PERCENT",
    "DEFAULT_STEP",
    "GOVERNOR_MIN_RPM",
    "MAX_DURATION",
    "MIN_DURATION",
    "MODEL_LAG",
    "MODEL_PROPELLER",
    "MODEL_SPOOL",
    "PRE_FRAMES",
    "PROP_ID_DURATION",
    "PROP_ID_HEIGHT_FT",
    "PROP_ID_MAX_RESIDUAL",
    "PROP_ID_Q",
    "PROP_ID_SPEED_REL",
    "PROP_ID_THROTTLE",
    "RESTORE_RTOL",
    "SETTLE_RTOL",
    "SETTLE_WINDOW",
    "SPOOL_RATE_DURATION",
    "SPOOL_RATE_STEP",
    "SPOOL_STEPS",
    "SWEEP_STEPS",
    "TAIL_FACTOR",
    "EngineFit",
    "EngineModel",
    "EngineModelError",
    "EquivalentLag",
    "GovernorState",
    "PropellerInfo",
    "PropellerSpeedFit",
    "SpoolFacts",
    "area_lag",
    "augmented_propeller_model",
    "check_propeller_model",
    "engine_sweep",
    "equivalent_lag",
    "fit_first_order",
    "governor_state",
    "identify_engine",
    "identify_engine_model",
    "identify_propeller_speed",
    "identify_spool",
    "propeller_info",
    "torque_couples_axes",
]
