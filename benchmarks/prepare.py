"""Trim + linearise + engine fit per condition against ``jsbsim.FGLinearization`` alone (issue 8).

    .venv/bin/python benchmarks/prepare.py                    # A4, B747, c172p
    .venv/bin/python benchmarks/prepare.py --aircraft 737 --repeats 9
    .venv/bin/python benchmarks/prepare.py --quick            # smoke run (CI)

Per aircraft, interleaved in one process, sessions loaded beforehand (untimed):

* ``Validator.prepare``: what a campaign pays once per condition — a fresh analysis instance
  (a clone of the worker's loaded flight session: a model load), trim, the central-difference
  linearisation in Cook's states, the engine-lag fit, measured thrust derivatives, the
  atmosphere coupling, the augmented model and its modes;
* ``linval linearize`` path: trim + ``linearize`` + ``identify_engine`` as the command does
  (in place, its default 1 % engine step);
* ``FGLinearization alone``: ``Session.fg_linearization()`` on an aircraft already trimmed at
  the same condition — the floor to beat, *without* its own trim.

The ratio column is FGLinearization's time over the row's (a speed-up; target >= 5x).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _bench import interleaved, print_machine, table, write_json
from fly import CONDITIONS


def bench_aircraft(aircraft: str, repeats: int) -> dict:
    from linval.condition import FlightCondition
    from linval.nonlinear.engine.lag import identify_engine
    from linval.nonlinear.linearize import linearize
    from linval.nonlinear.session import Session
    from linval.nonlinear.trim import trim
    from linval.validation.validator import Validator

    cond = FlightCondition(aircraft, **CONDITIONS[aircraft])
    box: dict = {}

    def new_validator():
        box["v"] = Validator()
        box["v"].session(aircraft)  # the flight session: loaded once per worker

    def new_session():
        box["s"] = Session(aircraft)

    def trimmed_session():
        box["f"] = Session(aircraft)
        trim(box["f"], cond)

    def linearize_path():
        s = box["s"]
        op = trim(s, cond)
        linearize(s, op, in_place=True)
        identify_engine(s, op, step=0.01, in_place=True)

    res = interleaved(
        {
            "prepare": (new_validator, lambda: box["v"].prepare(cond)),
            "linearize": (new_session, linearize_path),
            "fgl": (trimmed_session, lambda: box["f"].fg_linearization()),
        },
        repeats,
    )
    fgl = res["fgl"]["cpu_min"]
    labels = {
        "prepare": "Validator.prepare (trim+lin+engine+coupling)",
        "linearize": "linval linearize path (trim+lin+engine)",
        "fgl": "FGLinearization alone (trimmed beforehand)",
    }
    rows = [(labels[k], t, fgl / t["cpu_min"]) for k, t in res.items()]
    print(f"\n{cond.label}: {repeats} interleaved repeats")
    print(table(rows, ratio_label="speed-up"))
    return {
        "aircraft": aircraft,
        "condition": cond.label,
        "results": res,
        "speedup": {k: fgl / t["cpu_min"] for k, t in res.items()},
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument(
        "--aircraft", nargs="+", default=["A4", "B747", "c172p"], choices=sorted(CONDITIONS)
    )
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--quick", action="store_true", help="A4 only, 1 repeat (smoke run)")
    ap.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    args = ap.parse_args(argv)
    if args.quick:
        args.aircraft, args.repeats = ["A4"], 1
    print_machine()
    out = [bench_aircraft(a, args.repeats) for a in args.aircraft]
    write_json(args.json, {"benchmark": "prepare", "runs": out})
    return 0


if __name__ == "__main__":
    sys.exit(main())
