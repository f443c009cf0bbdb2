"""Input signals as pure functions of time, shared by the nonlinear and the linear side.

A :class:`Signal` maps a time array [s] to input values in the input's physical unit
(elevator ``eta``, aileron ``xi`` and rudder ``zeta`` in rad, throttle ``epsilon``
normalised). Signals compose: ``a + b``, ``k * a``, ``a.delayed(t0)``. A :class:`Manoeuvre`
names which input each signal drives and for how long to fly.

Sampling convention (zero-order hold): the value a flight applies over the step
``[t_k, t_k + dt)`` is ``signal(t_k)``. Edges therefore fall on the first sample at or after the
nominal switching time; choose switching times on the sample grid for exact agreement.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from linval.errors import ConfigError, unknown

#: Canonical input names, their aliases and units.
INPUTS: dict[str, str] = {"eta": "rad", "epsilon": "1", "xi": "rad", "zeta": "rad"}
INPUT_ALIASES: dict[str, str] = {
    "eta": "eta",
    "elevator": "eta",
    "de": "eta",
    "epsilon": "epsilon",
    "throttle": "epsilon",
    "thrust": "epsilon",
    "xi": "xi",
    "aileron": "xi",
    "da": "xi",
    "zeta": "zeta",
    "rudder": "zeta",
    "dr": "zeta",
}


def canonical_input(name: str) -> str:
    """Map ``elevator``/``throttle``/``aileron``/``rudder`` (or ``eta``/``epsilon``/``xi``/
    ``zeta``) to the canonical input name."""
    try:
        return INPUT_ALIASES[name.lower()]
    except KeyError:
        raise ConfigError(None, "input", unknown("input", name, INPUT_ALIASES)) from None


class Signal:
    """Base class: a scalar input as a function of time."""

    def __call__(self, t) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    @property
    def end(self) -> float:
        """Time after which the signal stays constant [s]."""
        return 0.0

    def __add__(self, other: Signal) -> Signal:
        return Sum((self, other))

    def __mul__(self, k: float) -> Signal:
        return Scaled(self, float(k))

    __rmul__ = __mul__

    def __neg__(self) -> Signal:
        return Scaled(self, -1.0)

    def delayed(self, t0: float) -> Signal:
        """The same signal, ``t0`` seconds later."""
        return Delayed(self, float(t0))


def _t(t) -> np.ndarray:
    return np.asarray(t, dtype=float)


@dataclass(frozen=True)
class Step(Signal):
    """``amplitude`` from ``start`` on [unit of the input; s]."""

    amplitude: float
    start: float = 1.0

    def __call__(self, t):
        return np.where(_t(t) >= self.start, self.amplitude, 0.0)

    @property
    def end(self):
        return self.start


@dataclass(frozen=True)
class Pulse(Signal):
    """``amplitude`` for ``width`` seconds from ``start``."""

    amplitude: float
    start: float = 1.0
    width: float = 1.0

    def __call__(self, t):
        t = _t(t)
        return np.where((t >= self.start) & (t < self.start + self.width), self.amplitude, 0.0)

    @property
    def end(self):
        return self.start + self.width


@dataclass(frozen=True)
class Doublet(Signal):
    """``+amplitude`` for ``width`` s, then ``-amplitude`` for ``width`` s, from ``start``."""

    amplitude: float
    start: float = 1.0
    width: float = 1.0

    def __call__(self, t):
        t = _t(t)
        a, s, w = self.amplitude, self.start, self.width
        return np.where((t >= s) & (t < s + w), a, 0.0) + np.where(
            (t >= s + w) & (t < s + 2 * w), -a, 0.0
        )

    @property
    def end(self):
        return self.start + 2 * self.width


@dataclass(frozen=True)
class ThreeTwoOneOne(Signal):
    """The 3-2-1-1 multistep: +a for 3Δ, −a for 2Δ, +a for Δ, −a for Δ (Δ = ``unit``)."""

    amplitude: float
    start: float = 1.0
    unit: float = 0.5

    def __call__(self, t):
        t = _t(t)
        out = np.zeros_like(t)
        edge = self.start
        for n, sign in ((3, 1.0), (2, -1.0), (1, 1.0), (1, -1.0)):
            nxt = edge + n * self.unit
            out = out + np.where((t >= edge) & (t < nxt), sign * self.amplitude, 0.0)
            edge = nxt
        return out

    @property
    def end(self):
        return self.start + 7 * self.unit


@dataclass(frozen=True)
class Ramp(Signal):
    """Linear rise from 0 at ``start`` to ``amplitude`` after ``duration`` s, then held."""

    amplitude: float
    start: float = 1.0
    duration: float = 1.0

    def __call__(self, t):
        t = _t(t)
        frac = np.clip((t - self.start) / self.duration, 0.0, 1.0)
        return self.amplitude * frac

    @property
    def end(self):
        return self.start + self.duration


@dataclass(frozen=True, eq=False)
class TimeSeries(Signal):
    """A user-given time series, linearly interpolated, held at its ends.

    Parameters
    ----------
    times : array_like
        Strictly increasing sample times [s].
    values : array_like
        Input values at those times [unit of the input].
    """

    times: tuple[float, ...]
    values: tuple[float, ...]

    def __post_init__(self):
        t = np.asarray(self.times, dtype=float)
        v = np.asarray(self.values, dtype=float)
        if t.ndim != 1 or t.shape != v.shape or t.size < 2:
            raise ConfigError(None, "times/values", "need two 1-D arrays of equal length >= 2")
        if np.any(np.diff(t) <= 0):
            raise ConfigError(None, "times", "sample times must be strictly increasing")
        object.__setattr__(self, "times", tuple(t.tolist()))
        object.__setattr__(self, "values", tuple(v.tolist()))

    def __call__(self, t):
        return np.interp(_t(t), self.times, self.values)

    @property
    def end(self):
        return self.times[-1]


@dataclass(frozen=True)
class Sum(Signal):
    """The sum of several signals."""

    terms: tuple[Signal, ...]

    def __call__(self, t):
        return sum((s(t) for s in self.terms), np.zeros_like(_t(t)))

    @property
    def end(self):
        return max(s.end for s in self.terms)


@dataclass(frozen=True)
class Scaled(Signal):
    """``gain`` times a signal."""

    signal: Signal
    gain: float

    def __call__(self, t):
        return self.gain * self.signal(t)

    @property
    def end(self):
        return self.signal.end


@dataclass(frozen=True)
class Delayed(Signal):
    """A signal shifted later by ``delay`` seconds."""

    signal: Signal
    delay: float

    def __call__(self, t):
        return self.signal(_t(t) - self.delay)

    @property
    def end(self):
        return self.signal.end + self.delay


#: Shape name -> (class, name of its duration parameter, default duration [s]).
SHAPES: dict[str, tuple[type, str, float]] = {
    "step": (Step, "", 0.0),
    "pulse": (Pulse, "width", 1.0),
    "doublet": (Doublet, "width", 1.0),
    "3211": (ThreeTwoOneOne, "unit", 0.5),
    "ramp": (Ramp, "duration", 2.0),
}
SHAPE_ALIASES = {"3-2-1-1": "3211", "multistep": "3211"}


def make_signal(
    shape: str, amplitude: float, start: float = 1.0, width: float | None = None
) -> Signal:
    """Build a standard signal by shape name.

    Parameters
    ----------
    shape : str
        One of ``step``, ``pulse``, ``doublet``, ``3211`` (or ``3-2-1-1``), ``ramp``.
    amplitude : float
        Amplitude in the input's unit [rad or normalised].
    start : float
        Start time [s].
    width : float, optional
        Pulse width, doublet half-period, 3-2-1-1 unit or ramp duration [s].
    """
    key = SHAPE_ALIASES.get(shape.lower(), shape.lower())
    if key not in SHAPES:
        raise ConfigError(
            None, "shape", unknown("manoeuvre shape", shape, list(SHAPES) + list(SHAPE_ALIASES))
        )
    cls, wname, wdefault = SHAPES[key]
    if not wname:
        return cls(float(amplitude), float(start))
    return cls(float(amplitude), float(start), float(wdefault if width is None else width))


@dataclass(frozen=True)
class Manoeuvre:
    """Which input each signal drives, and how long to fly.

    Parameters
    ----------
    inputs : mapping of str to Signal
        Canonical input name (``eta`` [rad], ``epsilon`` [normalised]) → perturbation signal.
    duration : float
        Length of the flight [s].
    name : str
        A label for tables and titles.
    """

    inputs: Mapping[str, Signal]
    duration: float = 20.0
    name: str = ""
    meta: Mapping[str, object] = field(default_factory=dict)

    def __post_init__(self):
        canon = {canonical_input(k): v for k, v in dict(self.inputs).items()}
        object.__setattr__(self, "inputs", canon)
        if not (self.duration > 0 and math.isfinite(self.duration)):
            raise ConfigError(
                None, "duration", f"must be a positive number of seconds, got {self.duration!r}"
            )

    def sample(self, t) -> dict[str, np.ndarray]:
        """Input perturbations at times ``t``, for every canonical input (zero if undriven)."""
        t = _t(t)
        return {
            name: (self.inputs[name](t) if name in self.inputs else np.zeros_like(t))
            for name in INPUTS
        }

    def scaled(self, k: float) -> Manoeuvre:
        """The same manoeuvre with every input multiplied by ``k``."""
        return Manoeuvre(
            {n: Scaled(s, float(k)) for n, s in self.inputs.items()},
            self.duration,
            self.name,
            self.meta,
        )


def parse_amplitude(text: str | float, input_name: str) -> float:
    """Parse ``"0.5deg"``, ``"0.01rad"``, ``"2%"`` or a number into the input's unit.

    Elevator amplitudes come out in radians and a string needs its unit (``"0.5"`` is an
    error naming both); a float is taken as radians. Throttle amplitudes are fractions of the
    lever travel (``"2%"`` → 0.02). The one parser is :func:`linval.inputs.amplitude`.
    """
    from linval.inputs import amplitude

    return amplitude(text, input_name, unit_required=False)


# -- frequency-rich inputs (frequency-domain validation, :mod:`linval.validation.frequency`) ---
def _fade(tau: np.ndarray, duration: float, fade: float) -> np.ndarray:
    """Raised-cosine fade-in over ``[0, fade]`` and fade-out over ``[duration - fade,
    duration]``; zero outside ``[0, duration]``."""
    env = np.where((tau >= 0.0) & (tau < duration), 1.0, 0.0)
    if fade > 0:
        rise = np.clip(tau / fade, 0.0, 1.0)
        fall = np.clip((duration - tau) / fade, 0.0, 1.0)
        env = env * 0.5 * (1 - np.cos(np.pi * rise)) * 0.5 * (1 - np.cos(np.pi * fall))
    return env


@dataclass(frozen=True)
class Chirp(Signal):
    """Logarithmic frequency sweep from ``omega_start`` to ``omega_end`` with fades.

    ``amplitude · fade(τ) · sin φ(τ)``, ``τ = t − start``, with the instantaneous frequency
    ``ω(τ) = ω_0 (ω_1/ω_0)^{τ/T}`` (``scipy.signal.chirp``, method ``logarithmic``) and a
    raised-cosine fade-in and fade-out of ``fade`` seconds each.

    Parameters
    ----------
    amplitude : float
        Peak amplitude [unit of the input].
    start : float
        Start of the sweep [s].
    duration : float
        Length of the sweep T [s].
    omega_start, omega_end : float
        First and last instantaneous frequency [rad/s].
    fade : float
        Length of the fade-in and of the fade-out [s].
    """

    amplitude: float
    start: float = 1.0
    duration: float = 60.0
    omega_start: float = 0.1
    omega_end: float = 20.0
    fade: float = 2.0

    def __post_init__(self):
        _check_band(self.omega_start, self.omega_end)
        _check_positive("duration", self.duration)
        if not 0 <= self.fade <= self.duration / 2:
            raise ConfigError(
                None,
                "fade",
                f"must be between 0 and half the sweep length "
                f"({self.duration / 2:g} s), got {self.fade!r}",
            )

    def __call__(self, t):
        from scipy.signal import chirp

        tau = _t(t) - self.start
        f0, f1 = self.omega_start / (2 * np.pi), self.omega_end / (2 * np.pi)
        s = chirp(tau, f0, self.duration, f1, method="logarithmic", phi=-90.0)
        return self.amplitude * _fade(tau, self.duration, self.fade) * s

    @property
    def end(self):
        return self.start + self.duration


@dataclass(frozen=True)
class Multisine(Signal):
    """Schroeder-phased multisine: equal-amplitude harmonics of ``2π/period``, low crest factor.

    Components at ``ω_k = n_k · 2π/period`` (the harmonics listed in ``harmonics``), phases
    ``φ_k = −π k (k − 1) / N`` (Schroeder 1970, k = 1..N), scaled so that the peak of one
    period is ``amplitude``; repeated over ``duration`` with raised-cosine fades of ``fade`` s.

    Parameters
    ----------
    amplitude : float
        Peak amplitude [unit of the input].
    start : float
        Start [s].
    duration : float
        Total length [s] (a whole number of periods is best).
    period : float
        Base period [s]; every component is periodic in it.
    harmonics : tuple of int
        Harmonic numbers of the components (distinct, positive).
    fade : float
        Length of the fade-in and of the fade-out [s].
    """

    amplitude: float
    start: float = 1.0
    duration: float = 60.0
    period: float = 20.0
    harmonics: tuple[int, ...] = (1, 2, 3, 5, 8, 13, 21)
    fade: float = 1.0

    def __post_init__(self):
        _check_positive("duration", self.duration)
        _check_positive("period", self.period)
        h = tuple(int(k) for k in self.harmonics)
        if not h or min(h) < 1 or len(set(h)) != len(h):
            raise ConfigError(None, "harmonics", "need distinct positive harmonic numbers")
        object.__setattr__(self, "harmonics", h)
        # normalise so one period peaks at ``amplitude`` (fine grid: 64 points per fastest cycle)
        tt = np.linspace(0.0, self.period, 64 * max(h) + 1)
        object.__setattr__(self, "_peak", float(np.max(np.abs(self._raw(tt)))))

    @property
    def omegas(self) -> np.ndarray:
        """Component frequencies [rad/s]."""
        return 2 * np.pi * np.asarray(self.harmonics, dtype=float) / self.period

    def _raw(self, tau):
        n = len(self.harmonics)
        k = np.arange(1, n + 1)
        phases = -np.pi * k * (k - 1) / n
        return np.sum(np.sin(np.multiply.outer(tau, self.omegas) + phases), axis=-1)

    def __call__(self, t):
        tau = _t(t) - self.start
        return (self.amplitude / self._peak) * _fade(tau, self.duration, self.fade) * self._raw(tau)

    @property
    def end(self):
        return self.start + self.duration


@dataclass(frozen=True)
class Sinestream(Signal):
    """A sequence of sinusoids, one frequency after the other (MATLAB's *sinestream*).

    Frequency ``ω_i`` is held for ``cycles`` periods (at least ``min_time`` s), starting at
    phase zero; the first ``settle`` of those periods let the transient die and are not
    analysed (:meth:`segments` gives the analysed windows).

    Parameters
    ----------
    amplitude : float
        Amplitude of each sinusoid [unit of the input].
    start : float
        Start [s].
    omegas : tuple of float
        Frequencies, in the order flown [rad/s].
    cycles : int
        Periods per frequency (``settle`` of them discarded).
    settle : int
        Periods at the start of each frequency left out of the analysis.
    min_time : float
        Shortest time per frequency [s] (fast frequencies get more periods).
    """

    amplitude: float
    start: float = 1.0
    omegas: tuple[float, ...] = (1.0, 2.0, 4.0)
    cycles: int = 5
    settle: int = 2
    min_time: float = 5.0

    def __post_init__(self):
        w = tuple(float(x) for x in self.omegas)
        if not w or min(w) <= 0 or not all(math.isfinite(x) for x in w):
            raise ConfigError(None, "omegas", "need positive, finite frequencies [rad/s]")
        if not 0 <= self.settle < self.cycles:
            raise ConfigError(None, "settle", f"must be in 0..cycles-1 = {self.cycles - 1}")
        object.__setattr__(self, "omegas", w)
        edges = [0.0]
        for om in w:
            period = 2 * np.pi / om
            n = max(self.cycles, math.ceil(self.min_time / period))
            edges.append(edges[-1] + n * period)
        object.__setattr__(self, "_edges", tuple(edges))

    def segments(self) -> list[tuple[float, float, float]]:
        """``(omega [rad/s], t0 [s], t1 [s])`` of the analysed part of each frequency."""
        out = []
        for om, a, b in zip(self.omegas, self._edges[:-1], self._edges[1:], strict=True):
            out.append((om, self.start + a + self.settle * 2 * np.pi / om, self.start + b))
        return out

    def __call__(self, t):
        tau = _t(t) - self.start
        e = np.asarray(self._edges)
        i = np.clip(np.searchsorted(e, tau, side="right") - 1, 0, len(self.omegas) - 1)
        om = np.asarray(self.omegas)[i]
        inside = (tau >= 0) & (tau < e[-1])
        return np.where(inside, self.amplitude * np.sin(om * (tau - e[i])), 0.0)

    @property
    def end(self):
        return self.start + self._edges[-1]


def _check_positive(name: str, value: float) -> None:
    if not (value > 0 and math.isfinite(value)):
        raise ConfigError(None, name, f"must be a positive number, got {value!r}")


def _check_band(lo: float, hi: float) -> None:
    if not (0 < lo < hi and math.isfinite(hi)):
        raise ConfigError(None, "band", f"need 0 < low < high [rad/s], got {lo!r}, {hi!r}")


#: How far a chirp sweeps beyond the band it serves, below and above (factors): the low end
#: needs a margin because the fade-in takes its first 5 %, the high end because the fade-out
#: takes the last 5 % and a Welch window's main lobe spreads each frequency over its neighbours.
CHIRP_WIDEN = (3.0, 2.0)
#: The frequency-rich shapes (``linval freq --shape``).
FREQUENCY_SHAPES: tuple[str, ...] = ("chirp", "multisine", "sinestream")


def make_frequency_signal(
    shape: str,
    amplitude: float,
    band: tuple[float, float],
    *,
    duration: float,
    start: float = 1.0,
    n_omega: int = 20,
) -> Signal:
    """A frequency-rich signal covering ``band`` in about ``duration`` seconds.

    Parameters
    ----------
    shape : str
        ``chirp`` (log sweep from a third of the band's low end to twice its top, fades of 5 %
        of its length), ``multisine`` (Schroeder phases, about ``n_omega`` log-spaced
        harmonics of a base period long enough for the band's lowest frequency) or
        ``sinestream`` (``n_omega`` log-spaced frequencies, 5 periods each, 2 to settle).
    amplitude : float
        Peak amplitude [unit of the input].
    band : (float, float)
        Frequencies to cover [rad/s].
    duration : float
        Length of the excitation [s] (a sinestream takes as long as its periods need).
    start : float
        Start [s].
    n_omega : int
        Number of frequencies (multisine components, sinestream frequencies).
    """
    lo, hi = float(band[0]), float(band[1])
    _check_band(lo, hi)
    key = shape.lower()
    if key == "chirp":
        return Chirp(
            float(amplitude),
            float(start),
            float(duration),
            lo / CHIRP_WIDEN[0],
            hi * CHIRP_WIDEN[1],
            fade=0.05 * float(duration),
        )
    if key == "multisine":
        # the base period: the band's lowest frequency is its first harmonic, and at least two
        # periods fit into the duration
        period = min(2 * np.pi / lo, float(duration) / 2)
        w0 = 2 * np.pi / period
        n = np.unique(np.round(np.geomspace(lo / w0, hi / w0, n_omega)).astype(int))
        n = n[n >= 1]
        return Multisine(
            float(amplitude),
            float(start),
            float(duration),
            period,
            tuple(int(k) for k in n),
            fade=min(period / 4, 0.05 * duration),
        )
    if key == "sinestream":
        return Sinestream(
            float(amplitude), float(start), tuple(np.geomspace(lo, hi, n_omega).tolist())
        )
    raise ConfigError(None, "shape", unknown("frequency shape", shape, FREQUENCY_SHAPES))
