"""Progress on stderr: a tqdm bar with an ETA in a terminal; in a log that is not a terminal
(CI, a file), one plain line at every tenth of the way and one at the end, never a bar's
carriage-return frames."""

from __future__ import annotations

import sys
import time


def is_terminal(stream) -> bool:
    isatty = getattr(stream, "isatty", None)
    try:
        return bool(isatty is not None and isatty())
    except ValueError:          # a closed stream
        return False


class LogLines:
    """Progress as plain lines: ``label: 30% (n/total unit) elapsed 12 s, about 28 s left``."""

    STEPS = 10

    def __init__(self, label: str, total: float, unit: str, stream=None, clock=time.monotonic):
        self.label, self.total, self.unit = label, float(total), unit
        self._stream = stream if stream is not None else sys.stderr
        self._clock = clock
        self._t0 = clock()
        self._next = 1
        self.n = 0.0
        self._closed = False

    def update_to(self, n: float, note: str = "") -> None:
        """Progress is at ``n`` of the total; a line when it passes the next tenth."""
        self.n = float(n)
        if self.total <= 0:
            return
        passed = int(self.STEPS * min(self.n, self.total) / self.total + 1e-9)
        if passed >= self._next:
            self._next = passed + 1
            self._line(note)

    def close(self, note: str = "") -> None:
        if not self._closed:
            self._closed = True
            self._line(note, final=True)

    def _line(self, note: str, final: bool = False) -> None:
        elapsed = self._clock() - self._t0
        share = min(self.n / self.total, 1.0) if self.total > 0 else 1.0
        text = f"{self.label}: {100 * share:3.0f}% ({self.n:g}/{self.total:g} {self.unit}) elapsed {elapsed:.0f} s"
        if not final and 0 < share < 1:
            text += f", about {elapsed * (1 - share) / share:.0f} s left"
        if note:
            text += f"; {note}"
        print(text, file=self._stream, flush=True)
