"""Per-case cost of linval's nonlinear flight against a bare ``fdm.run()`` loop (issue 8).

    .venv/bin/python benchmarks/fly.py                 # A4, 20 s at 1/240 s
    .venv/bin/python benchmarks/fly.py --aircraft A4 B747 c172p --duration 60
    .venv/bin/python benchmarks/fly.py --quick         # smoke run (CI)

Everything runs in one process on one JSBSim session, interleaved. The floor is the bare loop:
``n`` calls of ``run()`` from the trim, nothing else. Rows:

* ``bare loop + reads``: the floor plus reading the recorded channels after every step (and
  after every ``record_every`` steps, as validation records) through cached property nodes
  (fly's own recording loop, nothing else) — the cost of recording:
  jsbsim 1.3.3 has no bulk read, so each value is one call;
* ``restore_trim``: the restore of the trimmed state every flight starts from (reset every
  model to the trimmed initial conditions and commands, settle at dt = 0);
* ``reset_to_trim``: a re-trim, for comparison (what every flight started with before);
* ``fly()``: the whole call — restore, input sampling, the loop with recording and envelope
  checks, the Response: what "the nonlinear flight" of one case costs;
* ``fly() record_dt = 4 dt``: the same, recording every fourth step;
* ``Validator.validate``: one whole validation case (JSBSim flight, cached baseline, linear
  simulation, metrics), the condition prepared once beforehand;
* ``bare loop flying the doublet``: the floor flying fly's own elevator commands (written at the
  steps where they change): what JSBSim itself spends on the manoeuvre rather than on nothing;
* ``campaign runner`` / ``campaign worker``: a campaign case as ``linval.campaign.cases:run_case``
  runs it (the modes its verdict judges only), then as the worker wraps it
  (``execute_case``: the summary and the histories file, staged in a temporary directory).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _bench import aircraft_main, interleaved, table

CONDITIONS = {  # cruise conditions from docs/jsbsim.md
    "A4": {"altitude_ft": 15000, "mach": 0.7},
    "737": {"altitude_ft": 30000, "mach": 0.75},
    "B747": {"altitude_ft": 35000, "kcas": 280},
    "c172p": {"altitude_ft": 5000, "ktas": 100},
    "f104": {"altitude_ft": 20000, "mach": 0.8},
    "DHC6": {"altitude_ft": 8000, "ktas": 150},
}


def bench_aircraft(aircraft: str, duration: float, repeats: int) -> dict:
    from linval.condition import FlightCondition
    from linval.manoeuvres import Doublet, Manoeuvre
    from linval.nonlinear.fly import _layout, _make_stepper, fly
    from linval.nonlinear.session import Session
    from linval.nonlinear.trim import reset_to_trim, restore_trim, trim
    from linval.validation.validator import Validator, manoeuvre_from_spec

    cond = FlightCondition(aircraft, **CONDITIONS[aircraft])
    s = Session(aircraft)
    op = trim(s, cond)
    n = round(duration / s.dt)
    man = Manoeuvre({"eta": Doublet(math.radians(0.5), 1.0, 1.0)}, duration)
    fly(s, op, man)  # warm the caches (elevator map, envelope)
    run = s.fdm.run
    names = _layout(s)[0]  # what fly reads
    getters = [s.node(p).get_double_value for p in names]
    reads = _make_stepper([], getters, run, 1, sparse=True)

    def bare():
        for _ in range(n):
            run()

    # the same flight as fly's: the doublet's elevator commands written where they change
    import numpy as np

    from linval.nonlinear.surfaces import elevator_map

    t_cmd = np.round(np.arange(1, n + 1) * s.dt, 12)
    e_cmd = elevator_map(s, op).command_for(op.controls["elevator_rad"] + man.sample(t_cmd)["eta"])
    writes = {0: float(e_cmd[0])}
    writes.update({int(k): float(e_cmd[k]) for k in np.flatnonzero(np.diff(e_cmd)) + 1})
    set_elevator = s.node("fcs/elevator-cmd-norm").set_double_value

    def bare_forced():
        for k in range(n):
            if k in writes:
                set_elevator(writes[k])
            run()

    def bare_reads():
        reads(1, n + 1, bytearray(8 * len(getters) * (n + 1)))

    v = Validator()
    every = v.record_every
    reads_every = _make_stepper([], getters, run, every, sparse=True)

    def bare_reads_every():
        reads_every(1, n // every + 1, bytearray(8 * len(getters) * (n // every + 1)))

    # the doublet must end within the flight (linval.inputs): halve it for --quick's 2 s
    vman = manoeuvre_from_spec(
        {
            "input": "eta",
            "shape": "doublet",
            "amplitude": "0.5deg",
            "width": min(1.0, (duration - 1.0) / 2),
        },
        duration,
    )
    from linval.errors import LinvalError

    try:
        v.validate(cond, vman)  # prepare, flight trim and baseline: once per condition
        refused = None
    except LinvalError as exc:  # linval has no linear model of it (the DHC6's governed props)
        refused = str(exc)
    # a campaign case: the validation as the runner calls it, then in the worker's wrapper
    # (summary, histories file staged in a temporary directory)
    import tempfile

    from linval.campaign.cases import run_case
    from linval.campaign.worker import execute_case, worker_cache

    case = {
        "aircraft": aircraft,
        "condition": dict(CONDITIONS[aircraft]),
        "duration": duration,
        "tolerance": "part60",
        "manoeuvre": {
            "input": "elevator",
            "shape": "doublet",
            "start": 1.0,
            "width": min(1.0, (duration - 1.0) / 2),
            "amplitude": "0.5deg",
        },
    }
    hist_dir = tempfile.mkdtemp(prefix="linval-bench-")
    case_rows = (
        {}
        if refused
        else {
            "run_case": lambda: run_case(case, worker_cache()),
            "execute_case": lambda: execute_case(
                "c", case, "linval.campaign.cases:run_case", hist_dir
            ),
        }
    )

    def restore():
        restore_trim(s, op)

    # the re-trim is timed in its own session: one that restores owns its initial conditions,
    # and a re-trim there reloads the model first
    s_rt = s.clone()
    trim(s_rt, cond)

    res = interleaved(
        {
            "bare": (restore, bare),
            "bare_forced": (restore, bare_forced),
            "bare_reads": (restore, bare_reads),
            "bare_reads2": (restore, bare_reads_every),
            "restore": restore,
            "retrim": lambda: reset_to_trim(s_rt, op),
            "fly": lambda: fly(s, op, man),
            "fly2": lambda: fly(s, op, man, record_dt=v.record_dt),
            "fly4": lambda: fly(s, op, man, record_dt=4 * s.dt),
            **({} if refused else {"validate": lambda: v.validate(cond, vman)}),
            **case_rows,
        },
        repeats,
    )
    import shutil

    shutil.rmtree(hist_dir, ignore_errors=True)
    floor = res["bare"]["cpu_min"]
    labels = {
        "bare": f"bare run() loop, {n} steps (floor)",
        "bare_forced": "bare loop flying the doublet (writes where it changes)",
        "bare_reads": f"bare loop + {len(getters)} reads/step",
        "bare_reads2": f"bare loop + {len(getters)} reads every {every} steps",
        "restore": "restore_trim (where every flight starts)",
        "retrim": "reset_to_trim (a re-trim, for comparison)",
        "fly": "fly(): whole call, recording every step",
        "fly2": f"fly(): whole call, record_dt = {v.record_every} dt (what validate flies)",
        "fly4": "fly(): whole call, record_dt = 4 dt",
        "validate": "Validator.validate: one case",
        "run_case": "campaign runner: validate, judged modes only",
        "execute_case": "campaign worker: + summary, histories file",
    }
    rows = [(labels[k], t, t["cpu_min"] / floor) for k, t in res.items()]
    print(
        f"\n{cond.label}: {duration:g} s at dt = 1/{round(1 / s.dt)} s, "
        f"{repeats} interleaved repeats"
    )
    print(table(rows, ratio_label="/floor"))
    if refused:
        print(f"Validator.validate: not timed, linval refuses this aircraft: {refused[:120]}…")
    if not refused:
        ms = {k: t["cpu_min"] * 1e3 for k, t in res.items()}
        print(
            f"a campaign case, ms over the floor: the manoeuvre in JSBSim "
            f"{ms['bare_forced'] - ms['bare']:+.2f}, fly's recording and bookkeeping "
            f"{ms['fly2'] - ms['bare_forced']:+.2f}, the validation after the flight "
            f"{ms['run_case'] - ms['fly2']:+.2f}, summary and histories file "
            f"{ms['execute_case'] - ms['run_case']:+.2f}: "
            f"{ms['execute_case'] / ms['bare']:.2f}x"
        )
    loop = res["fly2"]["cpu_min"] - res["restore"]["cpu_min"]
    print(
        f"fly() as validate flies it, without its restore: {loop / floor:.2f}x the floor; "
        f"recording alone "
        f"(bare + reads): {res['bare_reads']['cpu_min'] / floor:.2f}x; "
        f"per step: floor {floor / n * 1e6:.2f} us, "
        f"reads +{(res['bare_reads']['cpu_min'] - floor) / n * 1e6:.2f} us"
    )
    return {
        "aircraft": aircraft,
        "condition": cond.label,
        "steps": n,
        "duration_s": duration,
        "results": res,
        "ratios": {k: t["cpu_min"] / floor for k, t in res.items()},
    }


def main(argv=None) -> int:
    return aircraft_main(
        argv,
        __doc__,
        bench_aircraft,
        name="fly",
        choices=CONDITIONS,
        duration=20.0,
        repeats=15,
        quick_duration=2.0,
    )


if __name__ == "__main__":
    sys.exit(main())
