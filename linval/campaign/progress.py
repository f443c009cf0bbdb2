"""Progress of a campaign: a tqdm bar on a terminal, plain log lines otherwise."""

from __future__ import annotations

import sys
import time
from typing import IO

#: Statuses said as they happen, each on its own line.
_SAID = ("failed", "timeout", "interrupted")


class Progress:
    """Counts finished cases by status and shows done / failed / remaining and an ETA.

    Parameters
    ----------
    total : int
        Cases in the campaign.
    already : int
        Cases already done before this run (resume); they count as done but not towards the
        rate the ETA is computed from.
    stream : file, optional
        Where to write (default ``sys.stderr``). A bar if it is a terminal, else lines.
    interval : float
        Least time between two plain progress lines [s]; failures are always logged.
    enabled : bool
        ``False`` writes nothing.
    """

    def __init__(
        self,
        total: int,
        already: int = 0,
        stream: IO[str] | None = None,
        interval: float = 5.0,
        enabled: bool = True,
    ):
        self.total = total
        self.already = already
        self.stream = stream if stream is not None else sys.stderr
        self.interval = interval
        self.enabled = enabled
        self.counts: dict[str, int] = {}
        self.t0 = time.monotonic()
        self._last = self.t0
        self._bar = None
        if enabled and getattr(self.stream, "isatty", lambda: False)():
            from tqdm import tqdm

            self._bar = tqdm(
                total=total,
                initial=already,
                file=self.stream,
                unit="case",
                dynamic_ncols=True,
                smoothing=0.1,
            )
            self._postfix()
        elif enabled:
            self._line(f"{total} cases, {already} already done, {total - already} to run")

    @property
    def ran(self) -> int:
        """Cases finished in this run."""
        return sum(self.counts.values())

    @property
    def failed(self) -> int:
        """Cases that did not complete in this run (failed, timeout, interrupted)."""
        return sum(self.counts.get(s, 0) for s in _SAID)

    @property
    def remaining(self) -> int:
        return self.total - self.already - self.ran

    def eta(self) -> float | None:
        """Seconds to go at the rate of this run so far, or ``None`` before the first case."""
        if self.ran == 0:
            return None
        return (time.monotonic() - self.t0) / self.ran * self.remaining

    def update(self, case_id: str, status: str, error: str | None = None) -> None:
        """Record one finished case."""
        self.counts[status] = self.counts.get(status, 0) + 1
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.update(1)
            self._postfix()
            if status in _SAID:
                self._bar.write(f"{status} {case_id}: {error}", file=self.stream)
            return
        now = time.monotonic()
        if status in _SAID:
            self._line(f"{status} {case_id}: {error}")
        if now - self._last >= self.interval or self.remaining == 0:
            self._last = now
            self._line(self.status_line())

    def status_line(self) -> str:
        eta = self.eta()
        done = self.already + self.ran
        return f"{done}/{self.total} done ({self.failed} failed, {self.remaining} remaining)" + (
            "" if eta is None else f", ETA {fmt_time(eta)}"
        )

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def _postfix(self) -> None:
        self._bar.set_postfix_str(f"failed={self.failed} remaining={self.remaining}", refresh=False)

    def _line(self, text: str) -> None:
        print(f"linval run: {text}", file=self.stream, flush=True)


def fmt_time(seconds: float) -> str:
    seconds = round(seconds)
    if seconds < 60:
        return f"{seconds} s"
    m, s = divmod(seconds, 60)
    if m < 60:
        return f"{m} min {s:02d} s"
    h, m = divmod(m, 60)
    return f"{h} h {m:02d} min"
