"""Make the figures of docs/validation.md's "Each diagnosis, by its evidence".

    .venv/bin/python docs/diagnosis_figures.py          # writes docs/figures/diagnosis-*.png

One case a cause, each on an aircraft that shows it; prints the numbers the page quotes
(reproduced by ``tests/jsbsim/validation/test_diagnosis.py``).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

#: cause: (aircraft, altitude [ft], Mach, manoeuvre, dt [s] or None, channel, model file edit)
CASES = {
    "model": ("A4", 15000.0, 0.7, ("elevator", "doublet", math.radians(0.1)), None, "q", True),
    "breakpoint": ("F80C", 20000.0, 0.6, ("throttle", "step", 0.005), None, "w", False),
    "integration": ("J3Cub", 3000.0, 0.1, ("elevator", "doublet", math.radians(0.1)), 1 / 60,
                    "q", False),
    "unstable": ("Concorde", 30000.0, 0.9, ("elevator", "doublet", math.radians(0.1)), None,
                 "q", False),
}  # fmt: skip


def main(out_dir: str | Path | None = None) -> int:
    from linval.condition import FlightCondition
    from linval.report.figures.diagnosis import evidence_figure
    from linval.validation.validator import Validator, manoeuvre_from_spec

    out = Path(out_dir or Path(__file__).resolve().parent / "figures")
    out.mkdir(parents=True, exist_ok=True)
    for cause, (ac, alt, mach, (inp, shape, amp), dt, ch, wrong) in CASES.items():
        v = Validator(dt=dt)
        cond = FlightCondition(ac, alt, mach=mach)
        model = None
        if wrong:  # the A4's own model with m_w 30 % too large
            from linval.linear.modelfile import save_model

            m = v.prepare(cond).model
            A = m.A
            A[m.state_index("q"), m.state_index("w")] *= 1.3
            model = str(save_model(m.with_matrices(A=A), out / "a4_mw.toml"))
        man = manoeuvre_from_spec({"input": inp, "shape": shape, "amplitude": amp})
        r = v.validate(cond, man, model=model, decompose=True)
        c = r.decomposition.channel(ch)
        evidence_figure(r, ch, out / f"diagnosis-{cause}.png")
        print(f"{cause}: {ac} {ch}: {c.diagnosis} — {c.evidence}")
        if model:
            Path(model).unlink()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else None))
