"""Model augmentation (Cook §5.7, docs/theory.md §2): each function returns a new LinearModel.

The functions compose in any order: incidence for normal velocity, height, flight-path angle,
engine thrust lag, and any SISO LTI component (actuator, sensor, a user's transfer function) in
series with a named input or output. States that are added never feed the existing states
(except through the input they replace), so the transfer functions of the original outputs are
unchanged.

Where the trim incidence ``αe`` matters the exact small-perturbation relation is used,
``α = (cos αe · w − sin αe · u) / V0``; with ``αe = 0`` (stability axes, the book's examples)
this is eq. 5.121, ``α = w / V0``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from linval.errors import ModelError, unknown
from linval.linear.model import LinearModel


def alpha_for_w(
    model: LinearModel, V0: float | None = None, *, alpha_e: float | None = None
) -> LinearModel:
    """Replace the state ``w`` [ft/s] by the incidence ``alpha`` [rad] (eq. 5.121).

    Parameters
    ----------
    model : LinearModel
        Must have states ``w`` and, if ``alpha_e ≠ 0``, ``u``.
    V0 : float, optional
        Trim true airspeed [ft/s]; default ``model.condition["V0"]``.
    alpha_e : float, optional
        Trim incidence of the model's body axes [rad]; default ``model.condition["alpha_e"]``
        or 0.

    Returns
    -------
    LinearModel
        The same system in states with ``w`` replaced by ``alpha`` (same position). An output
        that was exactly the state ``w`` becomes the output ``alpha``; other outputs keep their
        meaning and transfer functions.
    """
    V0 = _cond(model, "V0", V0)
    alpha_e = _cond(model, "alpha_e", alpha_e, default=0.0)
    iw = _state(model, "w", "alpha_for_w")
    if "alpha" in model.states:
        raise ModelError(None, "alpha", "the model already has the state alpha")
    n = len(model.states)
    # x_new = T x_old with alpha = (cos αe w − sin αe u)/V0
    T = np.eye(n)
    T[iw, iw] = math.cos(alpha_e) / V0
    if alpha_e:
        T[iw, _state(model, "u", "alpha_for_w with alpha_e ≠ 0")] = -math.sin(alpha_e) / V0
    Ti = np.linalg.inv(T)
    A, B, C = T @ model.A @ Ti, T @ model.B, model.C @ Ti
    states = list(model.states)
    states[iw] = "alpha"
    outputs = list(model.outputs)
    if "w" in outputs and "alpha" not in outputs and _is_state_row(model, "w", "w"):
        io = outputs.index("w")
        outputs[io] = "alpha"
        C[io] = np.eye(n)[iw]
    return _new(
        model,
        A,
        B,
        C,
        model.D,
        states=states,
        outputs=outputs,
        condition={**model.condition, "V0": V0, "alpha_e": alpha_e},
    )


def add_height(
    model: LinearModel,
    *,
    V0: float | None = None,
    theta_e: float | None = None,
    alpha_e: float | None = None,
) -> LinearModel:
    """Add the height state ``h`` [ft, up positive] and output (eqs. 5.116, 5.135).

    Body axes, docs/theory.md §1: ``ḣ = u sin θe − w cos θe + (Ue cos θe + We sin θe) θ`` with
    ``Ue = V0 cos αe``, ``We = V0 sin αe``; in level stability axes this is
    ``ḣ = V0 (θ − α)``. Works whether the model has the state ``w`` or ``alpha``.

    Parameters
    ----------
    model : LinearModel
        Must have states ``theta`` and ``w`` or ``alpha`` (and ``u`` where its coefficient is
        non-zero).
    V0 : float, optional
        Trim true airspeed [ft/s]; default ``model.condition["V0"]``.
    theta_e : float, optional
        Trim pitch attitude [rad]; default ``model.condition["theta_e"]`` or 0.
    alpha_e : float, optional
        Trim incidence [rad]; default ``model.condition["alpha_e"]``, else
        ``theta_e − condition["gamma_e"]``, else ``theta_e`` (level flight).

    Returns
    -------
    LinearModel
        With ``h`` appended to the states and the outputs; the integrator adds a zero root.
    """
    V0 = _cond(model, "V0", V0)
    theta_e = _cond(model, "theta_e", theta_e, default=0.0)
    if alpha_e is None:
        alpha_e = model.condition.get("alpha_e")
    if alpha_e is None:
        alpha_e = theta_e - float(model.condition.get("gamma_e", 0.0))
    alpha_e = float(alpha_e)
    if "h" in model.states:
        raise ModelError(None, "h", "the model already has the state h")
    Ue, We = V0 * math.cos(alpha_e), V0 * math.sin(alpha_e)
    st, ct = math.sin(theta_e), math.cos(theta_e)
    row = st * _u_row(model) - ct * _w_row(model, V0, alpha_e)
    row = (
        row + (Ue * ct + We * st) * np.eye(len(model.states))[_state(model, "theta", "add_height")]
    )
    cond = {**model.condition, "V0": V0, "theta_e": theta_e, "alpha_e": alpha_e}
    return _append_state(model, "h", row, condition=cond)


def add_gamma(
    model: LinearModel, *, V0: float | None = None, alpha_e: float | None = None
) -> LinearModel:
    """Add the output ``gamma = theta − alpha`` [rad] (eq. 5.127); no new state.

    Works with the state ``alpha`` or ``w`` (then ``α = (cos αe w − sin αe u)/V0``, with ``V0``
    [ft/s] and ``alpha_e`` [rad] defaulting to the model's condition).
    """
    if "gamma" in model.outputs:
        raise ModelError(None, "gamma", "the model already has the output gamma")
    if "alpha" in model.states:
        alpha = np.eye(len(model.states))[model.state_index("alpha")]
    else:
        V0 = _cond(model, "V0", V0)
        alpha = _alpha_row(model, V0, _cond(model, "alpha_e", alpha_e, default=0.0))
    theta = np.eye(len(model.states))[_state(model, "theta", "add_gamma")]
    return add_output(model, "gamma", theta - alpha, unit="rad")


def add_engine_lag(
    model: LinearModel,
    k_tau: float,
    T_tau: float,
    *,
    x_tau: float | None = None,
    z_tau: float | None = None,
    m_tau: float | None = None,
    thrust_input: str = "tau",
    throttle_input: str = "epsilon",
) -> LinearModel:
    """Add the first-order thrust state ``tau`` driven by throttle (eqs. 2.34, 5.130–5.133).

    ``τ̇ = (kτ/Tτ) ε − τ/Tτ``, i.e. ``τ/ε = kτ / (1 + s Tτ)``.

    Parameters
    ----------
    model : LinearModel
        If it has the input ``thrust_input`` (thrust perturbation [lbf], as the JSBSim side
        gives), that input's B and D columns are the thrust derivatives and the input is
        replaced, in place, by ``throttle_input``. Otherwise ``x_tau, z_tau, m_tau`` are
        required and ``throttle_input`` is appended.
    k_tau : float
        Steady-state thrust per unit throttle [lbf].
    T_tau : float
        Engine time constant [s], positive.
    x_tau, z_tau, m_tau : float, optional
        Accelerations per unit thrust along body x and z [ft/(s²·lbf)] and in pitch
        [rad/(s²·lbf)]: ``cos κ / m``, ``−sin κ / m``, ``z_T / I_y``.
    thrust_input, throttle_input : str
        Names of the thrust input (if present) and of the new throttle input.

    Returns
    -------
    LinearModel
        With state ``tau`` appended and output ``tau`` appended.
    """
    if not T_tau > 0:
        raise ModelError(None, "T_tau", f"engine time constant must be positive, got {T_tau}")
    if "tau" in model.states:
        raise ModelError(None, "tau", "the model already has the state tau")
    n = len(model.states)
    A0, C0 = model.A, model.C
    B0, D0, inputs, j, taken = _swap_input(model, thrust_input, throttle_input)
    if taken is not None:
        col_a, col_c = taken
    else:
        missing = [
            k for k, v in (("x_tau", x_tau), ("z_tau", z_tau), ("m_tau", m_tau)) if v is None
        ]
        if missing:
            raise ModelError(
                None,
                ", ".join(missing),
                f"the model has no input "
                f"{thrust_input!r} to take thrust derivatives from; give x_tau, "
                f"z_tau and m_tau (inputs: {', '.join(model.inputs)})",
            )
        col_a = np.zeros(n)
        col_a[_state(model, "u", "add_engine_lag")] = x_tau
        col_a[_state(model, "q", "add_engine_lag")] = m_tau
        if "w" in model.states:
            col_a[model.state_index("w")] = z_tau
        else:  # α̇ = (cos αe ẇ − sin αe u̇)/V0
            V0 = _cond(model, "V0", None)
            ae = float(model.condition.get("alpha_e", 0.0))
            col_a[_state(model, "alpha", "add_engine_lag")] = (
                math.cos(ae) * z_tau - math.sin(ae) * x_tau
            ) / V0
        col_c = np.zeros(len(model.outputs))
        if "az" in model.outputs:  # a_z = ẇ − Ue q + g sin θe θ picks up z_tau τ through ẇ
            col_c[model.output_index("az")] = z_tau
    A = np.zeros((n + 1, n + 1))
    A[:n, :n], A[:n, n], A[n, n] = A0, col_a, -1.0 / T_tau
    B = np.insert(np.vstack([B0, np.zeros((1, B0.shape[1]))]), j, 0.0, axis=1)
    B[n, j] = k_tau / T_tau
    C = np.vstack([np.column_stack([C0, col_c]), np.eye(n + 1)[n]])
    D = np.insert(np.vstack([D0, np.zeros((1, D0.shape[1]))]), j, 0.0, axis=1)
    inputs.insert(j, throttle_input)
    return _new(
        model,
        A,
        B,
        C,
        D,
        states=[*model.states, "tau"],
        inputs=inputs,
        outputs=[*model.outputs, "tau"],
        units={"tau": "lbf", throttle_input: "1"},
        condition={**model.condition, "k_tau": float(k_tau), "T_tau": float(T_tau)},
    )


#: Airframe quantities an engine component may depend on, in the order of the columns of
#: ``E`` in :func:`add_engine_states`: body speeds, pitch rate (a propeller off the c.g. sees
#: ``u + q z_p``) and height.
ENGINE_DRIVERS: tuple[str, ...] = ("u", "w", "q", "h")


def add_engine_states(
    model: LinearModel,
    states: Sequence[str],
    A_e,
    B_e,
    E,
    K,
    c_tau,
    *,
    units: Mapping[str, str] | None = None,
    thrust_input: str = "tau",
    throttle_input: str = "epsilon",
    kind: str = "engine",
    K_rows: Sequence[str] = ("u", "w", "q"),
    direct=None,
) -> LinearModel:
    """Append a realised LTI engine (Cook §5.7.4) with its own states and the output ``tau``.

    The engine states ``x_e`` (propeller speed, manifold pressure, ...) obey

        ẋ_e = A_e x_e + B_e ε + E [u, w, q, h]ᵀ

    and act on the airframe through ``K``: ``[u̇, ẇ, q̇] += K x_e`` (or the rows ``K_rows``
    name: a 6-DoF model's ``u, v, w, p, q, r``, where the propeller's torque rolls and yaws
    it). The thrust output is
    ``τ = c_τ · x_e`` (the thrust change the engine states cause at fixed u, w, h; a model's
    speed and height dependence of thrust at fixed engine state is added to ``tau`` by the
    caller, as for the first-order lag).

    Parameters
    ----------
    model : LinearModel
        States must include ``u, w, q`` and, when ``E`` has a non-zero h column, ``h``. Its
        input ``thrust_input``, if present, is removed: the engine states replace it (its
        effect on the airframe is ``K``).
    states : sequence of str
        Names of the engine states (new).
    A_e : array_like, (n_e, n_e)
        Engine dynamics [1/s].
    B_e : array_like, (n_e,)
        Throttle column [state unit per unit throttle per s].
    E : array_like, (n_e, 4)
        Dependence on ``u, w`` [state unit/(ft/s)/s], ``q`` [state unit/(rad/s)/s] and ``h``
        [state unit/ft/s].
    K : array_like, (len(K_rows), n_e)
        ``u̇, ẇ`` [ft/s² per state unit] and ``q̇`` [rad/s² per state unit] rows (by default;
        in the order of ``K_rows``).
    c_tau : array_like, (n_e,)
        Thrust per unit of each engine state [lbf per state unit].
    units : mapping, optional
        Units of the engine states.
    thrust_input, throttle_input : str
        Name of the thrust input to remove and of the throttle input to append.
    kind : str
        Recorded as ``condition["engine_model"]``.
    K_rows : sequence of str
        The states whose rows ``K`` adds to (default ``u, w, q``).
    direct : array_like, (len(K_rows),), optional
        Direct throttle terms of those rows [per unit throttle] (B entries; default none).

    Returns
    -------
    LinearModel
        States ``[*model.states, *states]``; inputs with ``thrust_input`` replaced by (or,
        without it, extended with) ``throttle_input``; outputs ``[*model.outputs, *states,
        "tau"]``.
    """
    names = list(states)
    ne = len(names)
    A_e = np.asarray(A_e, dtype=float).reshape(ne, ne)
    B_e = np.asarray(B_e, dtype=float).reshape(ne)
    E = np.asarray(E, dtype=float).reshape(ne, len(ENGINE_DRIVERS))
    K_rows = tuple(K_rows)
    K = np.asarray(K, dtype=float).reshape(len(K_rows), ne)
    c_tau = np.asarray(c_tau, dtype=float).reshape(ne)
    if "tau" in model.states or "tau" in model.outputs:
        raise ModelError(None, "tau", "the model already has a thrust state or output tau")
    _check_new(model, names, "state")
    n = len(model.states)
    A0, C0 = model.A, model.C
    B0, D0, inputs, j, _ = _swap_input(model, thrust_input, throttle_input)
    A = np.zeros((n + ne, n + ne))
    A[:n, :n] = A0
    for r, s in enumerate(K_rows):
        A[_state(model, s, "add_engine_states"), n:] = K[r]
    A[n:, n:] = A_e
    for c, s in enumerate(ENGINE_DRIVERS):
        if np.any(E[:, c]):
            A[n:, _state(model, s, f"an engine driven by {s}")] = E[:, c]
    B = np.insert(np.vstack([B0, np.zeros((ne, B0.shape[1]))]), j, 0.0, axis=1)
    B[n:, j] = B_e
    if direct is not None:
        for r, s in enumerate(K_rows):
            B[_state(model, s, "add_engine_states"), j] = float(np.ravel(direct)[r])
    C = np.vstack(
        [
            np.column_stack([C0, np.zeros((C0.shape[0], ne))]),
            np.eye(n + ne)[n:],
            np.concatenate([np.zeros(n), c_tau]),
        ]
    )
    D = np.insert(np.vstack([D0, np.zeros((ne + 1, D0.shape[1]))]), j, 0.0, axis=1)
    if "az" in model.outputs:  # a_z = ẇ − Ue q + g sin θe θ picks up K's ẇ row
        C[model.output_index("az"), n:] = K[K_rows.index("w")]
    inputs.insert(j, throttle_input)
    u = {**(units or {}), "tau": "lbf", throttle_input: "1"}
    return _new(
        model,
        A,
        B,
        C,
        D,
        states=[*model.states, *names],
        inputs=inputs,
        outputs=[*model.outputs, *names, "tau"],
        units=u,
        condition={**model.condition, "engine_model": kind},
    )


def _swap_input(model: LinearModel, thrust_input: str, throttle_input: str):
    """The engine's input in place of the thrust input: (B, D without the thrust input's
    columns, the other inputs, the index the throttle input takes, the removed (B, D) columns
    or ``None`` when the model has no thrust input: the throttle input then goes last).

    Raises
    ------
    ModelError
        The model already has the throttle input.
    """
    if throttle_input in model.inputs:
        raise ModelError(
            None, throttle_input, f"the model already has the input {throttle_input!r}"
        )
    B, D, inputs = model.B, model.D, list(model.inputs)
    if thrust_input not in inputs:
        return B, D, inputs, len(inputs), None
    j = inputs.index(thrust_input)
    taken = (B[:, j], D[:, j])
    inputs.pop(j)
    return np.delete(B, j, axis=1), np.delete(D, j, axis=1), inputs, j, taken


def series_input(
    model: LinearModel,
    input: str,
    component,
    *,
    new_input: str | None = None,
    unit: str | None = None,
) -> LinearModel:
    """Put a SISO LTI ``component`` in front of ``input``: ``input = component · new_input``.

    Parameters
    ----------
    model : LinearModel
    input : str
        The input the component drives (e.g. ``"eta"`` behind an actuator).
    component : control.StateSpace or control.TransferFunction
        SISO, proper (e.g. ``control.tf([1], [0.1, 1])``, a 0.1 s actuator lag).
    new_input : str, optional
        Name of the new input (the command); default the same name as ``input``.
    unit : str, optional
        Unit of the new input; default the unit of ``input``.

    Returns
    -------
    LinearModel
        The component's states are appended, named ``x_<input>_<k>``.
    """
    j = model.input_index(input)
    Ac, Bc, Cc, Dc = _siso(component, "component")
    nx, nc = len(model.states), Ac.shape[0]
    A0, B0, C0, D0 = model.A, model.B, model.C, model.D
    bj, dj = B0[:, [j]], D0[:, [j]]
    A = np.block([[A0, bj @ Cc], [np.zeros((nc, nx)), Ac]])
    B = np.vstack([B0, np.zeros((nc, B0.shape[1]))])
    B[:, j] = np.vstack([bj @ Dc, Bc])[:, 0]
    C = np.hstack([C0, dj @ Cc])
    D = D0.copy()
    D[:, j] = (dj @ Dc)[:, 0]
    new_input = new_input or input
    inputs = list(model.inputs)
    inputs[j] = new_input
    if len(set(inputs)) != len(inputs):
        raise ModelError(None, "new_input", f"input {new_input!r} already exists")
    states = [*model.states, *(f"x_{input}_{k + 1}" for k in range(nc))]
    _check_new(model, states[nx:], "state")
    units = {new_input: model.units.get(input, "") if unit is None else unit}
    return _new(model, A, B, C, D, states=states, inputs=inputs, units=units)


def series_output(
    model: LinearModel,
    output: str,
    component,
    *,
    new_output: str | None = None,
    unit: str | None = None,
) -> LinearModel:
    """Pass ``output`` through a SISO LTI ``component`` (a sensor, a filter).

    Parameters
    ----------
    model : LinearModel
    output : str
        The output fed to the component.
    component : control.StateSpace or control.TransferFunction
        SISO, proper.
    new_output : str, optional
        Name of the component's output, which replaces ``output`` in place; default the same
        name.
    unit : str, optional
        Unit of the new output; default the unit of ``output``.

    Returns
    -------
    LinearModel
        The component's states are appended, named ``x_<output>_<k>``.
    """
    i = model.output_index(output)
    Ac, Bc, Cc, Dc = _siso(component, "component")
    nx, nc = len(model.states), Ac.shape[0]
    A0, B0, C0, D0 = model.A, model.B, model.C, model.D
    ci, di = C0[[i]], D0[[i]]
    A = np.block([[A0, np.zeros((nx, nc))], [Bc @ ci, Ac]])
    B = np.vstack([B0, Bc @ di])
    C = np.hstack([C0, np.zeros((C0.shape[0], nc))])
    C[i] = np.hstack([Dc @ ci, Cc])[0]
    D = D0.copy()
    D[i] = (Dc @ di)[0]
    new_output = new_output or output
    outputs = list(model.outputs)
    outputs[i] = new_output
    if len(set(outputs)) != len(outputs):
        raise ModelError(None, "new_output", f"output {new_output!r} already exists")
    states = [*model.states, *(f"x_{output}_{k + 1}" for k in range(nc))]
    _check_new(model, states[nx:], "state")
    units = {new_output: model.units.get(output, "") if unit is None else unit}
    return _new(model, A, B, C, D, states=states, outputs=outputs, units=units)


def add_output(model: LinearModel, name: str, c_row, d_row=None, unit: str = "") -> LinearModel:
    """Add the output ``name = c_row · x + d_row · u``.

    Parameters
    ----------
    model : LinearModel
    name : str
        New output name (must not exist).
    c_row : sequence of float or mapping of state name to float
        Coefficients of the states (missing states are 0 in the mapping form).
    d_row : sequence of float or mapping of input name to float, optional
        Feed-through coefficients; default zeros.
    unit : str
        Unit of the output; default the standard channel unit, if any.
    """
    if name in model.outputs:
        raise ModelError(None, name, f"the model already has the output {name!r}")
    c = _row(c_row, model.states, "state", "c_row")
    d = _row(
        np.zeros(len(model.inputs)) if d_row is None else d_row, model.inputs, "input", "d_row"
    )
    units = {name: unit} if unit else {}
    return _new(
        model,
        model.A,
        model.B,
        np.vstack([model.C, c]),
        np.vstack([model.D, d]),
        outputs=[*model.outputs, name],
        units=units,
    )


# -- helpers ----------------------------------------------------------------------------------
def _new(
    model: LinearModel,
    A,
    B,
    C,
    D,
    *,
    states: Sequence[str] | None = None,
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
    units: Mapping[str, str] | None = None,
    condition=None,
) -> LinearModel:
    """A new model with the old one's name, units and condition carried over."""
    new = LinearModel.from_matrices(
        A,
        B,
        C,
        D,
        states=model.states if states is None else states,
        inputs=model.inputs if inputs is None else inputs,
        outputs=model.outputs if outputs is None else outputs,
        units=units,
        name=model.name,
        condition=model.condition if condition is None else condition,
    )
    # keep the user's units for existing names, then the new names' units
    merged = {
        **new.units,
        **{k: v for k, v in model.units.items() if k in new.units},
        **(units or {}),
    }
    return new.replace(units=merged)


