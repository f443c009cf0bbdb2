"""Adaptive sweeps against the dense grid-and-bisect (issue 19: same limits within 2 % in at
most 16 flights for the A4's elevator doublet sweep).

    .venv/bin/python benchmarks/sweep.py                  # A4 elevator doublet and throttle step
    .venv/bin/python benchmarks/sweep.py --quick          # smoke run (CI): a short A4 doublet

Both modes run in one process from fresh validators (trim, linearisation and engine fit
included), side by side; the table gives the JSBSim flights each flew (baselines included),
the wall time, and every judged limit of both with their ratio.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _bench import print_machine, write_json


def bench(aircraft: str, cond: dict, inp: str, shape: str, duration: float | None) -> dict:
    from linval.condition import FlightCondition
    from linval.validation.sweep import default_amplitudes
    from linval.validation.validator import Validator

    c = FlightCondition(aircraft, **cond)
    amps = default_amplitudes(inp)
    out = {}
    for mode in ("dense", "adaptive"):
        v = Validator()
        t = time.perf_counter()
        res = v.sweep(c, inp, shape, amps, dense=mode == "dense", duration=duration)
        out[mode] = {
            "wall": time.perf_counter() - t,
            "flights": res.meta["flights"],
            "limits": {ch: res.limits[ch].to_dict() for ch in res.channels},
        }
    d, a = out["dense"], out["adaptive"]
    k = 180 / math.pi if inp == "eta" else 1.0
    unit = "deg" if inp == "eta" else ""
    print(f"\n{aircraft} {cond} {inp} {shape}")
    print(f"{'mode':<10} {'flights':>8} {'wall [s]':>9}")
    for mode in ("dense", "adaptive"):
        print(f"{mode:<10} {out[mode]['flights']:>8} {out[mode]['wall']:>9.2f}")
    print(
        f"flights: {a['flights']} against {d['flights']} "
        f"({d['flights'] / a['flights']:.2f}x fewer); wall {d['wall'] / a['wall']:.2f}x"
    )
    worst = 0.0
    print(f"{'limit':<14} {'dense':>10} {'adaptive':>10} {'ratio':>7}")
    for ch, lim in d["limits"].items():
        for side in ("positive", "negative"):
            x, y = lim[side], a["limits"][ch][side]
            if x is None or lim[f"bound_{side}"] == "none":
                continue
            r = y / x if y else math.nan
            worst = max(worst, abs(r - 1))
            print(
                f"{ch + (' +' if side == 'positive' else ' -'):<14} {x * k:>9.4g}{unit} "
                f"{y * k:>9.4g}{unit} {r:>7.4f}"
            )
    print(f"largest limit difference: {100 * worst:.2f} % (target <= 2 %)")
    return {"aircraft": aircraft, "input": inp, **out, "worst_rel": worst}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="a 5 s A4 doublet sweep only")
    ap.add_argument("--json", help="write the results here")
    args = ap.parse_args(argv)
    print_machine()
    a4 = {"altitude_ft": 15000, "mach": 0.7}
    if args.quick:
        rows = [bench("A4", a4, "eta", "doublet", 5.0)]
    else:
        rows = [bench("A4", a4, "eta", "doublet", None), bench("A4", a4, "epsilon", "step", None)]
    write_json(args.json, {"sweep": rows})
    return 0


if __name__ == "__main__":
    sys.exit(main())
