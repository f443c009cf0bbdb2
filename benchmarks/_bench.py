"""Shared helpers of the benchmark scripts: timing, machine description, the result table.

Timings are CPU time (``time.process_time``) and wall time, repeated with the measured
variants *interleaved* (a, b, c, a, b, c, ...) so that a burst of load from other work on a
shared machine hits all of them alike; the table shows the minimum (the least disturbed run)
and the median, and ratios are taken between minima.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable
from pathlib import Path

# One BLAS thread, as in the campaign workers: an OpenBLAS pool spins for a while after each
# call (the linear simulation, the metrics) and that CPU time would land on whatever is timed
# next. Must be set before numpy is first imported: import this module first.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")


def machine() -> dict[str, str]:
    """nproc, CPU model, Python and jsbsim versions, load average (the machine is shared)."""
    cpu = "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import platform

    import jsbsim

    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    return {
        "nproc": str(os.cpu_count()),
        "cpu": cpu,
        "python": platform.python_version(),
        "jsbsim": jsbsim.__version__,
        "load average": " ".join(f"{x:.2f}" for x in load),
    }


def print_machine() -> None:
    m = machine()
    print("machine: " + ", ".join(f"{k} {v}" for k, v in m.items()))


def interleaved(
    variants: dict[str, Callable[[], object] | tuple], repeats: int
) -> dict[str, dict[str, float]]:
    """Time each variant ``repeats`` times, interleaved; CPU and wall [s], min and median.

    A variant is a callable, or ``(setup, callable)`` with an untimed setup run before each.
    """
    cpu: dict[str, list[float]] = {k: [] for k in variants}
    wall: dict[str, list[float]] = {k: [] for k in variants}
    for _ in range(repeats):
        for name, fn in variants.items():
            if isinstance(fn, tuple):
                setup, fn = fn
                setup()
            w0, c0 = time.perf_counter(), time.process_time()
            fn()
            c1, w1 = time.process_time(), time.perf_counter()
            cpu[name].append(c1 - c0)
            wall[name].append(w1 - w0)
    import statistics  # here: campaign workers re-run a benchmark's imports

    return {
        k: {
            "cpu_min": min(cpu[k]),
            "cpu_median": statistics.median(cpu[k]),
            "wall_min": min(wall[k]),
            "wall_median": statistics.median(wall[k]),
        }
        for k in variants
    }


def table(
    rows: list[tuple[str, dict[str, float], float | None]],
    *,
    unit: str = "ms",
    scale: float = 1e3,
    ratio_label: str = "ratio",
) -> str:
    """Text table: what | CPU min | CPU median | wall min | ratio (to the floor)."""
    head = f"{'what':<48} {'CPU min':>9} {'CPU med':>9} {'wall min':>9} {ratio_label:>8}"
    lines = [head, "-" * len(head)]
    for what, t, ratio in rows:
        r = "" if ratio is None else f"{ratio:7.2f}x"
        lines.append(
            f"{what:<48} {t['cpu_min'] * scale:9.2f} {t['cpu_median'] * scale:9.2f} "
            f"{t['wall_min'] * scale:9.2f} {r:>8}"
        )
    lines.append(f"(times in {unit})")
    return "\n".join(lines)


def write_json(path: str | None, data: dict) -> None:
    """Write ``data`` (plus the machine) as JSON when ``path`` is given."""
    if path:
        Path(path).write_text(json.dumps({"machine": machine(), **data}, indent=2))


def aircraft_main(
    argv,
    doc: str,
    bench: Callable,
    *,
    name: str,
    choices,
    duration: float,
    repeats: int,
    quick_duration: float,
    default=("A4",),
) -> int:
    """The command line the per-aircraft flight benchmarks share: ``--aircraft``,
    ``--duration``, ``--repeats``, ``--quick`` (``quick_duration``, 2 repeats) and ``--json``;
    ``bench(aircraft, duration, repeats)`` returns one run's figures."""
    import argparse

    ap = argparse.ArgumentParser(description=doc.split("\n")[0])
    ap.add_argument("--aircraft", nargs="+", default=list(default), choices=sorted(choices))
    ap.add_argument("--duration", type=float, default=duration, help="flight length [s]")
    ap.add_argument("--repeats", type=int, default=repeats)
    ap.add_argument(
        "--quick", action="store_true", help=f"{quick_duration:g} s, 2 repeats (smoke run)"
    )
    ap.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    args = ap.parse_args(argv)
    if args.quick:
        args.duration, args.repeats = quick_duration, 2
    print_machine()
    out = [bench(a, args.duration, args.repeats) for a in args.aircraft]
    write_json(args.json, {"benchmark": name, "runs": out})
    return 0