def _append_state(model: LinearModel, name: str, row, *, condition=None) -> LinearModel:
    """Append a state ``name`` with ``ẋ_name = row · x`` (driven by no input) and its output."""
    n = len(model.states)
    A = np.zeros((n + 1, n + 1))
    A[:n, :n], A[n, :n] = model.A, row
    B = np.vstack([model.B, np.zeros((1, len(model.inputs)))])
    C = np.vstack([np.column_stack([model.C, np.zeros(len(model.outputs))]), np.eye(n + 1)[n]])
    D = np.vstack([model.D, np.zeros((1, len(model.inputs)))])
    outputs = [*model.outputs, name]
    if name in model.outputs:
        raise ModelError(None, name, f"the model already has an output {name!r}")
    return _new(
        model, A, B, C, D, states=[*model.states, name], outputs=outputs, condition=condition
    )


def _cond(model: LinearModel, key: str, value, default=None) -> float:
    """An explicit value, else ``model.condition[key]``, else ``default``, else an error."""
    if value is None:
        value = model.condition.get(key, default)
    if value is None:
        raise ModelError(
            None,
            key,
            f"{key} is neither given nor in the model's condition "
            f"(condition has: {', '.join(model.condition) or 'nothing'}); "
            f"pass {key}=...",
        )
    return float(value)


