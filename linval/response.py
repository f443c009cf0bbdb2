"""Time histories: the one convention shared by the nonlinear and the linear side.

``time.shape == (n,)`` and ``values.shape == (nsig, n)``; every signal has a name and a unit.
Signals are perturbations from the trim unless ``meta["absolute"]`` says otherwise.

Standard channel names (the book's symbols, ASCII spelling) and their units are in
:data:`CHANNEL_UNITS`. Angles are in radians internally; figures and tables convert.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from linval.channels import LABELS, UNITS
from linval.errors import LinvalError, unknown

#: Units of the standard channels [SI-free, as JSBSim and Cook's US data use them].
CHANNEL_UNITS: dict[str, str] = UNITS

#: Human-readable descriptions, for tables and axis labels.
CHANNEL_LABELS: dict[str, str] = LABELS


def within(a, b, atol: float) -> bool:
    """Every ``|a - b| <= atol`` (NaN anywhere: False): ``np.allclose(a, b, rtol=0,
    atol=atol)`` for same-shape arrays, at a tenth of its cost (three calls a case)."""
    d = np.abs(np.asarray(a, dtype=float) - np.asarray(b, dtype=float))
    return bool(d.size == 0 or d.max() <= atol)


@dataclass(frozen=True, eq=False)
class Response:
    """A set of named time histories on one time grid.

    Parameters
    ----------
    time : ndarray, shape (n,)
        Sample times [s], strictly increasing.
    values : ndarray, shape (nsig, n)
        One row per signal, in the signal's unit.
    names : tuple of str
        Signal names, one per row of ``values``.
    units : tuple of str
        Signal units, one per row.
    source : str
        Where it came from (``"jsbsim"``, ``"linear"``, ``"baseline"``, ...).
    meta : mapping
        Free-form facts about the run (aircraft, condition, dt, events, ...).
    """

    time: np.ndarray
    values: np.ndarray
    names: tuple[str, ...]
    units: tuple[str, ...]
    source: str = ""
    meta: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        time = np.asarray(self.time, dtype=float)
        values = np.asarray(self.values, dtype=float)
        if values.ndim == 1 and len(self.names) == 1:
            values = values[np.newaxis, :]
        if time.ndim != 1:
            raise LinvalError(f"Response.time must be 1-D, got shape {time.shape}")
        if values.shape != (len(self.names), time.size):
            raise LinvalError(
                f"Response.values must have shape (nsig, n) = ({len(self.names)}, {time.size}), "
                f"got {values.shape}"
            )
        if len(self.units) != len(self.names):
            raise LinvalError("Response needs one unit per signal name")
        if len(set(self.names)) != len(self.names):
            raise LinvalError(f"Response signal names must be unique, got {self.names}")
        object.__setattr__(self, "time", time)
        object.__setattr__(self, "values", values)
        object.__setattr__(self, "names", tuple(self.names))
        object.__setattr__(self, "units", tuple(self.units))
        object.__setattr__(self, "meta", dict(self.meta))

    # -- access by name -------------------------------------------------------------------------
    def index(self, name: str) -> int:
        """Row of signal ``name``; an unknown name raises with the closest valid names."""
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(unknown("signal", name, self.names)) from None

    def __getitem__(self, name: str) -> np.ndarray:
        return self.values[self.index(name)]

    def __contains__(self, name: object) -> bool:
        return name in self.names

    def unit(self, name: str) -> str:
        """Unit of signal ``name``."""
        return self.units[self.index(name)]

    @property
    def n(self) -> int:
        """Number of samples."""
        return self.time.size

    @property
    def dt(self) -> float:
        """Sample interval [s] (the mean spacing)."""
        return float((self.time[-1] - self.time[0]) / max(self.n - 1, 1))

    # -- new objects --------------------------------------------------------------------------
    def select(self, names: Iterable[str]) -> Response:
        """A new Response holding only ``names``, in that order."""
        names = tuple(names)
        rows = [self.index(n) for n in names]
        return Response(
            self.time,
            self.values[rows],
            names,
            tuple(self.units[r] for r in rows),
            self.source,
            self.meta,
        )

    def minus(self, other: Response, source: str | None = None) -> Response:
        """Signal-by-signal difference ``self - other`` over the signals both have.

        Both must share the time grid (used to subtract an unforced baseline).
        """
        if other.n != self.n or not within(other.time, self.time, 1e-9):
            raise LinvalError("cannot subtract responses on different time grids")
        if other.names == self.names:  # a flight minus its baseline: one subtraction
            names, vals = self.names, self.values - other.values
        else:
            names = tuple(n for n in self.names if n in other.names)
            vals = np.array([self[n] - other[n] for n in names]).reshape(len(names), self.n)
        return Response(
            self.time,
            vals,
            names,
            tuple(self.unit(n) for n in names),
            source or self.source,
            self.meta,
        )

    def with_meta(self, **meta: Any) -> Response:
        """A copy with ``meta`` updated."""
        return Response(
            self.time, self.values, self.names, self.units, self.source, {**self.meta, **meta}
        )

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python form (lists), for JSON."""
        return {
            "time": self.time.tolist(),
            "signals": {
                n: {"unit": u, "values": self.values[i].tolist()}
                for i, (n, u) in enumerate(zip(self.names, self.units, strict=True))
            },
            "source": self.source,
        }
