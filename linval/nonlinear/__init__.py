"""The JSBSim side of linval: session, trim, linearisation, engine lag, flying manoeuvres.

Only :mod:`linval.nonlinear.session` imports :mod:`jsbsim`. The pipeline::

    from linval.nonlinear.session import Session
    from linval.nonlinear.trim import FlightCondition, trim
    from linval.nonlinear.fly import fly

    s = Session("A4")
    op = trim(s, FlightCondition("A4", 15000, mach=0.7))
    response = fly(s, op, manoeuvre)          # perturbations from the trim
    drift = fly(s, op, manoeuvre, baseline=True)

The classes are re-exported here; the functions ``trim`` and ``fly`` are not (each would
shadow its module, :mod:`linval.nonlinear.trim` and :mod:`linval.nonlinear.fly`): import them
from there.
"""

from linval.condition import FlightCondition, OperatingPoint
from linval.nonlinear.catalogue import AircraftInfo, list_aircraft
from linval.nonlinear.fly import CHANNELS
from linval.nonlinear.session import DEFAULT_DT, Session
from linval.nonlinear.trim import reset_to_trim, restore_trim

__all__ = [
    "CHANNELS",
    "DEFAULT_DT",
    "AircraftInfo",
    "FlightCondition",
    "OperatingPoint",
    "Session",
    "list_aircraft",
    "reset_to_trim",
    "restore_trim",
]