def _state(model: LinearModel, name: str, what: str) -> int:
    if name not in model.states:
        raise ModelError(
            None, name, f"{what} needs the state {name!r}; the model has {', '.join(model.states)}"
        )
    return model.state_index(name)


def _u_row(model: LinearModel) -> np.ndarray:
    """u as a row over the model's states (zeros if the model has no u)."""
    e = np.zeros(len(model.states))
    if "u" in model.states:
        e[model.state_index("u")] = 1.0
    return e


def _w_row(model: LinearModel, V0: float, alpha_e: float) -> np.ndarray:
    """w [ft/s] as a row over the model's states (state w, or w from α and u)."""
    n = len(model.states)
    if "w" in model.states:
        return np.eye(n)[model.state_index("w")]
    ia = _state(model, "alpha", "a w or alpha state")
    # α = (cos αe w − sin αe u)/V0  ⇒  w = (V0 α + sin αe u)/cos αe
    row = np.eye(n)[ia] * V0 / math.cos(alpha_e)
    if alpha_e:
        row[_state(model, "u", "alpha with alpha_e ≠ 0")] += math.tan(alpha_e)
    return row


def _alpha_row(model: LinearModel, V0: float, alpha_e: float) -> np.ndarray:
    """alpha [rad] as a row over the model's states with the state w."""
    row = np.eye(len(model.states))[_state(model, "w", "alpha")] * math.cos(alpha_e) / V0
    if alpha_e:
        row[_state(model, "u", "alpha with alpha_e ≠ 0")] -= math.sin(alpha_e) / V0
    return row


