"""``linval linearize ... --axis lateral|both``: the lateral-directional or 6-DoF model.

JSON keys: ``axis``, ``aircraft``, ``condition``, ``label``, ``trim``, ``states``, ``inputs``,
``outputs``, ``units``, ``A``, ``B``, ``C``, ``D``, ``modes`` (as the longitudinal output),
``lateral_derivatives`` with ``lateral_units``, ``thrust_lateral_derivatives``, ``inertia``,
``timing_ms`` and, with ``--fgl``, ``fgl`` (FGLinearization's eigenvalues of the same block).
"""

from __future__ import annotations

import argparse
import math
import time
from typing import Any

import numpy as np

from linval.commands._common import condition_from_args
from linval.commands.linearize import (
    FGL_LATERAL,
    FGL_LONGITUDINAL,
    _complex_list,
    _g,
    _mode_dict,
    fgl_eigenvalues,
    model_lines,
)


def compute_lateral(args: argparse.Namespace) -> dict[str, Any]:
    """Trim, linearise in ``args.axis`` and collect what the outputs print."""
    from linval.linear.solve import modes
    from linval.nonlinear.lateral import (
        LATERAL_UNITS,
        linearize_axis,
        thrust_lateral_derivatives,
    )
    from linval.nonlinear.session import DEFAULT_DT, Session
    from linval.nonlinear.trim import trim

    cond = condition_from_args(args)
    session = Session(cond.aircraft, dt=args.dt or DEFAULT_DT)
    t0 = time.perf_counter()
    op = trim(session, cond)
    t1 = time.perf_counter()
    model = linearize_axis(session, op, args.axis, heading=args.heading, in_place=True)
    t2 = time.perf_counter()
    from linval.linear.lateral import concise_lateral_derivatives

    c = model.condition
    out: dict[str, Any] = {
        "axis": args.axis,
        "aircraft": session.name,
        "condition": cond.to_dict(),
        "label": op.label,
        "trim": op.to_dict(),
        "states": list(model.states),
        "inputs": list(model.inputs),
        "outputs": list(model.outputs),
        "units": {k: model.units.get(k, "") for k in (*model.states, *model.inputs)},
        "A": model.A.tolist(),
        "B": model.B.tolist(),
        "C": model.C.tolist(),
        "D": model.D.tolist(),
        "modes": [_mode_dict(m) for m in modes(model)],
        "lateral_derivatives": concise_lateral_derivatives(model),
        "lateral_units": LATERAL_UNITS,
        "thrust_lateral_derivatives": thrust_lateral_derivatives(session, op),
        "inertia": {"Ixx": c["Ixx"], "Izz": c["Izz"], "Ixz": c["Ixz"]},
        "timing_ms": {
            "trim": 1e3 * (t1 - t0),
            "linearize": 1e3 * (t2 - t1),
            "total": 1e3 * (t2 - t0),
        },
    }
    if args.fgl:
        blocks = [FGL_LATERAL] if args.axis == "lateral" else [FGL_LONGITUDINAL, FGL_LATERAL]
        t_fgl, eig_fgl = fgl_eigenvalues(cond, session.dt, blocks)
        ours = model.A
        if args.heading:  # FGLinearization's blocks above have no psi
            ours = ours[:-1, :-1]
        out["fgl"] = {
            "time_ms": t_fgl,
            "eigenvalues": _complex_list(eig_fgl),
            "linval_eigenvalues": _complex_list(np.linalg.eigvals(ours)),
            "blocks": [list(b) for b in blocks],
        }
    return out


def format_lateral(out: dict[str, Any], digits: int = 5) -> str:
    """The human-readable report of :func:`compute_lateral`'s result."""
    d = digits
    tr = out["trim"]
    lines = [
        f"{out['label']}  (JSBSim aircraft {out['aircraft']}, dt {tr['dt']:.6g} s, "
        f"{out['axis']} model)",
        "",
        "Trim",
        f"  V0 {_g(tr['V0'], d)} ft/s   Ue {_g(tr['Ue'], d)} ft/s   We {_g(tr['We'], d)} "
        f"ft/s   theta_e {math.degrees(tr['theta_e']):.4f} deg",
        "  inertia "
        + ", ".join(f"{k} {_g(v, d)}" for k, v in out["inertia"].items())
        + " slug ft^2 (Ixz = ∫xz dm)",
        "",
        "Concise lateral derivatives (body axes, per ft/s of v)",
    ]
    con, units = out["lateral_derivatives"], out["lateral_units"]
    w = max(len(k) for k in con)
    for k, v in con.items():
        lines.append(f"  {k.ljust(w)}  {v: .{d}g}  [{units[k]}]")
    lines.append(
        "  thrust asymmetry: "
        + ", ".join(f"{k} {v:.4g}" for k, v in out["thrust_lateral_derivatives"].items())
    )
    lines += model_lines(out, d, "Model")
    t = out["timing_ms"]
    lines += ["", f"Time: trim {t['trim']:.1f} ms, linearise {t['linearize']:.1f} ms"]
    if "fgl" in out:
        f = out["fgl"]
        lines.append(
            f"FGLinearization: {f['time_ms']:.1f} ms; eigenvalues of its "
            + " and ".join("[" + ", ".join(b) + "]" for b in f["blocks"])
            + " block"
        )
        for a, b in zip(f["linval_eigenvalues"], f["eigenvalues"], strict=True):
            lines.append(
                f"  linval {a[0]: .6g} {a[1]:+.6g}j   FGLinearization {b[0]: .6g} {b[1]:+.6g}j"
            )
    return "\n".join(lines)
