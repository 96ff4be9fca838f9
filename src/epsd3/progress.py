"""A one-line progress bar on standard error, for long runs (only on a terminal)."""

from __future__ import annotations

import sys
import time

__all__ = ["ProgressBar"]


class ProgressBar:
    """A one-line progress bar on standard error (only when it is a terminal)."""

    def __init__(self, enabled: bool, first: int, last: int) -> None:
        self.enabled = enabled and last > first and sys.stderr.isatty()
        self.first, self.last = first, last
        self.start = self.shown = time.perf_counter()
        self.drawn = False
        self.every = max(1, min(500, (last - first) // 100 or 1))

    def update(self, step: int, final: bool = False) -> None:
        """Redraw at most every 0.2 s; runs shorter than that show nothing."""
        if not self.enabled or (final and not self.drawn):
            return
        now = time.perf_counter()
        if not final and now - self.shown < 0.2:
            return
        self.shown, self.drawn = now, True
        frac = (step - self.first) / (self.last - self.first)
        bar = "#" * int(30 * frac)
        eta = (now - self.start) * (1 - frac) / frac if frac > 0 else 0.0
        sys.stderr.write(f"\r[{bar:<30}] {100 * frac:5.1f}% step {step}/{self.last} "
                         f"ETA {eta:6.1f} s")
        if final:
            sys.stderr.write("\n")
        sys.stderr.flush()
