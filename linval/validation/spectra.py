"""Frequency responses from time histories: the estimates of frequency-domain validation.

**Estimate.** For each input → output pair, :func:`estimate` gives the H1 estimate
``H = G_uy / G_uu`` and the coherence ``γ² = |G_uy|² / (G_uu G_yy)`` from Welch-averaged cross-
and auto-spectra (``scipy.signal.csd``, ``scipy.signal.welch``; Hann windows, 75 % overlap). The
input ``u`` is the surface (or throttle) JSBSim actually applied, as recorded. Each window is
half the record long, so that it resolves the band's low end (a Hann window's main lobe is ±2
bins wide: a short window smears a lightly damped resonance) while five overlapping windows
still average into a meaningful coherence. A *composite* of windows (CIFER's way: the shortest
window holding :data:`WINDOW_PERIODS` periods of each frequency, :func:`window_lengths`) is
available with ``composite=True``; on the sweeps linval flies it did not help — on a linear
model's own flight its error was larger, because the short windows hold the slow responses'
transients — so it is off by default (``test_single_window_beats_composite``). The spectra are
interpolated linearly between the Welch bins to the analysis frequencies
(:func:`analysis_grid`). A multisine is analysed at its own component frequencies, each whole
period after the first one averaging segment (:func:`estimate_multisine`). A sinestream is
analysed per frequency: a least-squares sine fit over each frequency's settled periods, and as
"coherence" the fraction of the output's power that the fitted sinusoid explains (1 for a
linear system in steady state; :func:`estimate_sinestream`). Each gives a
:class:`FrequencyEstimate`.

**Reference.** :func:`linear_frequency_response` is the linear model's frequency response from
python-control, of the model discretised with a zero-order hold at JSBSim's time step: that is
what the recorded input sequence drives (see :mod:`linval.nonlinear.fly`), and it keeps the
half-step delay of the hold (ω dt / 2, 1.2° at 10 rad/s and 1/240 s) out of the comparison.

Comparing the two, the cost and the validity band are :mod:`linval.validation.frequency`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from linval.errors import ConfigError
from linval.manoeuvres import (
    Multisine,
    Sinestream,
)

#: Number of log-spaced analysis frequencies (Tischler & Remple: about 20).
N_OMEGA = 20
#: Periods of an analysis frequency a Welch window must hold (fewer broadens the spectral
#: peak of the window beyond the spacing of the analysis grid).
WINDOW_PERIODS = 4.0
#: Welch overlap (fraction of a window); 75 % is the usual choice with Hann windows.
OVERLAP = 0.75


@dataclass(frozen=True, eq=False)
class FrequencyEstimate:
    """Frequency responses estimated from time histories, one row per output.

    Parameters
    ----------
    omega : ndarray, shape (n,)
        Analysis frequencies [rad/s].
    H : ndarray, shape (ny, n), complex
        Frequency response [output unit per input unit].
    coherence : ndarray, shape (ny, n)
        γ² [-].
    outputs : tuple of str
    input : str
    """

    omega: np.ndarray
    H: np.ndarray
    coherence: np.ndarray
    outputs: tuple[str, ...]
    input: str


# -- estimation -----------------------------------------------------------------------------------
def analysis_grid(band: Sequence[float], n: int = N_OMEGA) -> np.ndarray:
    """``n`` log-spaced frequencies spanning ``band`` [rad/s]."""
    lo, hi = float(band[0]), float(band[1])
    if not (0 < lo < hi and math.isfinite(hi)):
        raise ConfigError(None, "band", f"need 0 < low < high [rad/s], got {lo!r}, {hi!r}")
    if n < 2:
        raise ConfigError(None, "n_omega", f"need at least 2 frequencies, got {n}")
    return np.geomspace(lo, hi, int(n))


def window_lengths(omega: np.ndarray, n_samples: int, dt: float) -> np.ndarray:
    """Welch window length [samples] per analysis frequency: the shortest of a geometric ladder
    of lengths (factors of 2 down from half the record) that holds :data:`WINDOW_PERIODS`
    periods, or the longest of the ladder."""
    longest = max(8, n_samples // 2)
    ladder = [longest]
    while ladder[-1] // 2 >= 64:
        ladder.append(ladder[-1] // 2)
    ladder = np.array(sorted(ladder))
    need = WINDOW_PERIODS * 2 * np.pi / (np.asarray(omega) * dt)
    out = np.empty(len(omega), dtype=int)
    for i, m in enumerate(need):
        fits = ladder[ladder >= m]
        out[i] = fits[0] if fits.size else ladder[-1]
    return out


def estimate(
    time: np.ndarray, u: np.ndarray, y: np.ndarray, omega: np.ndarray, *, composite: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """H1 frequency response and coherence of ``y`` against ``u`` at ``omega``.

    Parameters
    ----------
    time : ndarray, shape (n,)
        Uniform sample times [s].
    u : ndarray, shape (n,)
        Input [input unit].
    y : ndarray, shape (ny, n) or (n,)
        Outputs [their units].
    omega : ndarray, shape (m,)
        Analysis frequencies [rad/s].
    composite : bool
        Choose the Welch window per frequency; by default one window, half the record.

    Returns
    -------
    H : ndarray, shape (ny, m), complex
    coherence : ndarray, shape (ny, m)
    """
    from scipy.signal import csd, welch

    y2 = np.atleast_2d(np.asarray(y, dtype=float))
    u = np.asarray(u, dtype=float)
    dt = float(time[1] - time[0])
    fs = 1.0 / dt
    f = np.asarray(omega) / (2 * np.pi)
    n = u.size
    lengths = window_lengths(omega, n, dt)
    if not composite:
        lengths[:] = lengths.max()
    H = np.empty((y2.shape[0], len(omega)), dtype=complex)
    coh = np.empty((y2.shape[0], len(omega)))
    for m in np.unique(lengths):
        sel = lengths == m
        kw = {
            "fs": fs,
            "window": "hann",
            "nperseg": int(m),
            "noverlap": int(OVERLAP * m),
            "detrend": "linear",
        }
        fb, guu = welch(u, **kw)
        _, gyy = welch(y2, axis=-1, **kw)
        _, guy = csd(u[None, :], y2, axis=-1, **kw)
        # interpolate the spectra (not their ratio) between bins
        iu = np.interp(f[sel], fb, guu)
        for j in range(y2.shape[0]):
            iuy = np.interp(f[sel], fb, guy[j].real) + 1j * np.interp(f[sel], fb, guy[j].imag)
            iyy = np.interp(f[sel], fb, gyy[j])
            H[j, sel] = iuy / iu
            with np.errstate(invalid="ignore", divide="ignore"):
                coh[j, sel] = np.clip(np.abs(iuy) ** 2 / (iu * iyy), 0.0, 1.0)
    return H, np.nan_to_num(coh)


def estimate_sinestream(
    time: np.ndarray, u: np.ndarray, y: np.ndarray, signal: Sinestream
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-frequency sine fits over each settled segment of a sinestream.

    Returns ``omega`` [rad/s], ``H`` (ny, m) complex and the explained-power fraction
    (ny, m) [-] (1 for a linear system in steady state).
    """
    y2 = np.atleast_2d(np.asarray(y, dtype=float))
    segs = signal.segments()
    om = np.array([s[0] for s in segs])
    H = np.empty((y2.shape[0], len(segs)), dtype=complex)
    coh = np.empty((y2.shape[0], len(segs)))
    for i, (w, t0, t1) in enumerate(segs):
        sel = (time >= t0) & (time < t1)
        t = time[sel] - t0
        # columns: sin, cos, mean, linear trend (the slow drift of θ and h)
        X = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t), t])
        cu = np.linalg.lstsq(X, u[sel], rcond=None)[0]
        cy = np.linalg.lstsq(X, y2[:, sel].T, rcond=None)[0]
        # a·sin ωt + b·cos ωt = Im[(a + j b) e^{jωt}]: the phasor is a + j b
        U = cu[0] + 1j * cu[1]
        Y = cy[0] + 1j * cy[1]
        H[:, i] = Y / U
        resid = y2[:, sel] - (X[:, 2:] @ cy[2:]).T
        fitted = (X[:, :2] @ cy[:2]).T
        with np.errstate(invalid="ignore", divide="ignore"):
            coh[:, i] = np.sum(fitted**2, axis=1) / np.sum(resid**2, axis=1)
    return om, H, np.clip(np.nan_to_num(coh), 0.0, 1.0)