def _is_state_row(model: LinearModel, output: str, state: str) -> bool:
    i, k = model.output_index(output), model.state_index(state)
    return bool(np.array_equal(model.C[i], np.eye(len(model.states))[k]) and not np.any(model.D[i]))


def _siso(component, what: str):
    import control  # only here: python-control is slow to import

    if isinstance(component, control.TransferFunction):
        component = control.tf2ss(component)
    if not isinstance(component, control.StateSpace):
        raise ModelError(
            None,
            what,
            f"expected a python-control StateSpace or "
            f"TransferFunction, got {type(component).__name__}",
        )
    if component.ninputs != 1 or component.noutputs != 1:
        raise ModelError(
            None,
            what,
            f"the component must be SISO, got "
            f"{component.noutputs} outputs x {component.ninputs} inputs",
        )
    if not component.isctime():
        raise ModelError(None, what, "the component must be continuous-time")
    return (
        np.array(component.A, dtype=float).reshape(component.nstates, component.nstates),
        np.array(component.B, dtype=float).reshape(component.nstates, 1),
        np.array(component.C, dtype=float).reshape(1, component.nstates),
        np.array(component.D, dtype=float).reshape(1, 1),
    )


def _check_new(model: LinearModel, names: Sequence[str], kind: str) -> None:
    clash = [n for n in names if n in model.states]
    if clash:
        raise ModelError(
            None,
            kind,
            f"{kind} names {clash} already exist; the same component is already in series there",
        )


def _row(value, names: Sequence[str], kind: str, key: str) -> np.ndarray:
    if isinstance(value, Mapping):
        row = np.zeros(len(names))
        for k, v in value.items():
            if k not in names:
                raise ModelError(None, key, unknown(kind, k, names))
            row[list(names).index(k)] = float(v)
        return row
    row = np.asarray(value, dtype=float).reshape(-1)
    if row.size != len(names):
        raise ModelError(
            None, key, f"expected {len(names)} coefficients ({', '.join(names)}), got {row.size}"
        )
    return row
