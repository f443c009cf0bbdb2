"""Make the frequency-domain figures of docs/validation.md (A4, elevator sweeps, 4 amplitudes).

    .venv/bin/python docs/frequency_figures.py          # writes docs/img/frequency_*.png

Prints the cost J and the validity band per output and amplitude, the numbers the page quotes
(reproduced by ``test_large_amplitude_raises_j_and_shrinks_the_band`` in
``tests/jsbsim/validation/test_frequency.py``).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

#: The case of the figure: condition, band [rad/s], amplitudes [deg], outputs.
AIRCRAFT, ALTITUDE_FT, MACH = "A4", 15000.0, 0.7
BAND = (0.3, 10.0)
AMPLITUDES_DEG = (0.2, 0.5, 1.0, 2.0)
OUTPUTS = ("q", "theta", "alpha", "az")


def main(out_dir: str | Path | None = None) -> int:
    from linval.condition import FlightCondition
    from linval.report.figures.bode import amplitude_bode_figure, amplitude_cost_figure
    from linval.validation.frequency import amplitude_study
    from linval.validation.validator import Validator

    out = Path(out_dir or Path(__file__).resolve().parent / "img")
    out.mkdir(parents=True, exist_ok=True)
    study = amplitude_study(
        Validator(),
        FlightCondition(AIRCRAFT, ALTITUDE_FT, mach=MACH),
        "elevator",
        [math.radians(a) for a in AMPLITUDES_DEG],
        band=BAND,
        outputs=OUTPUTS,
    )
    amplitude_cost_figure(study.results, out / "frequency_amplitude.png")
    amplitude_bode_figure(study.results, out / "frequency_amplitude_bode.png")
    print("output  " + "  ".join(f"{a:>22g} deg" for a in AMPLITUDES_DEG))
    for o in OUTPUTS:
        cells = []
        for J, b in zip(study.costs(o), study.bands(o), strict=True):
            band = "none" if b is None else f"{b[0]:.2f}-{b[1]:.2f}"
            cells.append(f"J {J:6.2f} band {band:>11}")
        print(f"{o:<7} " + "  ".join(cells))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else None))
