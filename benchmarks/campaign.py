"""Campaign throughput at 1 and 2 workers, and peak memory as the number of cases grows (issue 8).

    .venv/bin/python benchmarks/campaign.py             # 160 A4 cases x 3; 100, 1000, 10 000 cheap
    .venv/bin/python benchmarks/campaign.py --quick     # smoke run (CI)

Both parts call :func:`linval.campaign.run_campaign` on a campaign file written to a temporary
directory — what ``linval run CAMPAIGN.toml --workers N`` does after parsing its arguments —
in this process, so that the run's own elapsed time is used and not the interpreter start-up.

* Throughput: real validation cases (A4, M0.7, 15000 ft, elevator doublets of distinct
  amplitudes, 20 s flights) at 1 and 2 workers: cases/s and the scaling ratio (target >= 1.8).
  Each worker trims, linearises and flies its own baseline once, so a short campaign
  under-states the steady rate.
* Memory: campaigns of cheap cases (``benchmarks/cheap_runner.py``: no JSBSim, a small stored
  history each) of growing size. Peak RSS is the largest sum over this process and all its
  children (fork server, workers), sampled every 20 ms with psutil (else /proc). It must stay
  flat: records and histories stream to disk.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import shutil
import sys
import tempfile
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _bench import print_machine, write_json

HERE = Path(__file__).resolve().parent


def tree_rss() -> int:
    """RSS [bytes] of this process and all its descendants."""
    # imported here, not at the top: each campaign worker runs this script's top level again
    # (multiprocessing prepares its __main__), and psutil was 12 ms of every worker's start
    try:
        import psutil
    except ImportError:  # pragma: no cover - the /proc fallback
        psutil = None
    if psutil is not None:
        me = psutil.Process()
        total = me.memory_info().rss
        for child in me.children(recursive=True):
            try:
                total += child.memory_info().rss
            except psutil.Error:
                pass
        return total
    pids, todo = set(), [os.getpid()]
    while todo:  # /proc/<pid>/task/<pid>/children lists direct children
        pid = todo.pop()
        pids.add(pid)
        try:
            kids = Path(f"/proc/{pid}/task/{pid}/children").read_text().split()
        except OSError:
            kids = []
        todo += [int(k) for k in kids]
    total = 0
    for pid in pids:
        try:
            for line in Path(f"/proc/{pid}/status").read_text().splitlines():
                if line.startswith("VmRSS:"):
                    total += int(line.split()[1]) * 1024
        except OSError:
            pass
    return total


class PeakRSS:
    """Context manager sampling :func:`tree_rss` in a thread; ``peak`` [bytes]."""

    def __init__(self, every_s: float = 0.02):
        self.every_s, self.peak = every_s, 0
        self._stop = threading.Event()

    def _loop(self):
        while not self._stop.is_set():
            self.peak = max(self.peak, tree_rss())
            self._stop.wait(self.every_s)

    def __enter__(self):
        self._thread = threading.Thread(target=self._loop, daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        self.peak = max(self.peak, tree_rss())


def campaign_toml(name: str, n: int, runner: str | None, duration: float) -> str:
    """A campaign of ``n`` A4 elevator doublets of distinct amplitudes."""
    amps = ", ".join(f'"{0.05 + 0.9 * i / max(n - 1, 1):.6f}deg"' for i in range(n))
    run = f'runner = "{runner}"\n' if runner else ""
    return (
        f'[campaign]\nname = "{name}"\nduration = {duration}\ntolerance = "part60"\n{run}'
        "[conditions.cruise]\naltitude_ft = 15000\nmach = 0.7\n"
        '[manoeuvres.doublet]\ninput = "elevator"\nshape = "doublet"\nstart = 1.0\n'
        "width = 1.0\n"
        f'[[matrix]]\naircraft = ["A4"]\nconditions = ["cruise"]\n'
        f'manoeuvres = ["doublet"]\namplitudes = [{amps}]\n'
    )


def run(
    tmp: Path,
    name: str,
    n: int,
    workers: int,
    runner: str | None = None,
    duration: float = 20.0,
    rss_every_s: float = 0.02,
) -> dict:
    from linval.campaign import load_campaign, run_campaign

    path = tmp / f"{name}.toml"
    path.write_text(campaign_toml(name, n, runner, duration))
    campaign = load_campaign(path)
    # every run into a new directory, as a campaign is first run: --force into the directory
    # of the run before would also delete its results first (clear_s, timed apart)
    out = tmp / f"{name}-w{workers}-{next(_RUNS)}"
    c0 = time.process_time()
    with PeakRSS(rss_every_s) as mem:
        res = run_campaign(
            campaign, out, workers=workers, progress=False, allow_runner=runner is not None
        )
    assert res.ran == n and not res.counts.get("failed"), res.counts
    out_r = {
        "cases": n,
        "workers": workers,
        "elapsed_s": res.elapsed_s,
        "cases_per_s": n / res.elapsed_s,
        "peak_rss_mb": mem.peak / 2**20,
        "parent_cpu_s": time.process_time() - c0,
    }
    from linval.campaign.store import ResultStore

    # where the run's time went beside its cases, from its records: the slowest case over the
    # median one (the first: the condition's preparation, its baseline, first uses) and the
    # run's time outside every case (its start, the hand-overs, the compaction)
    recs = [json.loads(f.read_text()) for f in (out / "cases").glob("*.json")]
    case_s = sorted(r["elapsed_s"] for r in recs)
    out_r["slowest_case_extra_ms"] = (case_s[-1] - case_s[len(case_s) // 2]) * 1e3
    out_r["outside_cases_ms"] = (res.elapsed_s - sum(case_s)) * 1e3
    # a case's wall time over its worker's CPU time (median): the time the worker waited for
    # a core, which on two workers the run's parent (its CPU a case, below) competes for
    waits = sorted(r["elapsed_s"] - r["cpu_s"] for r in recs)
    out_r["case_wait_ms"] = waits[len(waits) // 2] * 1e3
    out_r["parent_cpu_per_case_ms"] = out_r["parent_cpu_s"] / n * 1e3
    t0 = time.perf_counter()
    ResultStore(out).clear()  # what --force does first when run again into this directory
    out_r["clear_s"] = time.perf_counter() - t0
    shutil.rmtree(out, ignore_errors=True)
    return out_r


_RUNS = itertools.count()


def bare_flight_s(duration: float, repeats: int = 5) -> float:
    """The floor a campaign case is measured against: the best of ``repeats`` bare ``run()``
    loops of ``duration`` seconds from the A4 trim of the throughput cases, in this process
    (between the campaign runs, so that nothing else of linval's runs beside it) [s]."""
    from linval.condition import FlightCondition
    from linval.nonlinear.session import Session
    from linval.nonlinear.trim import restore_trim, trim

    s = Session("A4")
    op = trim(s, FlightCondition("A4", 15000, mach=0.7))
    run, n, best = s.fdm.run, round(duration / s.dt), math.inf
    for _ in range(repeats):
        restore_trim(s, op)
        t0 = time.perf_counter()
        for _ in range(n):
            run()
        best = min(best, time.perf_counter() - t0)
    return best


def bare_run_s(duration: float, flights: int) -> float:
    """The same floor flown as a campaign flies it: ``flights`` bare loops back to back (the
    restores between them not counted), per flight [s]. A whole run's time per case carries
    the machine's drift over the run; this floor carries it too, where the best single loop
    (:func:`bare_flight_s`) does not."""
    from linval.condition import FlightCondition
    from linval.nonlinear.session import Session
    from linval.nonlinear.trim import restore_trim, trim

    s = Session("A4")
    op = trim(s, FlightCondition("A4", 15000, mach=0.7))
    run, n, total = s.fdm.run, round(duration / s.dt), 0.0
    for _ in range(flights):
        restore_trim(s, op)
        t0 = time.perf_counter()
        for _ in range(n):
            run()
        total += time.perf_counter() - t0
    return total / flights


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", type=int, default=160, help="real cases for the throughput")
    ap.add_argument(
        "--sizes",
        type=int,
        nargs="+",
        default=[100, 1000, 10000],
        help="cheap-case campaign sizes for the memory curve",
    )
    ap.add_argument("--workers", type=int, default=2, help="workers of the memory runs")
    ap.add_argument(
        "--repeats", type=int, default=3, help="throughput runs per worker count (the best is kept)"
    )
    ap.add_argument("--quick", action="store_true", help="4 real cases; 20, 60 cheap ones")
    ap.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    args = ap.parse_args(argv)
    if args.quick:
        args.cases, args.sizes, args.repeats = 4, [20, 60], 1
    # the workers import the cheap runner from here (the fork server inherits the environment)
    os.environ["PYTHONPATH"] = os.pathsep.join(
        [str(HERE), *filter(None, [os.environ.get("PYTHONPATH")])]
    )
    print_machine()
    out: dict = {"benchmark": "campaign", "throughput": [], "memory": []}
    with tempfile.TemporaryDirectory(prefix="linval-bench-") as d:
        tmp = Path(d)
        run(tmp, "warmup", 2, 2)  # starts the fork server (imports jsbsim, control, ...) once
        print(
            f"\nthroughput: {args.cases} real cases (A4 doublets, 20 s at 1/240 s), best of "
            f"{args.repeats}"
        )
        print(
            f"{'workers':>8} {'elapsed [s]':>12} {'cases/s':>9} {'peak RSS [MB]':>14} "
            f"{'scaling':>8}"
        )
        # 1 and 2 workers interleaved, best of --repeats each. The RSS sampler runs every
        # 0.5 s here: at 20 ms its ~1-3 ms per sample would take 10 % of a core from the
        # workers (the memory runs below sample every 20 ms).
        best: dict[int, dict] = {}
        every: dict[int, list[float]] = {1: [], 2: []}
        floors = [bare_flight_s(20.0)]
        quarter = max(1, args.cases // 4)
        small: list[float] = []  # a quarter of the cases on 1 worker: the costs of a run
        in_a_row: list[float] = []  # --cases bare flights back to back, per flight
        for _ in range(args.repeats):
            small.append(run(tmp, "quarter", quarter, 1, rss_every_s=0.5)["elapsed_s"])
            for w in (1, 2):
                r = run(tmp, "throughput", args.cases, w, rss_every_s=0.5)
                floors.append(bare_flight_s(20.0))
                if w == 1:
                    in_a_row.append(bare_run_s(20.0, args.cases))
                every[w].append(r["elapsed_s"])
                if w not in best or r["elapsed_s"] < best[w]["elapsed_s"]:
                    best[w] = r
        floor = min(floors)
        for w in (1, 2):
            r = best[w]
            r["scaling"] = r["cases_per_s"] / best[1]["cases_per_s"]
            r["all_elapsed_s"] = every[w]
            r["case_over_bare"] = r["elapsed_s"] / r["cases"] / floor
            out["throughput"].append(r)
            print(
                f"{w:>8} {r['elapsed_s']:12.2f} {r['cases_per_s']:9.2f} "
                f"{r['peak_rss_mb']:14.1f} {r['scaling']:7.2f}x   (all runs: "
                + ", ".join(f"{t:.2f}" for t in every[w])
                + " s)"
            )
        one = best[1]
        out["bare_flight_ms"] = floor * 1e3
        out["bare_in_a_row_ms"] = min(in_a_row) * 1e3
        out["case_over_bare_in_a_row"] = one["elapsed_s"] / one["cases"] / min(in_a_row)
        out["clear_s"] = one["clear_s"]
        if args.cases > quarter:  # what one more case costs, the run's own costs apart
            marginal = (one["elapsed_s"] - min(small)) / (args.cases - quarter)
            out["marginal_case_ms"] = marginal * 1e3
            out["marginal_over_bare"] = marginal / floor
        print(
            f"\nper case, 1 worker: {1e3 * one['elapsed_s'] / one['cases']:.1f} ms wall (the "
            "whole run over its cases: preparing the condition, the unforced baseline, "
            f"storing, compacting) = {one['case_over_bare']:.2f}x the bare 20 s flight "
            f"({floor * 1e3:.2f} ms, best of {len(floors)} side by side); 2 workers / 1: "
            f"{best[2]['scaling']:.2f}x"
        )
        print(
            f"  against {args.cases} bare flights flown back to back as the run flies its "
            f"cases ({out['bare_in_a_row_ms']:.2f} ms a flight, best of {len(in_a_row)}): "
            f"{out['case_over_bare_in_a_row']:.2f}x"
        )
        if "marginal_case_ms" in out:
            print(
                f"one more case, 1 worker: {out['marginal_case_ms']:.1f} ms = "
                f"{out['marginal_over_bare']:.2f}x the bare flight ({args.cases} cases against "
                f"{quarter}: the run's start, its condition's preparation and the compaction "
                "apart)"
            )
        print(
            f"beside its cases, the best 1-worker run spent {one['outside_cases_ms']:.0f} ms "
            f"outside them (its start, the hand-overs, the compaction), and its slowest case "
            f"(the first: preparing the condition, its baseline) took "
            f"{one['slowest_case_extra_ms']:.0f} ms more than the median one"
        )
        print(
            "a case's wall time over its worker's CPU time (median): "
            + ", ".join(
                f"{round(best[w]['case_wait_ms'], 2) + 0.0:.2f} ms on {w} worker{'s' * (w > 1)}"
                for w in (1, 2)
            )
            + "; the run's parent took "
            + ", ".join(f"{best[w]['parent_cpu_per_case_ms']:.2f} ms" for w in (1, 2))
            + " of CPU a case (1, 2 workers): on two workers it runs on their cores"
        )
        print(
            f"(each run into a new directory; --force into the last run's directory would "
            f"first delete its {one['cases']} results: {one['clear_s'] * 1e3:.0f} ms)"
        )
        print(f"\nmemory: cheap cases (cheap_runner, {args.workers} workers)")
        print(
            f"{'cases':>8} {'elapsed [s]':>12} {'cases/s':>9} {'peak RSS [MB]':>14} "
            f"{'RSS / first':>12}"
        )
        first = None
        for n in args.sizes:
            r = run(tmp, f"cheap{n}", n, args.workers, runner="cheap_runner:run_case")
            first = first or r["peak_rss_mb"]
            r["rss_ratio"] = r["peak_rss_mb"] / first
            out["memory"].append(r)
            print(
                f"{n:>8} {r['elapsed_s']:12.2f} {r['cases_per_s']:9.1f} "
                f"{r['peak_rss_mb']:14.1f} {r['rss_ratio']:11.2f}x"
            )
    write_json(args.json, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
