"""What durable writes cost: the store's atomic write with and without fsync, side by side.

``linval.campaign.durable.atomic_write_bytes`` fsyncs the temporary file before its rename and
the directory after it (``cases/`` and ``histories/`` at most once a second). This writes the
same 3 kB record N times into a ``cases/`` directory with the real ``os.fsync`` and with a
no-op in its place, alternating rounds, and prints milliseconds per file and their ratio.

    .venv/bin/python benchmarks/fsync.py [--files 200] [--rounds 3] [--dir DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import tempfile
import time
from pathlib import Path


def main(argv=None) -> int:
    from linval.campaign import durable as st

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--files", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument(
        "--dir",
        default=None,
        help="where to write (default: a temporary "
        "directory under the working directory, i.e. on the results' disk)",
    )
    ap.add_argument("--quick", action="store_true", help="50 files, 1 round")
    ap.add_argument("--json", metavar="FILE", default=None)
    args = ap.parse_args(argv)
    if args.quick:
        args.files, args.rounds = 50, 1
    root = Path(tempfile.mkdtemp(dir=args.dir or os.getcwd(), prefix=".fsync-bench-"))
    cases = root / "cases"
    cases.mkdir()
    data = b"x" * 3000
    real = os.fsync

    def one_round() -> float:
        t0 = time.perf_counter()
        for i in range(args.files):
            st.atomic_write_bytes(cases / f"{i}.json", data)
        return (time.perf_counter() - t0) / args.files

    rows = []
    try:
        for _ in range(args.rounds):
            os.fsync = real
            with_ = one_round()
            os.fsync = lambda fd: None
            without = one_round()
            rows.append(
                {
                    "with_fsync_ms": with_ * 1e3,
                    "without_ms": without * 1e3,
                    "ratio": with_ / without,
                }
            )
    finally:
        os.fsync = real
        shutil.rmtree(root)
    print(f"machine: nproc {os.cpu_count()}")
    print(f"{'with fsync [ms/file]':>22} {'without [ms/file]':>18} {'ratio':>7}")
    for r in rows:
        print(f"{r['with_fsync_ms']:>22.2f} {r['without_ms']:>18.2f} {r['ratio']:>7.1f}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
