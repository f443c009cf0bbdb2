"""linval: how far does a linear small-perturbation aircraft model hold against JSBSim?

The package has two halves that meet in :mod:`linval.compare`:

* :mod:`linval.linear` — the textbook side (Cook, *Flight Dynamics Principles* §5.7): build,
  augment and solve linear state-space models. Never imports JSBSim.
* :mod:`linval.nonlinear` — the JSBSim side: trim, linearise, identify the engine lag, fly.
"""

from linval.errors import (
    AircraftError,
    ConditionError,
    ConfigError,
    EnvelopeError,
    LinvalError,
    ModelError,
    PropertyError,
    TrimError,
)
from linval.response import Response

__version__ = "0.2.0"

__all__ = [
    "AircraftError",
    "ConditionError",
    "ConfigError",
    "EnvelopeError",
    "LinvalError",
    "ModelError",
    "PropertyError",
    "Response",
    "TrimError",
    "__version__",
]
