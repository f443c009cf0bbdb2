"""Report generation time for a 100-case campaign (issue 8).

    .venv/bin/python benchmarks/report.py                 # runs the campaign first (2 workers)
    .venv/bin/python benchmarks/report.py --dir reports/x # an existing results directory
    .venv/bin/python benchmarks/report.py --quick         # 6 cases (smoke run, CI)

The campaign: A4 at two cruise conditions, elevator doublets at 50 amplitudes each (20 s at
1/240 s), run with :func:`linval.campaign.run_campaign`. Then, interleaved:

* ``linval report DIR`` as a command (a subprocess: interpreter start-up and imports
  included; CPU time of the child from ``resource.getrusage``);
* :func:`linval.report.pdf.write_report` in this process: default (the stored models; a store
  of linval <= 0.2 is re-trimmed and re-linearised), ``models=False``, and with every figure
  also as PNG.
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _bench import interleaved, print_machine, table, write_json


def campaign_toml(per_condition: int) -> str:
    amps = ", ".join(
        f'"{0.05 + 1.95 * i / max(per_condition - 1, 1):.6f}deg"' for i in range(per_condition)
    )
    return (
        '[campaign]\nname = "report-bench"\nduration = 20.0\ntolerance = "part60"\n'
        "[conditions.m07]\naltitude_ft = 15000\nmach = 0.7\n"
        "[conditions.m06]\naltitude_ft = 10000\nmach = 0.6\n"
        '[manoeuvres.doublet]\ninput = "elevator"\nshape = "doublet"\nstart = 1.0\n'
        "width = 1.0\n"
        '[[matrix]]\naircraft = ["A4"]\nconditions = ["m07", "m06"]\n'
        f'manoeuvres = ["doublet"]\namplitudes = [{amps}]\n'
    )


def command(directory: Path, pdf: Path) -> None:
    subprocess.run(
        [sys.executable, "-m", "linval.cli", "report", str(directory), "--pdf", str(pdf)],
        check=True,
        stdout=subprocess.DEVNULL,
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dir", type=Path, help="an existing results directory to report on")
    ap.add_argument("--cases", type=int, default=100, help="cases of the campaign run first")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument(
        "--quick",
        action="store_true",
        help="6 cases, 1 repeat, the command and models=False only (smoke run)",
    )
    ap.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    args = ap.parse_args(argv)
    if args.quick:
        args.cases, args.repeats = 6, 1
    print_machine()
    from linval.campaign import load_campaign, run_campaign
    from linval.report.pdf import write_report

    with tempfile.TemporaryDirectory(prefix="linval-report-bench-") as d:
        tmp = Path(d)
        directory = args.dir
        if directory is None:
            spec = tmp / "campaign.toml"
            spec.write_text(campaign_toml(max(1, args.cases // 2)))
            campaign = load_campaign(spec)
            directory = tmp / "results"
            t = time.perf_counter()
            res = run_campaign(campaign, directory, workers=2, progress=False)
            print(
                f"campaign: {res.total} cases in {time.perf_counter() - t:.1f} s "
                f"({dict(res.counts)})"
            )
        child: list[float] = []

        def cmd():
            r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
            command(directory, tmp / "cmd.pdf")
            r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
            child.append(r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime)

        pages = {}

        def lib(**kw):
            rep = write_report(directory, tmp / "lib.pdf", **kw)
            pages["pages"], pages["cases"] = rep.pages, rep.cases

        variants = {
            "command": cmd,
            "write_report": lambda: lib(),
            "no_models": lambda: lib(models=False),
            "png": lambda: lib(png_dir=tmp / "png"),
        }
        if args.quick:  # the command and the cheapest library call only
            variants = {k: variants[k] for k in ("command", "no_models")}
        res = interleaved(variants, args.repeats)
        # the command's own CPU time is its child's, not this process's
        res["command"]["cpu_min"] = min(child)
        res["command"]["cpu_median"] = sorted(child)[len(child) // 2]
        labels = {
            "command": "linval report DIR (subprocess, start-up incl.)",
            "write_report": "write_report (stored models)",
            "no_models": "write_report(models=False)",
            "png": "write_report + every figure as PNG",
        }
        print(
            f"\nreport of {pages['cases']} cases, {pages['pages']} pages, "
            f"{args.repeats} interleaved repeats"
        )
        base = res["write_report" if "write_report" in res else "no_models"]["wall_min"]
        print(
            table(
                [(labels[k], t, t["wall_min"] / base) for k, t in res.items()],
                unit="s",
                scale=1.0,
                ratio_label="wall/lib",
            )
        )
    write_json(
        args.json,
        {"benchmark": "report", "cases": pages["cases"], "pages": pages["pages"], "results": res},
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
