"""Build longitudinal models from stability derivatives (docs/theory.md §1).

Two notations:

* **concise** (Cook, eq. 4.67): the rows of A are the concise derivatives ``x_u x_w x_q x_theta``,
  ``z_u …``, ``m_u …`` plus the kinematic row ``θ̇ = q``; states ``u, w, q, theta``.
* **American** dimensional derivatives (Heffley & Jewell 1972, Teper 1969), already divided by
  mass or inertia, in the descriptor form ``M ẋ = A′x + B′u`` so that the acceleration
  derivatives ``X_u̇, X_ẇ, Z_u̇, Z_ẇ, M_u̇, M_ẇ`` are honoured; states ``u, w, q, theta, h``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from linval.errors import ModelError, unknown
from linval.linear.model import LinearModel
from linval.units import G0

#: Standard gravity in the book's US units [ft/s²] (:data:`linval.units.G0`).
G_FT_S2 = G0

#: Concise-notation state derivative keys, row by row (rows u, w, q; θ̇ = q is kinematic).
CONCISE_STATE_KEYS: tuple[str, ...] = tuple(
    f"{row}_{col}" for row in "xzm" for col in ("u", "w", "q", "theta")
)

#: American-notation derivative keys accepted by :func:`from_american`.
AMERICAN_KEYS: tuple[str, ...] = (
    "Xu",
    "Xw",
    "Xq",
    "Xudot",
    "Xwdot",
    "Zu",
    "Zw",
    "Zq",
    "Zudot",
    "Zwdot",
    "Mu",
    "Mw",
    "Mq",
    "Mudot",
    "Mwdot",
    "Xeta",
    "Zeta",
    "Meta",
)

#: Outputs :func:`from_american` can produce.
AMERICAN_OUTPUTS: tuple[str, ...] = ("u", "w", "q", "theta", "h", "az", "alpha", "gamma")

#: Reciprocal condition number of M below which the descriptor form is treated as singular:
#: M⁻¹ would amplify rounding by more than ~1e10, i.e. the derivative set is not physical.
SINGULAR_M_RCOND = 1e-10


def from_concise(
    derivs: Mapping[str, float],
    *,
    V0: float,
    theta_e: float = 0.0,
    inputs: Sequence[str] = ("eta",),
    name: str = "",
    condition: Mapping[str, Any] | None = None,
) -> LinearModel:
    """Model ``ẋ = A x + B u`` from concise derivatives (Cook eq. 4.67), states u, w, q, θ.

    Parameters
    ----------
    derivs : mapping of str to float
        Concise derivatives by key: ``x_u x_w x_q x_theta z_u … m_theta`` [1/s, ft/s, ft/s²/rad
        … as in Cook Table 4.x] and, for every input ``i``, ``x_i z_i m_i``. Missing keys are 0.
    V0 : float
        Trim true airspeed [ft/s], stored in the condition.
    theta_e : float
        Trim pitch attitude [rad], stored in the condition.
    inputs : sequence of str
        Input names (``"eta"`` elevator [rad], ``"tau"`` thrust [lbf], ...).
    name : str
        Model label.
    condition : mapping, optional
        Extra operating-point facts; ``V0`` and ``theta_e`` are added.

    Returns
    -------
    LinearModel
        States and outputs ``u, w, q, theta``.

    Raises
    ------
    ModelError
        For an unknown key (with the closest valid keys) or a non-finite value.
    """
    inputs = list(inputs)
    A, B = concise_matrices(
        derivs, CONCISE_STATE_KEYS, "xzm", ("u", "w", "q", "theta"), inputs, "concise derivative"
    )
    A[3, 2] = 1.0  # θ̇ = q
    cond = {**(condition or {}), "V0": float(V0), "theta_e": float(theta_e)}
    return LinearModel.from_matrices(
        A, B, states=["u", "w", "q", "theta"], inputs=inputs, name=name, condition=cond
    )


def from_american(
    derivs: Mapping[str, float],
    *,
    V0: float,
    theta_e: float,
    gamma_e: float = 0.0,
    g: float = G_FT_S2,
    outputs: Sequence[str] = ("u", "w", "q", "theta", "h"),
    name: str = "",
    condition: Mapping[str, Any] | None = None,
) -> LinearModel:
    """Model from American-notation dimensional derivatives, descriptor form (docs/theory.md §1).

    Solves ``M ẋ = A′x + B′η`` for ``ẋ = M⁻¹A′x + M⁻¹B′η`` with states ``u, w, q, theta, h``
    in body axes. Trim velocity components are ``Ue = V0 cos αe`` and ``We = V0 sin αe`` with
    ``αe = θe − γe``.

    Parameters
    ----------
    derivs : mapping of str to float
        Any of :data:`AMERICAN_KEYS`; missing ones are 0. ``Xu, Zw, Mq …`` [1/s],
        ``Mu, Mw`` [1/(ft·s)], ``Mwdot, Mudot`` [1/ft], ``Xq, Zq`` [ft/s], ``Xeta, Zeta``
        [ft/(rad·s²)], ``Meta`` [1/s²].
    V0 : float
        Trim true airspeed [ft/s].
    theta_e : float
        Trim pitch attitude of the body axes the derivatives are given in [rad]
        (0 for stability-axis data in level flight).
    gamma_e : float
        Trim flight-path angle [rad].
    g : float
        Gravitational acceleration [ft/s²].
    outputs : sequence of str
        Any of :data:`AMERICAN_OUTPUTS`. ``az`` is the normal acceleration at the c.g. (body z,
        down positive) ``a_z = ẇ − Ue q + g sin θe θ`` [ft/s²]; it depends on ``ẇ`` and so has a
        D term. ``alpha = (cos αe w − sin αe u)/V0`` [rad] and ``gamma = theta − alpha`` [rad].
    name : str
        Model label.
    condition : mapping, optional
        Extra operating-point facts; ``V0, theta_e, gamma_e, alpha_e, g`` are added [ft/s, rad].

    Returns
    -------
    LinearModel

    Raises
    ------
    ModelError
        For an unknown derivative or output, or a singular mass matrix M (for example
        ``Zwdot = 1``).
    """
    given = numbers_of(derivs, AMERICAN_KEYS, "American derivative")
    x = {k: given.get(k, 0.0) for k in AMERICAN_KEYS}
    for out in outputs:
        if out not in AMERICAN_OUTPUTS:
            raise ModelError(None, "outputs", unknown("output", out, AMERICAN_OUTPUTS))
    V0, theta_e, gamma_e, g = float(V0), float(theta_e), float(gamma_e), float(g)
    if not V0 > 0:
        raise ModelError(None, "V0", f"trim airspeed must be positive, got {V0}")
    alpha_e = theta_e - gamma_e
    Ue, We = V0 * math.cos(alpha_e), V0 * math.sin(alpha_e)
    st, ct = math.sin(theta_e), math.cos(theta_e)

    # rows: u, w, q, theta, h; each equation moved to "M ẋ = A′x + B′η"
    M = np.eye(5)
    M[0, :2] = [1 - x["Xudot"], -x["Xwdot"]]
    M[1, :2] = [-x["Zudot"], 1 - x["Zwdot"]]
    M[2, :2] = [-x["Mudot"], -x["Mwdot"]]
    Ap = np.zeros((5, 5))
    Ap[0, :4] = [x["Xu"], x["Xw"], x["Xq"] - We, -g * ct]
    Ap[1, :4] = [x["Zu"], x["Zw"], x["Zq"] + Ue, -g * st]
    Ap[2, :4] = [x["Mu"], x["Mw"], x["Mq"], 0.0]
    Ap[3, 2] = 1.0
    Ap[4, :4] = [st, -ct, 0.0, Ue * ct + We * st]
    Bp = np.array([[x["Xeta"]], [x["Zeta"]], [x["Meta"]], [0.0], [0.0]])

    if 1.0 / np.linalg.cond(M) < SINGULAR_M_RCOND:
        dots = ", ".join(k for k in AMERICAN_KEYS if k.endswith("dot") and x[k]) or None
        raise ModelError(
            None,
            dots,
            "the mass matrix M of M ẋ = A′x + B′u is singular "
            "(check Xudot, Xwdot, Zudot, Zwdot, Mudot, Mwdot: e.g. Zwdot = 1 "
            "makes the w equation lose its ẇ term)",
        )
    A = np.linalg.solve(M, Ap)
    B = np.linalg.solve(M, Bp)

    states = ["u", "w", "q", "theta", "h"]
    rows_c, rows_d = [], []
    for out in outputs:
        c, dd = np.zeros(5), np.zeros(1)
        if out in states:
            c[states.index(out)] = 1.0
        elif out == "az":  # a_z = ẇ − Ue q + g sin θe θ, with ẇ = (row w of A) x + (B) η
            c = A[1].copy()
            c[2] -= Ue
            c[3] += g * st
            dd = B[1].copy()
        elif out == "alpha":
            c[:2] = [-math.sin(alpha_e) / V0, math.cos(alpha_e) / V0]
        elif out == "gamma":
            c[:4] = [math.sin(alpha_e) / V0, -math.cos(alpha_e) / V0, 0.0, 1.0]
        rows_c.append(c)
        rows_d.append(dd)
    cond = {
        **(condition or {}),
        "V0": V0,
        "theta_e": theta_e,
        "gamma_e": gamma_e,
        "alpha_e": alpha_e,
        "g": g,
    }
    return LinearModel.from_matrices(
        A,
        B,
        np.array(rows_c).reshape(len(outputs), 5),
        np.array(rows_d).reshape(len(outputs), 1),
        states=states,
        inputs=["eta"],
        outputs=list(outputs),
        name=name,
        condition=cond,
    )


def concise_matrices(
    derivs: Mapping[str, Any],
    state_keys: Sequence[str],
    rows: str,
    columns: Sequence[str],
    inputs: Sequence[str],
    kind: str,
) -> tuple[np.ndarray, np.ndarray]:
    """A (4 × 4) and B (4 × inputs) from concise derivatives named ``{row}_{column}`` and
    ``{row}_{input}`` (rows ``"xzm"`` or ``"yln"``); the fourth row, the kinematic one, is left
    zero for the caller. Unknown or non-finite entries raise :class:`ModelError`."""
    valid = [*state_keys, *(f"{r}_{i}" for i in inputs for r in rows)]
    d = numbers_of(derivs, valid, kind)
    A = np.zeros((4, 4))
    B = np.zeros((4, len(inputs)))
    for r, row in enumerate(rows):
        for c, col in enumerate(columns):
            A[r, c] = d.get(f"{row}_{col}", 0.0)
        for j, inp in enumerate(inputs):
            B[r, j] = d.get(f"{row}_{inp}", 0.0)
    return A, B


def numbers_of(derivs: Mapping[str, Any], valid: Sequence[str], kind: str) -> dict[str, float]:
    """Check keys against ``valid`` and values for finite numbers."""
    out = {}
    for key, value in derivs.items():
        if key not in valid:
            raise ModelError(None, key, unknown(kind, key, valid))
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)):
            raise ModelError(None, key, f"must be a number, got {value!r}")
        if not math.isfinite(value):
            raise ModelError(None, key, f"must be a finite number, got {value!r}")
        out[key] = float(value)
    return out
