"""The JSBSim side of linval: session, trim, linearisation, the engine, flying manoeuvres.

Only :mod:`linval.nonlinear.session` imports :mod:`jsbsim` (the abort probe,
:mod:`linval.nonlinear.probe`, runs its own in a child process). The modules, bottom to top:

* :mod:`.catalogue` — the aircraft search path and the facts read from a model's XML, found
  without importing jsbsim;
* :mod:`.session` — :class:`Session`, one loaded aircraft, and its guarded property access;
* :mod:`.trim` — trim a :class:`~linval.condition.FlightCondition`, and restore the trim;
* :mod:`.linearize`, :mod:`.lateral` — the airframe's linear model from JSBSim's accelerations;
* :mod:`.engine` — the engine model at a trim (lag, propeller speed, spool);
* :mod:`.surfaces`, :mod:`.envelope` — the control surfaces' maps and travel at a trim, and
  the limits a flight must stay within;
* :mod:`.fly` — a manoeuvre flown from the trim, recorded as perturbations.

The pipeline::

    from linval.condition import FlightCondition
    from linval.nonlinear.session import Session
    from linval.nonlinear.trim import trim
    from linval.nonlinear.fly import fly

    s = Session("A4")
    op = trim(s, FlightCondition("A4", 15000, mach=0.7))
    response = fly(s, op, manoeuvre)          # perturbations from the trim
    drift = fly(s, op, manoeuvre, baseline=True)

The classes are re-exported here; the functions ``trim`` and ``fly`` are not (each would
shadow its module, :mod:`linval.nonlinear.trim` and :mod:`linval.nonlinear.fly`): import them
from there.
"""

from linval._lazy import lazy_names

_WHERE = {
    "CHANNELS": "linval.nonlinear.fly",
    "DEFAULT_DT": "linval.nonlinear.session",
    "AircraftInfo": "linval.nonlinear.catalogue",
    "FlightCondition": "linval.condition",
    "OperatingPoint": "linval.condition",
    "Session": "linval.nonlinear.session",
    "list_aircraft": "linval.nonlinear.catalogue",
    "reset_to_trim": "linval.nonlinear.trim",
    "restore_trim": "linval.nonlinear.trim",
}

__all__ = sorted(_WHERE)

# on first use: linval.nonlinear.catalogue (the search path, which campaign files and reports
# use) must not load jsbsim by importing its package
__getattr__, __dir__ = lazy_names(__name__, _WHERE)
