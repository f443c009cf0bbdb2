"""``linval trim AIRCRAFT --altitude FT --mach M``: the trimmed operating point."""

from __future__ import annotations

import argparse
import math


def register(subparsers) -> None:
    """Add the ``trim`` parser to the ``linval`` command."""
    from linval.commands._common import add_condition_args

    p = subparsers.add_parser(
        "trim",
        help="trim an aircraft at a flight condition",
        description="Trim a JSBSim aircraft in steady straight flight (propeller aircraft in "
        "full trim, others longitudinal) and print the trimmed states, the controls in "
        "physical units (elevator in deg and rad, throttle per engine, thrust) and the "
        "residual accelerations.",
        epilog="example: linval trim B747 --altitude 35000 --kcas 280",
    )
    add_condition_args(p)
    p.add_argument("--json", action="store_true", help="print JSON for scripts instead")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Trim and print; returns the exit status."""
    from linval.commands._common import condition_from_args, print_json
    from linval.nonlinear.session import DEFAULT_DT, Session
    from linval.nonlinear.trim import trim

    cond = condition_from_args(args)
    session = Session(cond.aircraft, dt=args.dt or DEFAULT_DT)
    op = trim(session, cond)
    if args.json:
        print_json(
            {
                "aircraft": session.name,
                "source": session.info.source,
                "pitch_channel": session.info.pitch_channel,
                **op.to_dict(),
            }
        )
        return 0
    print(format_trim(op, session))
    return 0


def format_trim(op, session) -> str:
    """Human-readable trim report."""
    st, c, r = op.states, op.controls, op.residuals
    deg = math.degrees
    lines = [
        f"{op.label}  ({session.info.source}, pitch channel: {session.info.pitch_channel})",
        f"trim mode {op.trim_mode} ({'full' if op.trim_mode == 1 else 'longitudinal'}), "
        f"dt = {op.dt:.6g} s",
        "",
        "states",
        f"  V0      {op.V0:12.4f} ft/s   (Mach {st['mach']:.4f}, {st['vc_kts']:.2f} KCAS, "
        f"qbar {st['qbar']:.2f} lbf/ft^2)",
        f"  Ue, We  {op.Ue:12.4f} {op.We:10.4f} ft/s",
        f"  alpha_e {deg(op.alpha_e):12.4f} deg",
        f"  theta_e {deg(op.theta_e):12.4f} deg",
        f"  gamma_e {deg(op.gamma_e):12.4f} deg",
        f"  h       {st['h']:12.2f} ft",
        "",
        "controls",
        f"  elevator        {deg(c['elevator_rad']):10.4f} deg  ({c['elevator_rad']:.6f} rad)",
        f"  pitch trim cmd  {c['pitch_trim_cmd_norm']:10.4f}      elevator cmd "
        f"{c['elevator_cmd_norm']:.4f}",
    ]
    for i, (t, f) in enumerate(zip(c["throttle"], c["thrust_lbf"], strict=True)):
        kind = session.engines[i].kind if i < len(session.engines) else ""
        lines.append(f"  engine {i} ({kind}) throttle {t:.4f}  thrust {f:10.1f} lbf")
    lines += [
        "",
        "mass properties",
        f"  mass {op.mass_slug:.2f} slug   weight {op.weight_lbf:.1f} lbf   "
        f"Iyy {op.iyy_slugft2:.1f} slug ft^2",
        "",
        "residual accelerations",
        "  " + "  ".join(f"{k} {v:+.2e}" for k, v in r.items()) + "   [ft/s^2, rad/s^2]",
    ]
    return "\n".join(lines)
