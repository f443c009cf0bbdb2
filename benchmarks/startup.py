"""Start-up time of the ``linval`` command, against the imports it cannot avoid.

    .venv/bin/python benchmarks/startup.py            # 7 interleaved repeats
    .venv/bin/python benchmarks/startup.py --quick    # 2 repeats (CI smoke)

Each command is a fresh process (wall time, as a user waits for it), run interleaved with its
floor so load from other work hits both alike; ratios are between minima. The three figures:

* ``linval --help`` and ``linval aircraft`` against ``python -c "import numpy"`` (target ≤ 4×);
* one ``linval validate`` (A4, M0.7, 15000 ft, 0.5° doublet) against
  ``python -c "import numpy, jsbsim, scipy.linalg"`` (target ≤ 2.5×);
* ``import linval.pytest_plugin``: which of numpy and jsbsim it imports (target: neither).

The validate run uses a warm probe cache (the first ever use of a model adds one child
process, cached by file hash): one untimed run precedes the repeats.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _bench import print_machine

PY = sys.executable
LINVAL = [PY, "-m", "linval.cli"]
VALIDATE = [
    "validate",
    "A4",
    "--altitude",
    "15000",
    "--mach",
    "0.7",
    "--input",
    "elevator",
    "--shape",
    "doublet",
    "--amplitude",
    "0.5deg",
]
COMMANDS = {
    "import numpy": [PY, "-c", "import numpy"],
    "linval --help": [*LINVAL, "--help"],
    "linval aircraft": [*LINVAL, "aircraft"],
    "import numpy, jsbsim, scipy.linalg": [PY, "-c", "import numpy, jsbsim, scipy.linalg"],
    "linval validate": [*LINVAL, *VALIDATE],
}
#: (command, its floor, target ratio)
RATIOS = (
    ("linval --help", "import numpy", 4.0),
    ("linval aircraft", "import numpy", 4.0),
    ("linval validate", "import numpy, jsbsim, scipy.linalg", 2.5),
)


def wall(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    dt = time.perf_counter() - t0
    if proc.returncode not in (0, 1):  # validate exits 1 when a channel fails: still timed
        raise SystemExit(f"{' '.join(cmd)} failed ({proc.returncode}): {proc.stderr[-500:]}")
    return dt


def plugin_imports() -> list[str]:
    code = (
        "import sys, linval.pytest_plugin; "
        "print(','.join(m for m in ('numpy', 'jsbsim') if m in sys.modules))"
    )
    out = subprocess.run([PY, "-c", code], capture_output=True, text=True, check=True).stdout
    return [m for m in out.strip().split(",") if m]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="2 repeats (smoke run)")
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--json", type=Path, help="also write the figures here")
    args = ap.parse_args(argv)
    repeats = 2 if args.quick else args.repeats
    print_machine()
    wall(COMMANDS["linval validate"])  # warm the probe cache and the bytecode
    times: dict[str, list[float]] = {k: [] for k in COMMANDS}
    for _ in range(repeats):
        for name, cmd in COMMANDS.items():
            times[name].append(wall(cmd))
    best = {k: min(v) for k, v in times.items()}
    print(f"\n{'command':<38} {'min [s]':>8} {'median [s]':>11}")
    for k, v in times.items():
        print(f"{k:<38} {min(v):>8.3f} {sorted(v)[len(v) // 2]:>11.3f}")
    print(f"\n{'ratio':<60} {'measured':>9} {'target':>7}")
    ratios = {}
    for cmd, floor, target in RATIOS:
        r = best[cmd] / best[floor]
        ratios[cmd] = r
        label = f"{cmd} / {floor}"
        print(f"{label:<60} {r:>8.2f}x {'≤ ' + format(target, 'g') + 'x':>7}")
    heavy = plugin_imports()
    print(
        f"{'import linval.pytest_plugin imports numpy / jsbsim':<60} "
        f"{', '.join(heavy) or 'neither':>9} {'neither':>7}"
    )
    if args.json:
        args.json.write_text(
            json.dumps(
                {"times": times, "min": best, "ratios": ratios, "plugin_imports": heavy}, indent=2
            )
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
