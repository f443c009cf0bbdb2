"""Generate a JSBSim aircraft whose aerodynamics *are* a table of linear derivatives.

* :mod:`.table` — the table's format: its keys, constants and defaults, and the helpers that
  read its values;
* :mod:`.spec` — the derivative table read and checked (:func:`load_spec` →
  :class:`AircraftSpec`): its derivatives, mass, engine and the trim they balance;
  :mod:`.lateral` reads its lateral derivatives;
* :mod:`.writer` — the aircraft's XML written from it (:func:`aircraft_xml`,
  :func:`write_aircraft`).

The package writes XML only; it never imports :mod:`jsbsim`. ``linval jsbsim-model TABLE --out
DIR`` is the command; docs/generate.md the method.
"""

from linval.generate.spec import AircraftSpec, EngineSpec, GeneratedAircraft, load_spec
from linval.generate.writer import aircraft_xml, write_aircraft

__all__ = [
    "AircraftSpec",
    "EngineSpec",
    "GeneratedAircraft",
    "aircraft_xml",
    "load_spec",
    "write_aircraft",
]
