"""Laplace-form models: a matrix of polynomials in s, realised as state space.

Heffley & Jewell and Cook write either axis as ``P(s) x(s) = Q(s) u(s)``: equation i reads
``Σ_j P[i][j](s) x_j = Σ_k Q[i][k] u_k`` with each entry a polynomial in s (highest power
first). Cramer's rule solves it: ``Δ(s) = det P(s)`` and the numerator of ``x_j / u_k`` is
``det P`` with column j replaced by column k of Q.

Realisation (:func:`realise`): let ``d_j`` be the highest power of s in column j. The states
are each unknown and its derivatives up to ``d_j − 1`` (``x_j, ẋ_j, …``); the highest
derivatives ``x^(d)`` enter the equations through the column-leading coefficient matrix
``P_h[i][j]`` (the coefficient of ``s^(d_j)`` in ``P[i][j]``), so that

    P_h x^(d) = Q u − Σ_j Σ_(k<d_j) P_k[:, j] x_j^(k)

gives ``x^(d)`` when ``P_h`` is invertible (a *column-reduced* P: then ``deg det P = Σ d_j``
and the realisation is minimal in dimension). This is the descriptor form ``E ẋ = A′x + B′u``
generalised to any degree per entry. A column with ``d_j = 0`` is an algebraic unknown (no
state). Q must be constant (a polynomial Q would differentiate the inputs).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from linval.errors import ModelError, unknown
from linval.linear.model import LinearModel

#: Reciprocal condition number of P_h below which the system counts as singular (or not
#: column-reduced): solving for the highest derivatives would amplify rounding by > 1e10.
SINGULAR_RCOND = 1e-10


@dataclass(frozen=True)
class LaplaceSystem:
    """``P(s) x = Q(s) u`` with named unknowns and inputs.

    Parameters
    ----------
    P : tuple of tuple of tuple of float
        n × n entries, each the coefficients of a polynomial in s, highest power first.
    Q : tuple of tuple of tuple of float
        n × m entries (constants: one coefficient each, after stripping leading zeros).
    variables : tuple of str
        The unknowns x_j.
    inputs : tuple of str
        The inputs u_k.
    rates : mapping of str to str
        Named first derivatives of variables (``{"p": "phi"}``: p = s φ).
    """

    P: tuple
    Q: tuple
    variables: tuple[str, ...]
    inputs: tuple[str, ...]
    rates: Mapping[str, str] = field(default_factory=dict)

    def degree(self, j: int) -> int:
        """Highest power of s in column j of P."""
        return max(len(_trim(self.P[i][j])) - 1 for i in range(len(self.P)))


def _trim(c: Sequence[float]) -> np.ndarray:
    """Coefficients without leading zeros (``[0.0]`` for the zero polynomial)."""
    a = np.atleast_1d(np.asarray(c, dtype=float))
    nz = np.flatnonzero(a)
    return a[nz[0] :] if nz.size else np.zeros(1)


def _coef(c: Sequence[float], k: int) -> float:
    """Coefficient of s^k of a highest-first coefficient list."""
    a = _trim(c)
    return float(a[-1 - k]) if k < len(a) else 0.0


def check(
    P, Q, variables: Sequence[str], inputs: Sequence[str], *, rates: Mapping[str, str] | None = None
) -> LaplaceSystem:
    """Validate shapes and entries; errors name the entry ``P[i][j]`` and the reason.

    Raises
    ------
    ModelError
        A non-square P, a row of the wrong length, an entry that is not a list of finite
        numbers, a non-constant Q entry, an unknown rate variable.
    """
    variables, inputs = tuple(variables), tuple(inputs)
    n, m = len(variables), len(inputs)
    if len(set(variables)) != n or len(set(inputs)) != m:
        raise ModelError(None, "variables", "variable and input names must be unique")
    if not isinstance(P, list | tuple) or len(P) != n:
        raise ModelError(
            None,
            "P",
            f"P must be square, {n}x{n} (one equation and one column "
            f"per variable {list(variables)}), got "
            f"{len(P) if isinstance(P, list | tuple) else type(P).__name__} rows",
        )
    if not isinstance(Q, list | tuple) or len(Q) != n:
        raise ModelError(
            None,
            "Q",
            f"Q must have {n} rows (one per equation), got "
            f"{len(Q) if isinstance(Q, list | tuple) else type(Q).__name__}",
        )
    Pc = tuple(tuple(_poly(P, i, j, n, "P") for j in range(n)) for i in range(n))
    Qc = tuple(tuple(_poly(Q, i, k, m, "Q") for k in range(m)) for i in range(n))
    for i, k in itertools.product(range(n), range(m)):
        if len(_trim(Qc[i][k])) > 1:
            raise ModelError(
                None,
                f"Q[{i}][{k}]",
                "Q entries must be constants (one "
                "coefficient): a polynomial in s would differentiate the input "
                f"{inputs[k]!r}, which this realisation does not support",
            )
    rates = dict(rates or {})
    for name, var in rates.items():
        if var not in variables:
            raise ModelError(None, f"rates.{name}", unknown("variable", str(var), variables))
        if name in variables or name in inputs:
            raise ModelError(
                None, f"rates.{name}", f"the rate name {name!r} is already a variable or an input"
            )
    return LaplaceSystem(Pc, Qc, variables, inputs, rates)


def _poly(M, i: int, j: int, cols: int, key: str) -> tuple[float, ...]:
    row = M[i]
    if not isinstance(row, list | tuple) or len(row) != cols:
        what = "square" if key == "P" else f"{cols} columns (one per input)"
        raise ModelError(
            None,
            f"{key}[{i}]",
            f"{key} must be {what}: row {i} has "
            f"{len(row) if isinstance(row, list | tuple) else 'no'} entries, "
            f"expected {cols}",
        )
    e = row[j]
    if isinstance(e, int | float) and not isinstance(e, bool):
        e = [e]
    if (
        not isinstance(e, list | tuple)
        or not e
        or not all(
            isinstance(c, int | float) and not isinstance(c, bool) and np.isfinite(c) for c in e
        )
    ):
        raise ModelError(
            None,
            f"{key}[{i}][{j}]",
            "each entry is a list of finite "
            f"coefficients of a polynomial in s, highest power first; got {e!r}",
        )
    return tuple(float(c) for c in e)


def realise(
    system: LaplaceSystem,
    *,
    outputs: Sequence[str] | None = None,
    name: str = "",
    units: Mapping[str, str] | None = None,
    condition: Mapping | None = None,
) -> LinearModel:
    """State-space realisation of ``P(s) x = Q u`` (see the module docstring).

    States are named ``x_j`` for the unknowns and, for their derivatives, the name given in
    ``rates`` or ``<x>_dot``, ``<x>_d2``, … Outputs may be any variable, any named rate or any
    derivative state.

    Raises
    ------
    ModelError
        ``P`` singular (``det P ≡ 0``) or not column-reduced (its leading coefficient matrix
        is singular though ``det P`` is not), or an unknown output.
    """
    P, Q = system.P, system.Q
    n, m = len(system.variables), len(system.inputs)
    deg = [system.degree(j) for j in range(n)]
    Ph = np.array([[_coef(P[i][j], deg[j]) for j in range(n)] for i in range(n)])
    if n and 1.0 / np.linalg.cond(Ph) < SINGULAR_RCOND:
        if _det_identically_zero(system):
            raise ModelError(
                None,
                "P",
                "the system is singular: det P(s) is identically "
                "zero, so the equations do not determine the variables "
                f"{list(system.variables)} (an equation repeats another, or a "
                "variable appears in none)",
            )
        bad = _weakest_column(Ph)
        raise ModelError(
            None,
            f"P[*][{bad}]",
            "P is not column-reduced: the matrix of the "
            "highest-power coefficients of each column is singular (det P has "
            "lower degree than the columns suggest); rewrite the equations "
            f"(e.g. combine rows) so that column {bad} "
            f"({system.variables[bad]!r}) has an independent leading term",
        )
    rate_of = {v: r for r, v in system.rates.items()}
    states: list[str] = []
    index: dict[tuple[int, int], int] = {}
    for j, x in enumerate(system.variables):
        for k in range(deg[j]):
            index[(j, k)] = len(states)
            states.append(x if k == 0 else rate_of.get(x, f"{x}_dot") if k == 1 else f"{x}_d{k}")
    N = len(states)
    # highest derivatives: x^(d) = Ph⁻¹ (Q u − L z), L the lower-power coefficients
    L = np.zeros((n, N))
    for i, j in itertools.product(range(n), range(n)):
        for k in range(deg[j]):
            L[i, index[(j, k)]] = _coef(P[i][j], k)
    Qm = np.array([[_coef(Q[i][k], 0) for k in range(m)] for i in range(n)]).reshape(n, m)
    Hx = -np.linalg.solve(Ph, L) if n else np.zeros((0, N))  # x^(d) = Hx z + Hu u
    Hu = np.linalg.solve(Ph, Qm) if n else np.zeros((0, m))
    A = np.zeros((N, N))
    B = np.zeros((N, m))
    for j in range(n):
        for k in range(deg[j]):
            row = index[(j, k)]
            if k + 1 < deg[j]:
                A[row, index[(j, k + 1)]] = 1.0
            else:
                A[row], B[row] = Hx[j], Hu[j]

    def signal(name_: str) -> tuple[np.ndarray, np.ndarray]:
        """C and D rows of a variable, a named rate or a derivative state."""
        if name_ in states:
            return np.eye(N)[states.index(name_)], np.zeros(m)
        for j, x in enumerate(system.variables):
            k = 0 if name_ == x else 1 if rate_of.get(x) == name_ or name_ == f"{x}_dot" else None
            if k is not None:
                if k < deg[j]:  # pragma: no cover - states were matched above
                    return np.eye(N)[index[(j, k)]], np.zeros(m)
                if k == deg[j]:  # the highest derivative: solved, with feed-through
                    return Hx[j].copy(), Hu[j].copy()
                raise ModelError(
                    None,
                    "outputs",
                    f"{name_!r} is derivative {k} of {x!r}, "
                    f"above the highest power of s in its column ({deg[j]})",
                )
        valid = [*system.variables, *system.rates, *states]
        raise ModelError(None, "outputs", unknown("output", name_, valid))

    outs = list(system.variables if outputs is None else outputs)
    rows = [signal(o) for o in outs]
    C = np.array([r[0] for r in rows]).reshape(len(outs), N)
    D = np.array([r[1] for r in rows]).reshape(len(outs), m)
    un = {s: "rad/s" for s in system.rates}
    un.update(units or {})
    return LinearModel.from_matrices(
        A,
        B,
        C,
        D,
        states=states,
        inputs=system.inputs,
        outputs=outs,
        units=un,
        name=name,
        condition=dict(condition or {}),
    )


def _weakest_column(Ph: np.ndarray) -> int:
    """The column whose removal leaves P_h best conditioned (the dependent one)."""
    best, col = -1.0, 0
    for j in range(Ph.shape[1]):
        rest = np.delete(Ph, j, axis=1)
        s = np.linalg.svd(rest, compute_uv=False)
        r = s[-1] / s[0] if s.size and s[0] else 0.0
        if r > best:
            best, col = r, j
    return col


# -- Cramer's rule on the polynomial matrix ---------------------------------------------------
def poly_det(M: Sequence[Sequence[np.ndarray]]) -> np.ndarray:
    """Determinant of a square matrix of polynomials (highest power first), by Laplace
    expansion along the first row (exact polynomial arithmetic; n ≤ 6 or so)."""
    n = len(M)
    if n == 0:
        return np.ones(1)
    if n == 1:
        return np.asarray(M[0][0], dtype=float)
    out = np.zeros(1)
    for j in range(n):
        minor = [[M[i][c] for c in range(n) if c != j] for i in range(1, n)]
        term = np.polymul(M[0][j], poly_det(minor))
        out = np.polyadd(out, term if j % 2 == 0 else -term)
    return out


def cramer(system: LaplaceSystem) -> tuple[np.ndarray, dict[tuple[str, str], np.ndarray]]:
    """``Δ(s) = det P`` and every numerator ``det P_(j←Q_k)`` [coefficients, highest first].

    Returns
    -------
    tuple
        ``(Δ, {(variable, input): N})``; ``x_j/u_k = N / Δ``.
    """
    n = len(system.variables)
    P = [[_trim(system.P[i][j]) for j in range(n)] for i in range(n)]
    den = _trim(poly_det(P))
    nums = {}
    for j, x in enumerate(system.variables):
        for k, u in enumerate(system.inputs):
            Pj = [
                [_trim(system.Q[i][k]) if c == j else P[i][c] for c in range(n)] for i in range(n)
            ]
            nums[(x, u)] = _trim(poly_det(Pj))
    return den, nums


def _det_identically_zero(system: LaplaceSystem) -> bool:
    den, _ = cramer(system)
    scale = max(1.0, max(float(np.max(np.abs(_trim(e)))) for row in system.P for e in row))
    return bool(np.all(np.abs(den) <= 1e-12 * scale ** len(system.P)))
