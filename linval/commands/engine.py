"""``linval engine AIRCRAFT --altitude FT (--mach|--kcas|--ktas) [--json]``: the engine alone.

Trims the aircraft, chooses the engine model linval validates with (propeller speed for
fixed-pitch propellers, the small-signal lag plus spool facts for turbines, a refusal for
governed propellers) and prints it: model type and reason, states, the identification fit,
and for turbines the spool rate limits and the amplitude-dependent equivalent lag T_τ(a).
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from linval.commands._common import add_condition_args, condition_from_args, print_json


def register(subparsers) -> None:
    """Add the ``engine`` parser to the ``linval`` command."""
    p = subparsers.add_parser(
        "engine",
        help="the engine model alone: type, states, fit, rate limits, T_tau(a)",
        description="Trim a JSBSim aircraft and identify its engine with the airframe frozen: "
        "the model linval validates with (propeller speed, turbine spool, first-order lag, or "
        "a refusal with the reason), its states and identification fit; for turbines the "
        "spool rate limits and the equivalent lag T_tau(a) against the throttle step.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    add_condition_args(p)
    p.add_argument(
        "--engine-step",
        type=float,
        default=None,
        metavar="EPS",
        help="throttle step of the small-signal fit [normalised] (default 0.001)",
    )
    p.add_argument("--json", action="store_true", help="print JSON for scripts instead")
    p.set_defaults(func=run)


def compute(args: argparse.Namespace) -> dict[str, Any]:
    """The engine model as plain Python (the ``--json`` form)."""
    from linval.nonlinear.engine.model import identify_engine_model
    from linval.nonlinear.session import DEFAULT_DT, Session
    from linval.nonlinear.trim import trim
    from linval.validation.validator import ENGINE_STEP

    cond = condition_from_args(args)
    session = Session(cond.aircraft, dt=args.dt or DEFAULT_DT)
    op = trim(session, cond)
    step = args.engine_step or ENGINE_STEP
    th = max(op.controls["throttle"]) if op.controls["throttle"] else 0.0
    if th + step > 1.0:  # at full throttle identify with a step down, as validate does
        step = -step
    model = identify_engine_model(session, op, step=step, in_place=True)
    return {
        "aircraft": session.name,
        "label": op.label,
        "condition": cond.to_dict(),
        "engines": [
            {
                "index": e.index,
                "kind": e.kind,
                "file": e.file,
                "thruster": e.thruster,
                "propeller": e.propeller,
            }
            for e in session.engines
        ],
        "engine": model.to_dict(),
    }


def run(args: argparse.Namespace) -> int:
    """Compute and print; returns the exit status."""
    out = compute(args)
    if args.json:
        print_json(out)
    else:
        print(format_text(out))
    return 0


def _g(x, digits: int = 5) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:.{digits}g}"


def format_engine_lines(e: dict[str, Any]) -> list[str]:
    """The engine section shared by ``linval engine`` and ``linval linearize``."""
    lines = [f"  model: {e['model']} ({e['reason']})", f"  states: {', '.join(e['states'])}"]
    if e["static_gain"]:
        lines.append(
            f"  small signal: k_tau {_g(e['k_tau'])} lbf, static gain — lag not "
            f"resolved at dt ({_g(e['dt'], 4)} s; first-order fit "
            f"{e['fit_percent']:.1f} % at a {e['step']:+g} throttle step)"
        )
    else:
        lines.append(
            f"  first-order fit: k_tau {_g(e['k_tau'])} lbf, T_tau {_g(e['T_tau'], 4)} s"
            + (f", delay {_g(e['delay'], 4)} s" if e["delay"] else "")
            + f", fit {e['fit_percent']:.1f} % at a {e['step']:+g} throttle step"
        )
    p = e.get("propeller")
    if p:
        roots = ", ".join(
            f"{r[0]:.4g}" + (f" ± {abs(r[1]):.4g}j" if r[1] else "")
            for r in p["eigenvalues"]
            if r[1] >= 0
        )
        lines += [
            f"  propeller-speed model: fit {e['model_fit_percent']:.1f} % to the same "
            f"step; identification residual {100 * p['residual']:.2g} %",
            f"    roots (airframe frozen) {roots} 1/s; k_tau {_g(p['k_tau'])} lbf; "
            f"{_g(p['rpm_per_throttle'], 4)} rpm per unit throttle; "
            f"{_g(p['rpm_per_speed'], 4)} rpm per ft/s",
            "    trim: "
            + ", ".join(f"{k} {_g(v, 6)} {p['units'][k]}" for k, v in p["x_e"].items()),
        ]
        st = p["states"]
        cols = ["x", *st, "epsilon", "u", "w", "q", "h"]
        lines.append("    x' = A x + b epsilon + E [u, w, q, h]:  " + "  ".join(cols[1:]))
        for i, s in enumerate(st):
            row = [*p["A"][i], p["b"][i], *p["E"][i]]
            lines.append(f"    {s + chr(39):<5}" + "  ".join(f"{v: .4g}" for v in row))
        lines.append(
            "    airframe per state (u', w', q'): "
            + "; ".join(
                f"{s} " + ", ".join(f"{p['K'][r][i]:.4g}" for r in range(3))
                for i, s in enumerate(st)
            )
            + "; tau per state: "
            + ", ".join(
                f"{s} {c:.4g} lbf/{p['units'][s]}" for s, c in zip(st, p["c_tau"], strict=True)
            )
        )
    s = e.get("spool")
    if s:
        lines += [
            f"  spool rate limits: up {_g(s['rate_up'], 4)} lbf/s, down "
            f"{_g(s['rate_down'], 4)} lbf/s; a step below {_g(s['within_frame_step'], 3)}"
            f" completes within one frame at dt {_g(s['dt'], 4)} s",
            "  T_tau(a): first-order fit at each throttle step, and the describing-"
            "function estimate k_tau |a| / (2 R)",
            "      step   T_tau fit [s]   T_eq [s]   fit [%]   k_tau [lbf]",
        ]
        for c in s["curve"]:
            t_fit = f"{c['T_tau']:13.4g}" if c["resolved"] else f"{'static gain':>13}"
            lines.append(
                f"    {c['step']:+7.3f}  {t_fit}   {c['T_eq']:8.4g}   "
                f"{c['fit_percent']:7.1f}   {c['k_tau']:10.5g}"
            )
    return lines


def format_text(out: dict[str, Any]) -> str:
    """The human-readable report of :func:`compute`'s result."""
    lines = [f"{out['label']}  (JSBSim aircraft {out['aircraft']})", "", "Engines"]
    for e in out["engines"]:
        lines.append(f"  {e['index']}: {e['kind']} {e['file']!r}, thruster {e['thruster']!r}")
    lines += ["", "Engine model (airframe frozen at the trim)", *format_engine_lines(out["engine"])]
    return "\n".join(lines)
