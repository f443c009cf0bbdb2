"""Lateral-directional models: concise and American derivatives (docs/lateral.md).

States ``[v, p, r, phi]`` or ``[beta, p, r, phi]`` (``psi`` optional), inputs ``xi``
(aileron) and ``zeta`` (rudder) [rad], body axes at a trim with zero sideslip and wings level:

* **concise** (Cook, eq. 4.70 form)::

      v̇ = y_v v + y_p p + y_r r + y_phi φ + y_xi ξ + y_zeta ζ
      ṗ = l_v v + l_p p + l_r r + l_phi φ + l_xi ξ + l_zeta ζ
      ṙ = n_v v + n_p p + n_r r + n_phi φ + n_xi ξ + n_zeta ζ
      φ̇ = p + tan θe r          ψ̇ = r / cos θe

  (``y_p, y_r, y_phi`` include the kinematic and gravity terms ``We, −Ue, g cos θe``; in
  stability axes θe = 0 and the kinematic rows are Cook's ``φ̇ = p, ψ̇ = r``);
* **American** dimensional derivatives (Heffley & Jewell, Nelson), already divided by mass or
  inertia, with the inertia cross-product honoured in descriptor form::

      v̇ − Yv v − (Yp + We) p − (Yr − Ue) r − g cos θe φ = Yξ ξ + Yζ ζ
      ṗ − (Ixz/Ix) ṙ − Lv v − Lp p − Lr r = Lξ ξ + Lζ ζ
      ṙ − (Ixz/Iz) ṗ − Nv v − Np p − Nr r = Nξ ξ + Nζ ζ

  whose explicit form has the primed derivatives
  ``L′ = (L + (Ixz/Ix) N) / (1 − Ixz²/(Ix Iz))``, ``N′ = (N + (Ixz/Iz) L) / (1 − …)``;
  data already primed are given with ``primed=True``. Sideslip derivatives may be given per
  radian of β (``Ybeta, Lbeta, Nbeta`` = V0 × the v ones) instead of per ft/s of v.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from linval.errors import ModelError
from linval.linear.derivatives import G_FT_S2, SINGULAR_M_RCOND, concise_matrices, numbers_of
from linval.linear.model import LinearModel

#: Lateral inputs: aileron ξ and rudder ζ [rad].
LATERAL_INPUTS: tuple[str, ...] = ("xi", "zeta")

#: The lateral airframe states in their book order (``beta`` replaces ``v`` when asked).
LATERAL_STATES: tuple[str, ...] = ("v", "p", "r", "phi")

#: Concise lateral state-derivative keys, rows v, p, r.
CONCISE_LATERAL_KEYS: tuple[str, ...] = tuple(
    f"{row}_{col}" for row in "yln" for col in ("v", "p", "r", "phi")
)

#: American lateral derivative keys (without the primes and inputs).
_AMERICAN_ROWS = {
    "Y": ("v", "p", "r", "beta"),
    "L": ("v", "p", "r", "beta"),
    "N": ("v", "p", "r", "beta"),
}


def american_lateral_keys(inputs: Sequence[str] = LATERAL_INPUTS) -> tuple[str, ...]:
    """Every derivative key :func:`from_american_lateral` accepts for ``inputs``."""
    return tuple(f"{r}{c}" for r, cols in _AMERICAN_ROWS.items() for c in (*cols, *inputs))


def per_side_velocity(
    derivs: Mapping[str, float], V0: float, *, file: str | None = None, prefix: str = ""
) -> dict[str, float]:
    """``derivs`` with the per-radian-of-sideslip derivatives ``Ybeta, Lbeta, Nbeta`` turned
    into the per-ft/s-of-v ones (``Yv = Ybeta / V0``, ...).

    Raises
    ------
    ModelError
        A derivative given both per v and per β (naming ``file`` and ``prefix + key``).
    """
    x = dict(derivs)
    for r in "YLN":
        if f"{r}beta" in x:
            if f"{r}v" in x:
                raise ModelError(
                    file, f"{prefix}{r}beta", f"give {r}v or {r}beta, not both ({r}beta = V0·{r}v)"
                )
            x[f"{r}v"] = x.pop(f"{r}beta") / V0
    return x


def primed(L: float, N: float, Ix: float, Iz: float, Ixz: float) -> tuple[float, float]:
    """The primed rolling and yawing derivatives ``(L′, N′)`` of one variable.

    Parameters
    ----------
    L, N : float
        Rolling and yawing moment derivatives divided by ``Ix`` and ``Iz`` respectively
        (American notation) [1/s², 1/s or 1/(ft·s) as the variable needs].
    Ix, Iz, Ixz : float
        Moments and product of inertia in the data's axes [slug·ft²].
    """
    d = 1.0 - Ixz * Ixz / (Ix * Iz)
    return (L + Ixz / Ix * N) / d, (N + Ixz / Iz * L) / d


def from_concise_lateral(
    derivs: Mapping[str, float],
    *,
    V0: float,
    theta_e: float = 0.0,
    inputs: Sequence[str] = LATERAL_INPUTS,
    sideslip: str = "v",
    heading: bool = False,
    name: str = "",
    condition: Mapping[str, Any] | None = None,
) -> LinearModel:
    """Lateral model from concise derivatives, states ``[v|beta, p, r, phi(, psi)]``.

    Parameters
    ----------
    derivs : mapping of str to float
        ``y_v y_p y_r y_phi l_v … n_phi`` and, for each input ``i``, ``y_i l_i n_i``; missing
        keys are 0. ``y_v`` [1/s], ``y_p, y_r`` [ft/(s·rad)], ``y_phi`` [ft/(s²·rad)],
        ``l_v, n_v`` [rad/(ft·s)], ``l_p … n_r`` [1/s], ``l_phi, n_phi`` [1/s²], ``y_xi``
        [ft/(s²·rad)], ``l_xi … n_zeta`` [1/s²]. Always per ft/s of v, whatever ``sideslip``.
    V0 : float
        Trim true airspeed [ft/s].
    theta_e : float
        Trim pitch attitude of the axes [rad] (kinematic rows ``φ̇ = p + tan θe r``,
        ``ψ̇ = r / cos θe``).
    inputs : sequence of str
        Input names, default ``xi`` (aileron) and ``zeta`` (rudder) [rad].
    sideslip : {"v", "beta"}
        The first state: side velocity v [ft/s] or sideslip β = v/V0 [rad].
    heading : bool
        Add the heading state ψ [rad] (a zero root).
    name : str
    condition : mapping, optional
        Extra operating-point facts; ``V0, theta_e`` are added.

    Returns
    -------
    LinearModel
        Outputs = states.
    """
    inputs = list(inputs)
    A, B = concise_matrices(
        derivs,
        CONCISE_LATERAL_KEYS,
        "yln",
        ("v", "p", "r", "phi"),
        inputs,
        "concise lateral derivative",
    )
    return _finish(
        A,
        B,
        V0=V0,
        theta_e=theta_e,
        inputs=inputs,
        sideslip=sideslip,
        heading=heading,
        name=name,
        condition=condition,
    )


def from_american_lateral(
    derivs: Mapping[str, float],
    *,
    V0: float,
    theta_e: float = 0.0,
    gamma_e: float = 0.0,
    g: float = G_FT_S2,
    Ix: float | None = None,
    Iz: float | None = None,
    Ixz: float = 0.0,
    primed: bool = False,
    inputs: Sequence[str] = LATERAL_INPUTS,
    sideslip: str = "v",
    heading: bool = False,
    name: str = "",
    condition: Mapping[str, Any] | None = None,
) -> LinearModel:
    """Lateral model from American dimensional derivatives (descriptor form with I_xz).

    Parameters
    ----------
    derivs : mapping of str to float
        Any of :func:`american_lateral_keys`: ``Yv`` [1/s], ``Yp, Yr`` [ft/(s·rad)], ``Lv,
        Nv`` [1/(ft·s)], ``Lp, Lr, Np, Nr`` [1/s], ``Yxi, Yzeta`` [ft/(s²·rad)], ``Lxi … Nzeta``
        [1/s²]; or per radian of sideslip ``Ybeta`` [ft/s²], ``Lbeta, Nbeta`` [1/s²] (not both
        forms of one derivative). Missing keys are 0. ``L*`` are divided by Ix and ``N*`` by
        Iz; primed (I_xz already absorbed) when ``primed`` is true.
    V0 : float
        Trim true airspeed [ft/s].
    theta_e, gamma_e : float
        Trim pitch attitude of the data's axes and flight-path angle [rad]; ``Ue = V0 cos αe``,
        ``We = V0 sin αe`` with ``αe = θe − γe``.
    g : float
        Gravity [ft/s²].
    Ix, Iz, Ixz : float
        Inertia in the data's axes [slug·ft²]; needed unless ``Ixz = 0`` or ``primed``.
    primed : bool
        ``L*`` and ``N*`` are the primed derivatives ``L′, N′``.
    inputs, sideslip, heading, name, condition
        As for :func:`from_concise_lateral`.

    Returns
    -------
    LinearModel

    Raises
    ------
    ModelError
        For an unknown key, a derivative given both per v and per β, missing inertia, or a
        singular mass matrix (``Ixz² ≥ Ix Iz``).
    """
    inputs = list(inputs)
    x = numbers_of(derivs, american_lateral_keys(inputs), "American lateral derivative")
    V0, theta_e, gamma_e = float(V0), float(theta_e), float(gamma_e)
    if not V0 > 0:
        raise ModelError(None, "V0", f"trim airspeed must be positive, got {V0}")
    x = per_side_velocity(x, V0)
    get = lambda k: x.get(k, 0.0)  # noqa: E731
    alpha_e = theta_e - gamma_e
    Ue, We = V0 * math.cos(alpha_e), V0 * math.sin(alpha_e)
    cols = ("v", "p", "r")
    Ap = np.zeros((3, 4))
    Bp = np.zeros((3, len(inputs)))
    for i, r in enumerate("YLN"):
        Ap[i, :3] = [get(f"{r}{c}") for c in cols]
        Bp[i] = [get(f"{r}{u}") for u in inputs]
    Ap[0, 1] += We
    Ap[0, 2] -= Ue
    Ap[0, 3] = g * math.cos(theta_e)
    M = np.eye(3)
    if Ixz and not primed:
        if Ix is None or Iz is None:
            raise ModelError(
                None,
                "Ix" if Ix is None else "Iz",
                "with Ixz ≠ 0 and unprimed derivatives both Ix and Iz are needed "
                "(or give primed derivatives with primed = true)",
            )
        if not (Ix > 0 and Iz > 0):
            raise ModelError(
                None, "Ix", f"moments of inertia must be positive, got Ix {Ix}, Iz {Iz}"
            )
        M[1, 2] = -Ixz / Ix
        M[2, 1] = -Ixz / Iz
    if 1.0 / np.linalg.cond(M) < SINGULAR_M_RCOND:
        raise ModelError(
            None,
            "Ixz",
            f"the mass matrix is singular: Ixz² = {Ixz * Ixz:g} must be below Ix·Iz = {Ix * Iz:g}",
        )
    A4 = np.zeros((4, 4))
    B4 = np.zeros((4, len(inputs)))
    A4[:3] = np.linalg.solve(M, Ap)
    B4[:3] = np.linalg.solve(M, Bp)
    cond = {
        **(condition or {}),
        "gamma_e": gamma_e,
        "alpha_e": alpha_e,
        "g": float(g),
        "Ue": Ue,
        "We": We,
    }
    if Ix is not None:
        cond.update(Ix=float(Ix), Iz=float(Iz), Ixz=float(Ixz))
    return _finish(
        A4,
        B4,
        V0=V0,
        theta_e=theta_e,
        inputs=inputs,
        sideslip=sideslip,
        heading=heading,
        name=name,
        condition=cond,
    )


def concise_lateral_derivatives(model: LinearModel) -> dict[str, float]:
    """The concise lateral derivatives (per ft/s of v) of a model with lateral states.

    Works on ``v`` or ``beta`` models, with or without ψ and extra states; inputs the model
    lacks are left out.
    """
    A, B = model.A, model.B
    if "v" in model.states:
        iv, scale_col, scale_row = model.state_index("v"), 1.0, 1.0
    else:
        V0 = float(model.condition["V0"])
        iv, scale_col, scale_row = model.state_index("beta"), 1.0 / V0, V0
    rows = {"y": iv, "l": model.state_index("p"), "n": model.state_index("r")}
    out = {}
    for r, i in rows.items():
        k = scale_row if r == "y" else 1.0
        for c in ("v", "p", "r", "phi"):
            j = iv if c == "v" else model.state_index(c)
            out[f"{r}_{c}"] = float(A[i, j] * k * (scale_col if c == "v" else 1.0))
        for u in model.inputs:
            if u in LATERAL_INPUTS:
                out[f"{r}_{u}"] = float(B[i, model.input_index(u)] * k)
    return out


def _finish(
    A: np.ndarray,
    B: np.ndarray,
    *,
    V0: float,
    theta_e: float,
    inputs: list[str],
    sideslip: str,
    heading: bool,
    name: str,
    condition: Mapping[str, Any] | None,
) -> LinearModel:
    """Kinematic rows, β scaling and ψ on a 4-state [v, p, r, phi] model."""
    if sideslip not in ("v", "beta"):
        raise ModelError(
            None, "sideslip", f"sideslip state must be 'v' or 'beta', got {sideslip!r}"
        )
    V0 = float(V0)
    if not V0 > 0:
        raise ModelError(None, "V0", f"trim airspeed must be positive, got {V0}")
    A, B = A.copy(), B.copy()
    A[3] = [0.0, 1.0, math.tan(theta_e), 0.0]  # φ̇ = p + tan θe r  (q = φ = 0 at trim)
    B[3] = 0.0
    states = list(LATERAL_STATES)
    if sideslip == "beta":  # β = v / V0: x_new = T x, A → T A T⁻¹
        T = np.diag([1.0 / V0, 1.0, 1.0, 1.0])
        A = T @ A @ np.linalg.inv(T)
        B = T @ B
        states[0] = "beta"
    if heading:
        A = np.pad(A, ((0, 1), (0, 1)))
        B = np.pad(B, ((0, 1), (0, 0)))
        A[4, 2] = 1.0 / math.cos(theta_e)  # ψ̇ = r / cos θe
        states.append("psi")
    cond = {**(condition or {}), "V0": V0, "theta_e": float(theta_e)}
    return LinearModel.from_matrices(A, B, states=states, inputs=inputs, name=name, condition=cond)
