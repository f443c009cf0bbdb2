"""``validate --decompose`` against one plain ``validate`` (issue 12: at most 4.2x).

    .venv/bin/python benchmarks/decompose.py                 # A4, c172p elevator doublets
    .venv/bin/python benchmarks/decompose.py --quick         # smoke run (CI)

Both rows start from a fresh :class:`~linval.validation.validator.Validator` with the aircraft's
flight session already loaded (untimed), as a campaign worker has it: each timed run pays the trim,
linearisation and engine fit, the unforced baseline and the forced flight; the decomposition
also pays four more flights at dt and, at dt/2, a session, a trim, a baseline and a flight.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _bench import interleaved, print_machine, table, write_json
from fly import CONDITIONS


def bench_aircraft(aircraft: str, repeats: int, duration: float) -> dict:
    from linval.condition import FlightCondition
    from linval.validation.validator import Validator, manoeuvre_from_spec

    cond = FlightCondition(aircraft, **CONDITIONS[aircraft])
    man = manoeuvre_from_spec(
        {"input": "eta", "shape": "doublet", "amplitude": math.radians(0.1)}, duration
    )
    box: dict = {}

    def fresh():
        box["v"] = Validator()
        box["v"].session(aircraft)

    res = interleaved(
        {
            "validate": (fresh, lambda: box["v"].validate(cond, man)),
            "validate --decompose": (fresh, lambda: box["v"].validate(cond, man, decompose=True)),
        },
        repeats,
    )
    ratio = res["validate --decompose"]["wall_min"] / res["validate"]["wall_min"]
    print(f"\n{aircraft} {CONDITIONS[aircraft]}: elevator doublet 0.1 deg, {duration:g} s")
    print(
        table(
            [
                ("validate", res["validate"], None),
                ("validate --decompose", res["validate --decompose"], ratio),
            ],
            ratio_label="x validate",
        )
    )
    print(f"decompose / validate (wall minima): {ratio:.2f}x (target <= 4.2x)")
    return {"aircraft": aircraft, "times": res, "ratio": ratio}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--aircraft", nargs="+", default=["A4", "c172p"])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--quick", action="store_true", help="one repeat, 5 s, the A4 (smoke run)")
    ap.add_argument("--json", help="write the results here")
    args = ap.parse_args(argv)
    if args.quick:
        args.aircraft, args.repeats, args.duration = ["A4"], 1, 5.0
    print_machine()
    out = [bench_aircraft(a, args.repeats, args.duration) for a in args.aircraft]
    write_json(args.json, {"decompose": out})
    return 0


if __name__ == "__main__":
    sys.exit(main())
