"""``linval aircraft``: which aircraft can be flown, and which have a direct pitch channel."""

from __future__ import annotations

import argparse


def register(subparsers) -> None:
    """Add the ``aircraft`` parser to the ``linval`` command."""
    p = subparsers.add_parser(
        "aircraft",
        help="list the aircraft that can be flown",
        description="List the JSBSim aircraft linval can load and where each comes from. "
        "Names are looked up in your aircraft directories first (--aircraft-path, "
        "$LINVAL_AIRCRAFT_PATH), then linval's own models (jsbsim_models, or $LINVAL_MODELS), "
        "then those bundled with jsbsim; the first match wins. The pitch "
        "channel is read from each model's flight-control XML: 'direct' means the elevator "
        "command reaches the surface through gains and sums only, which is what an open-loop "
        "comparison with a linear airframe model needs; otherwise the reasons are listed "
        "(fly-by-wire, rate-limited, scheduled gain, autopilot, actuator lag).",
    )
    p.add_argument(
        "--direct", action="store_true", help="only the aircraft with a direct pitch channel"
    )
    p.add_argument(
        "--check",
        action="store_true",
        help="also load each model to see whether JSBSim accepts it (the first time "
        "each model is probed in a child process: about a second a model)",
    )
    p.add_argument("--json", action="store_true", help="print JSON for scripts instead")
    from linval.commands._common import add_aircraft_path_arg

    add_aircraft_path_arg(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the catalogue; returns the exit status."""
    from linval.commands._common import print_json
    from linval.errors import LinvalError
    from linval.nonlinear.catalogue import list_aircraft, search_roots
    from linval.nonlinear.session import Session

    roots = search_roots()
    rows = []
    for a in list_aircraft():
        if args.direct and not a.direct:
            continue
        row = {
            "name": a.name,
            "source": a.source,
            "pitch_channel": a.pitch_channel,
            "based_on": a.based_on,
            "path": a.path,
            "root": a.root,
            "shadows": list(a.shadows),
        }
        if args.check:
            try:
                Session(a.name)
                row["loads"] = "ok"
            except LinvalError as exc:
                row["loads"] = str(exc)
        rows.append(row)
    if args.json:
        print_json(rows)
        return 0
    number = {str(r.path): i + 1 for i, r in enumerate(roots)}
    print("search path (first match wins):")
    for i, r in enumerate(roots):
        print(f"  [{i + 1}] {r.source:<13} {r.path}")
    print()
    for r in rows:
        r["from"] = f"{r['source']} [{number.get(r['root'], '?')}]"
    width = max(len(r["name"]) for r in rows) if rows else 4
    head = f"{'aircraft':<{width}}  {'source':<17}  pitch channel"
    print(head + ("  load check" if args.check else ""))
    print("-" * (len(head) + (12 if args.check else 0)))
    for r in rows:
        mark = " " if r["pitch_channel"] == "direct" else "*"
        line = f"{r['name']:<{width}}  {r['from']:<17} {mark}{r['pitch_channel']}"
        if args.check:
            line += "  " + ("ok" if r["loads"] == "ok" else "FAILS (why: below)")
        if r["shadows"]:
            line += f"  (hides {', '.join(r['shadows'])})"
        print(line)
        if args.check and r["loads"] != "ok":  # the whole reason: it says what to do
            print(f"    {r['loads']}")
    n_direct = sum(r["pitch_channel"] == "direct" for r in rows)
    print(
        f"\n{len(rows)} aircraft, {n_direct} with a direct pitch channel; * = not a direct "
        "linkage (the open-loop linear airframe model will not match its response)"
    )
    return 0
