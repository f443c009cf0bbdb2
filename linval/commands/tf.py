"""``linval tf MODEL.toml``: factorised transfer functions and modes, the Program-CC view."""

from __future__ import annotations

import argparse
import json

from linval.commands._common import document


def register(subparsers) -> None:
    """Add the ``tf`` parser to the ``linval`` command."""
    p = subparsers.add_parser(
        "tf",
        help="transfer functions and modes of a linear model file",
        description="Solve a linear model file (TOML: [model] matrices, [derivatives] of "
        "either axis, or [laplace], a matrix of polynomials in s) for "
        "its characteristic polynomial, every output/input transfer function numerator in "
        "factorised form (Cook's Program CC view) and the mode table.",
    )
    p.add_argument(
        "model",
        help="model file, or the name of a shipped example "
        "(f104_example58, cook_f104, nelson_navion; `linval run --list-examples`)",
    )
    p.add_argument("--json", action="store_true", help="print JSON for scripts instead")
    p.add_argument(
        "--alpha",
        action="store_true",
        help="replace the state w by the incidence alpha first (eq. 5.121)",
    )
    p.add_argument(
        "--height",
        action="store_true",
        help="add the height state h first, if the model has none (eq. 5.135)",
    )
    p.add_argument(
        "--gamma",
        action="store_true",
        help="add the output gamma = theta - alpha, if the model has none",
    )
    p.add_argument(
        "--digits", type=int, default=5, help="significant digits of printed coefficients"
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Load, optionally augment, solve and print; returns the exit status."""
    if not 1 <= args.digits <= 17:
        from linval.errors import LinvalError

        raise LinvalError(f"--digits must be from 1 to 17 (significant digits), got {args.digits}")
    from linval.linear import augment
    from linval.linear.modelfile import load_model
    from linval.linear.solve import format_solution, solution_to_json, solve

    model = load_model(model_file(args.model))
    if args.alpha and "w" in model.states:
        model = augment.alpha_for_w(model)
    if args.height and "h" not in model.states:
        model = augment.add_height(model)
    if args.gamma and "gamma" not in model.outputs:
        model = augment.add_gamma(model)
    sol = solve(model)
    if args.json:
        print(json.dumps(solution_to_json(sol), indent=1), file=document())
    else:
        print(format_solution(sol, digits=args.digits))
    return 0


def model_file(name: str) -> str:
    """``name`` itself when it is a file; else the shipped example of that name."""
    from pathlib import Path

    from linval.paths import examples_dir

    if Path(name).exists():
        return name
    stem = Path(name).stem if name.endswith(".toml") else name
    for sub in ("", "derivatives"):
        cand = examples_dir() / sub / f"{stem}.toml"
        if cand.is_file():
            return str(cand)
    return name  # load_model says it does not exist
