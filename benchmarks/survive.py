"""What survives what: kill a campaign again and again, damage its store, and resume.

Not a timing benchmark: it counts. A campaign of cheap deterministic cases (no JSBSim; each
sleeps a little so that kills land mid-run) is run once cleanly for reference, then run again
in a fresh directory and killed at seeded random moments with a mix of signals (SIGKILL of
the whole process group, SIGKILL of the parent only, SIGTERM, SIGINT, SIGHUP), each kill
followed by ``linval run --resume``, until a resume completes. Then record and histories files
are damaged (truncated, emptied, edited) and resumed once more. It prints and writes (--json)
how many kills were tried, cases lost, cases duplicated, damaged cases re-run, and whether the
final ``summary.parquet`` is byte-identical to the clean run's.

    .venv/bin/python benchmarks/survive.py            # 40 cases, 12 kills
    .venv/bin/python benchmarks/survive.py --quick    # 16 cases, 4 kills (CI smoke)
"""

from __future__ import annotations

import argparse
import json
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
SIGNALS = ("KILL-group", "KILL-parent", "TERM", "INT", "HUP")


def run_case(case, cache):
    """A cheap, deterministic case: a short pause, a few numbers and a small history."""
    import numpy as np

    from linval.campaign.cases import CaseOutcome
    from linval.response import Response

    time.sleep(0.05)
    amp = float(case["manoeuvre"]["amplitude"])
    t = np.arange(241) / 240.0
    hist = Response(
        t,
        np.vstack([amp * np.sin(t), amp * np.cos(t)]),
        ("nonlinear.q", "linear.q"),
        ("rad/s", "rad/s"),
        "case",
    )
    return CaseOutcome("ok", {"pass": True, "q.peak_error": amp * 0.5}, hist, None)


def campaign_toml(n: int) -> str:
    amps = ", ".join(f'"{0.05 + 0.9 * i / max(n - 1, 1):.6f}deg"' for i in range(n))
    return (
        '[campaign]\nname = "survive"\nduration = 4.0\nrunner = "survive:run_case"\n'
        "[conditions.cruise]\naltitude_ft = 15000\nmach = 0.7\n"
        '[manoeuvres.doublet]\ninput = "elevator"\nshape = "doublet"\n'
        f'[[matrix]]\naircraft = ["A4"]\nconditions = ["cruise"]\nmanoeuvres = ["doublet"]\n'
        f"amplitudes = [{amps}]\n"
    )


def linval(args, env, **kw):
    return subprocess.Popen(
        [sys.executable, "-m", "linval.cli", *args],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        start_new_session=True,
        **kw,
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="16 cases, 4 kills")
    ap.add_argument("--cases", type=int, default=None)
    ap.add_argument("--kills", type=int, default=None)
    ap.add_argument("--seed", type=int, default=18)
    ap.add_argument("--json", metavar="FILE", default=None)
    args = ap.parse_args(argv)
    n = args.cases or (16 if args.quick else 40)
    kills = args.kills or (4 if args.quick else 12)
    rng = random.Random(args.seed)
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join(p for p in (str(HERE), os.environ.get("PYTHONPATH")) if p),
    }
    from linval.campaign import ResultStore

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        spec = tmp / "survive.toml"
        spec.write_text(campaign_toml(n))
        base = ["run", str(spec), "--allow-runner", "--workers", "2", "--quiet"]
        ref = linval([*base, "--out", str(tmp / "ref")], env)
        assert ref.wait(timeout=600) == 0, ref.stderr.read().decode()
        reference = (tmp / "ref" / "summary.parquet").read_bytes()

        out = tmp / "out"
        tried: dict[str, int] = dict.fromkeys(SIGNALS, 0)
        first = True
        resumes = 0
        while True:
            proc = linval([*base, "--out", str(out), *([] if first else ["--resume"])], env)
            first = False
            resumes += 1
            if sum(tried.values()) >= kills:
                code = proc.wait(timeout=600)
                err = proc.stderr.read().decode()
                assert code == 0, err
                break
            time.sleep(rng.uniform(0.2, 1.5))  # start-up, mid-run, or compaction
            if proc.poll() is not None:  # finished before the kill: start over at once
                proc.stderr.close()
                continue
            how = SIGNALS[sum(tried.values()) % len(SIGNALS)]
            if how == "KILL-group":
                os.killpg(proc.pid, signal.SIGKILL)
            elif how == "KILL-parent":
                os.kill(proc.pid, signal.SIGKILL)
            else:
                os.kill(proc.pid, getattr(signal, f"SIG{how}"))
            proc.wait(timeout=60)
            proc.stderr.close()
            tried[how] += 1
            time.sleep(0.3)  # workers orphaned by a parent-only kill notice and exit
        store = ResultStore(out)
        records = list(store.iter_records())
        ids = [r["case_id"] for r in records]
        import pandas as pd

        df = pd.read_parquet(store.summary_path)
        lost = n - len(set(df["case_id"]))
        duplicated = len(df) - df["case_id"].nunique()
        identical = store.summary_path.read_bytes() == reference

        # damage three records and a histories file, then resume
        some = sorted(ids)[:4]
        (out / "cases" / f"{some[0]}.json").write_bytes(
            (out / "cases" / f"{some[0]}.json").read_bytes()[:50]
        )
        (out / "cases" / f"{some[1]}.json").write_text("{}")
        rec = json.loads((out / "cases" / f"{some[2]}.json").read_text())
        rec["summary"]["q.peak_error"] = 1.0
        (out / "cases" / f"{some[2]}.json").write_text(json.dumps(rec))
        h = out / "histories" / f"{some[3]}.parquet"
        h.write_bytes(h.read_bytes()[:-64])
        fix = linval([*base, "--out", str(out), "--resume"], env)
        assert fix.wait(timeout=600) == 0, fix.stderr.read().decode()
        fix.stderr.close()
        after_damage = store.summary_path.read_bytes() == reference

    result = {
        "cases": n,
        "kills": sum(tried.values()),
        "kills_by_signal": tried,
        "resumes": resumes,
        "cases_lost": lost,
        "cases_duplicated": duplicated,
        "summary_identical_to_clean_run": identical,
        "damaged_cases": 4,
        "identical_after_damage_and_resume": after_damage,
    }
    print(f"machine: nproc {os.cpu_count()}")
    print(json.dumps(result, indent=1))
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=1))
    ok = lost == 0 and duplicated == 0 and identical and after_damage
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