def estimate_multisine(
    time: np.ndarray, u: np.ndarray, y: np.ndarray, signal: Multisine
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """H1 estimate and coherence of a multisine at its own component frequencies.

    Each whole period after the first (which holds the fade-in and the transient) and before
    the fade-out is one averaging segment: the components' phasors are fitted by least squares
    (with a mean and a trend for the slow drift of θ and h), then ``H = Σ Ū_k Y_k / Σ |U_k|²``
    and ``γ² = |Σ Ū_k Y_k|² / (Σ |U_k|² Σ |Y_k|²)`` over the periods k (1 for a linear system
    in periodic steady state). Returns ``omega`` [rad/s], ``H`` (ny, m), ``γ²`` (ny, m).
    """
    y2 = np.atleast_2d(np.asarray(y, dtype=float))
    om = signal.omegas
    P = signal.period
    last = signal.start + signal.duration - signal.fade
    edges = [
        signal.start + k * P for k in range(1, 10_000) if signal.start + (k + 1) * P <= last + 1e-9
    ]
    if not edges:
        raise ConfigError(
            None,
            "duration",
            f"a multisine needs at least two whole periods ({2 * P:g} s) to be analysed",
        )
    suu = np.zeros(om.size)
    syy = np.zeros((y2.shape[0], om.size))
    suy = np.zeros((y2.shape[0], om.size), dtype=complex)
    for t0 in edges:
        sel = (time >= t0) & (time < t0 + P)
        t = time[sel] - t0
        X = np.column_stack([np.sin(np.outer(t, om)), np.cos(np.outer(t, om)), np.ones_like(t), t])
        cu = np.linalg.lstsq(X, u[sel], rcond=None)[0]
        cy = np.linalg.lstsq(X, y2[:, sel].T, rcond=None)[0]
        m = om.size
        U = cu[:m] + 1j * cu[m : 2 * m]
        Y = (cy[:m] + 1j * cy[m : 2 * m]).T
        suu += np.abs(U) ** 2
        syy += np.abs(Y) ** 2
        suy += np.conj(U) * Y
    with np.errstate(invalid="ignore", divide="ignore"):
        coh = np.abs(suy) ** 2 / (suu * syy)
    return om.copy(), suy / suu, np.clip(np.nan_to_num(coh), 0.0, 1.0)


def linear_frequency_response(
    model, input: str, outputs: Sequence[str], omega: np.ndarray, dt: float | None = None
) -> np.ndarray:
    """The linear model's frequency response, shape (len(outputs), len(omega)), complex.

    Parameters
    ----------
    model : LinearModel
    input : str
        Canonical input name.
    outputs : sequence of str
    omega : ndarray
        [rad/s]
    dt : float, optional
        Discretise with a zero-order hold at this step first [s] (what a sampled input drives).
    """
    import control

    sys = model.ss
    if dt:
        sys = control.sample_system(sys, dt, method="zoh")
    j = model.input_index(input)
    rows = [model.output_index(o) for o in outputs]
    resp = control.frequency_response(sys, np.asarray(omega, dtype=float))
    H = np.asarray(resp.complex)
    if H.ndim == 1:  # SISO systems drop the channel axes
        H = H[None, None, :]
    return H[rows, j, :]
