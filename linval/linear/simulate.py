"""Simulating a linear model on a time grid: exact zero-order-hold discretisation.

The model is discretised once per sample interval ``dt`` with the matrix exponential of the
block matrix ``[[A, B], [0, 0]] dt`` (Van Loan), which is exact for inputs held constant over
each step — the way JSBSim holds a command over a frame. Sample ``k`` is at ``t_k = t_0 + k dt``
and the input applied over ``[t_k, t_{k+1})`` is ``u_k``::

    x_{k+1} = Ad x_k + Bd u_k,        y_k = C x_k + D u_k

Being exact, the discretisation adds no error of its own (tested against a tightly integrated
continuous solution), so any difference from JSBSim is JSBSim's integration error or
nonlinearity.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import scipy.linalg

from linval.errors import LinvalError
from linval.linear.model import LinearModel
from linval.response import Response, within

#: Eigenvector matrices worse conditioned than this make the modal (per-eigenvalue filter) path
#: lose digits; the plain state recursion is used instead.
MODAL_COND_MAX = 1e8
#: Inputs that change value at most this many times (steps, pulses, doublets, 3-2-1-1s) are
#: simulated by superposing shifted step responses, computed once per input and reused:
#: a few vector additions instead of a recursion over every sample, many times cheaper.
#: Denser inputs (sweeps, multisines) take the recursion.
MAX_SUPERPOSED_CHANGES = 32


class DiscreteSimulator:
    """A linear model discretised exactly (zero-order hold) at one sample interval.

    Parameters
    ----------
    model : LinearModel
        The continuous model.
    dt : float
        Sample interval [s].
    """

    def __init__(self, model: LinearModel, dt: float):
        if not dt > 0:
            raise LinvalError(f"sample interval must be positive, got {dt!r}")
        self.model = model
        self.dt = float(dt)
        A, B = model.A, model.B
        nx, nu = B.shape
        block = np.zeros((nx + nu, nx + nu))
        block[:nx, :nx] = A * dt
        block[:nx, nx:] = B * dt
        phi = scipy.linalg.expm(block)
        self.Ad = phi[:nx, :nx]
        self.Bd = phi[:nx, nx:]
        self.C = model.C
        self.D = model.D
        # Modal form: Ad = V Λ V⁻¹, so each mode is a scalar first-order recursion, run in
        # blocks as matrix products (:func:`first_order_recursion`) — much faster than a
        # Python loop over samples.
        lam, V = np.linalg.eig(self.Ad)
        self._modal = bool(np.linalg.cond(V) < MODAL_COND_MAX) if nx else False
        if self._modal:
            self._lam, self._V = lam, V
            self._Vinv = np.linalg.inv(V)
        self._steps: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def run(self, u: np.ndarray, x0: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Simulate from state ``x0`` (default zero) with inputs ``u`` of shape (nu, n).

        From the trim (``x0`` zero) an input that changes value only a few times
        (:data:`MAX_SUPERPOSED_CHANGES`) is the sum of shifted, scaled unit-step responses,
        which are computed once per input and kept; the result equals the recursion's to
        round-off (``tests/test_simulate.py``).

        Returns
        -------
        y : ndarray, shape (ny, n)
            Outputs at the sample times.
        x : ndarray, shape (nx, n)
            States at the sample times.
        """
        u = np.atleast_2d(np.asarray(u, dtype=float))
        if x0 is None or not np.any(x0):
            changes, where = _changes(u)
            if len(where[0]) <= MAX_SUPERPOSED_CHANGES:
                return self._superpose(changes, where, u.shape[1])
        return self._recursion(u, x0)

    def outputs(
        self,
        u: np.ndarray,
        every: int = 1,
        lead: tuple[int, ...] = (),
        x0: np.ndarray | None = None,
    ) -> np.ndarray:
        """The outputs of :meth:`run` at samples ``0, every, 2·every, …`` only; rows ``lead``
        one sample later (the last sample held).

        What a validation keeps of a flight simulated at JSBSim's step and recorded every
        ``every`` steps. A few-change input (:data:`MAX_SUPERPOSED_CHANGES`) superposes its
        shifted step responses at the kept samples alone, with the same additions in the same
        order as :meth:`run` makes at those samples: the values are the same bits, without the
        states and the samples that are thrown away.
        """
        u = np.atleast_2d(np.asarray(u, dtype=float))
        n = u.shape[1]
        rec = np.arange(0, n, every)
        changes, where = _changes(u)
        if len(where[0]) > MAX_SUPERPOSED_CHANGES or (x0 is not None and np.any(x0)):
            y = self._recursion(u, x0)[0]
            return _lead_rows(y, lead)[:, rec]
        ny, m = self.C.shape[0], rec.size
        y = np.zeros((ny, m))
        lead = [i for i in lead if 0 <= i < ny]
        led = np.zeros((len(lead), m))
        shifted = np.minimum(rec + 1, n - 1)  # the fine sample a lead row reads
        for j, k in zip(*where, strict=True):
            ys, _ = self.step_response(j, n)
            du = changes[j, k]
            r0 = -(-k // every)  # the first kept sample at or after the change
            y[:, r0:] += du * ys[:, r0 * every - k : n - k : every]
            if lead:
                r1 = int(np.searchsorted(shifted, k))
                led[:, r1:] += du * ys[lead][:, shifted[r1:] - k]
        if lead:
            y[lead] = led
        return y

    def step_response(self, j: int, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Outputs (ny, ≥n) and states (nx, ≥n) for a unit step of input ``j`` at sample 0."""
        have = self._steps.get(j)
        if have is None or have[0].shape[1] < n:
            ones = np.zeros((self.Bd.shape[1], n))
            ones[j] = 1.0
            self._steps[j] = self._recursion(ones, None)
        return self._steps[j]

    def _superpose(self, changes: np.ndarray, where, n: int) -> tuple[np.ndarray, np.ndarray]:
        y = np.zeros((self.C.shape[0], n))
        x = np.zeros((self.Ad.shape[0], n))
        for j, k in zip(*where, strict=True):
            ys, xs = self.step_response(int(j), n)
            du = changes[j, k]
            y[:, k:] += du * ys[:, : n - k]
            x[:, k:] += du * xs[:, : n - k]
        return y, x

    def _recursion(self, u: np.ndarray, x0: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        nx = self.Ad.shape[0]
        n = u.shape[1]
        x0 = np.zeros(nx) if x0 is None else np.asarray(x0, dtype=float)
        if self._modal:
            # Products with these small matrices are written as broadcasts: BLAS's complex
            # kernels, for a 5×5 by 5×n product, cost many times the filtering itself.
            drive = _small_matmul(self._Vinv @ self.Bd, u)  # (nx, n) complex
            z0 = self._Vinv @ x0
            x = np.zeros((nx, n))
            for i, lam in enumerate(self._lam):
                # z_{k+1} = λ z_k + drive_k, z_0 given  ⇔  z_k = λ^k z_0 + Σ_{j<k} λ^{k-1-j} drive_j
                zi = first_order_recursion(lam, drive[i])
                if z0[i] != 0:  # the free part; skipped from the trim (x0 = 0, the usual case)
                    zi = zi + z0[i] * lam ** np.arange(n)
                v = self._V[:, i]
                x += v.real[:, None] * zi.real - v.imag[:, None] * zi.imag
        else:
            x = np.empty((nx, n))
            xk = x0
            for k in range(n):
                x[:, k] = xk
                xk = self.Ad @ xk + self.Bd @ u[:, k]
        y = _small_matmul(self.C, x) + _small_matmul(self.D, u)
        return y, x


#: Block length of :func:`first_order_recursion`.
_BLOCK = 64


def first_order_recursion(lam: complex, drive: np.ndarray) -> np.ndarray:
    """``z`` with ``z_0 = 0`` and ``z_{k+1} = λ z_k + drive_k`` for ``k = 0 … n−2``.

    The same sequence as ``scipy.signal.lfilter([0, 1], [1, -λ], drive)`` (to rounding),
    without importing scipy.signal (about a second). The samples are cut into blocks of
    :data:`_BLOCK`; inside a block ``z_{bL+m} = λ^m z_{bL} + Σ_{j<m} λ^{m−1−j} drive_{bL+j}``
    is one product with a lower-triangular Toeplitz matrix of powers of λ, and the block
    starts ``z_{bL}`` are carried by a loop over the blocks. Every power used is ``λ^m`` with
    ``0 ≤ m ≤ L``, so stable and mildly unstable modes keep their digits.
    """
    drive = np.asarray(drive)
    n = drive.shape[0]
    if n == 0:
        return np.zeros(0, dtype=np.result_type(drive, lam))
    L = _BLOCK
    nb = -(-n // L)
    d = np.zeros(nb * L, dtype=np.result_type(drive, lam))
    d[:n] = drive
    d = d.reshape(nb, L)
    m = np.arange(L)
    powers = lam ** np.arange(L + 1)  # λ^0 … λ^L
    # T[m, j] = λ^(m-1-j) for j < m: the within-block response at m to drive j
    diff = m[:, None] - 1 - m[None, :]
    T = np.where(diff >= 0, powers[np.clip(diff, 0, L)], 0.0)
    partial = d @ T.T  # (nb, L): the block's own drive, from a zero start
    # each block's start: z_{(b+1)L} = λ^L z_{bL} + Σ_j λ^(L-1-j) drive_{bL+j}
    tail = d @ powers[L - 1 - m]
    starts = np.empty(nb, dtype=partial.dtype)
    z = 0.0
    lam_L = powers[L]
    for b in range(nb):
        starts[b] = z
        z = lam_L * z + tail[b]
    out = partial + starts[:, None] * powers[:L][None, :]
    return out.reshape(-1)[:n]


def _changes(u: np.ndarray) -> tuple[np.ndarray, tuple[list[int], list[int]]]:
    """The steps of the inputs ``u`` (nu, n) from zero — ``np.diff(u, axis=1, prepend=0)``,
    the same bits — and where they are non-zero, as (input, sample) lists in ``np.nonzero``'s
    order, from the flat indices of the non-zero mask (``np.nonzero`` of a 2-D array is several
    times slower, a large share of a case's linear response)."""
    changes = u.copy()
    changes[:, 1:] -= u[:, :-1]
    rows, cols = divmod(np.flatnonzero(changes != 0.0), u.shape[1])
    return changes, (rows.tolist(), cols.tolist())


def _small_matmul(M: np.ndarray, X: np.ndarray) -> np.ndarray:
    """``M @ X`` for a small ``M`` and a long ``X``, as a sum of broadcast rows."""
    out = np.zeros((M.shape[0], X.shape[1]), dtype=np.result_type(M, X))
    for j in range(M.shape[1]):
        if np.any(M[:, j]):
            out += M[:, j, None] * X[j]
    return out


def _lead_rows(y: np.ndarray, lead: tuple[int, ...]) -> np.ndarray:
    """``y`` with rows ``lead`` moved one sample earlier (the last sample held)."""
    if not lead:
        return y
    y = y.copy()
    for i in lead:
        y[i, :-1] = y[i, 1:]
    return y


def input_matrix(model: LinearModel, inputs: Mapping[str, np.ndarray], n: int) -> np.ndarray:
    """Stack named input histories into the model's (nu, n) input array (missing = zero)."""
    unknown = set(inputs) - set(model.inputs)
    if unknown:
        raise LinvalError(
            f"model {model.name!r} has no input(s) {sorted(unknown)}; "
            f"its inputs are {list(model.inputs)}"
        )
    u = np.zeros((len(model.inputs), n))
    for i, name in enumerate(model.inputs):
        if name in inputs:
            u[i] = inputs[name]
    return u


def simulate(
    model: LinearModel,
    time: np.ndarray,
    inputs: Mapping[str, np.ndarray],
    *,
    x0: np.ndarray | None = None,
    simulator: DiscreteSimulator | None = None,
    source: str = "linear",
    every: int = 1,
    lead: tuple[str, ...] = (),
) -> Response:
    """Simulate ``model`` on a uniform time grid with zero-order-hold inputs.

    Parameters
    ----------
    model : LinearModel
        The continuous model.
    time : ndarray, shape (n,)
        Uniformly spaced sample times [s].
    inputs : mapping of str to ndarray
        Input histories by input name, each shape (n,), held over each step [input units].
    x0 : ndarray, optional
        Initial state perturbation (default zero: start at the trim).
    simulator : DiscreteSimulator, optional
        A simulator already discretised at this grid's interval (reused across cases).
    every : int
        Keep every ``every``-th sample (from the first): the model still runs on ``time``'s
        interval (:meth:`DiscreteSimulator.outputs`).
    lead : tuple of str
        Outputs read one sample later than the others (the last sample held): the thrust lag
        state in JSBSim's frame order (see :func:`linval.validation.validator.Validator`).

    Returns
    -------
    Response
        The outputs, followed by the inputs as recorded signals.
    """
    time = np.asarray(time, dtype=float)
    n = time.size
    dt = float(time[1] - time[0]) if n > 1 else 1.0
    if n > 2 and not within(np.diff(time), dt, 1e-12 + 1e-9 * abs(dt)):
        raise LinvalError("simulate needs a uniform time grid")
    if simulator is None or simulator.model is not model or abs(simulator.dt - dt) > 1e-12:
        simulator = DiscreteSimulator(model, dt)
    u = input_matrix(model, inputs, n)
    names = list(model.outputs)
    rows = tuple(names.index(c) for c in lead if c in names)
    y = simulator.outputs(u, every, rows, x0)
    extra = [i for i, name in enumerate(model.inputs) if name not in names]
    values = np.empty((y.shape[0] + len(extra), y.shape[1]))
    values[: y.shape[0]] = y
    if extra:
        values[y.shape[0] :] = u[extra, ::every]
        names += [model.inputs[i] for i in extra]
    units = tuple(model.units.get(nm, "") for nm in names)
    return Response(
        time[::every], values, tuple(names), units, source, {"model": model.name, "dt": dt}
    )
