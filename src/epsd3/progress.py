"""A one-line progress bar on standard error, for long runs (only on a terminal).

The bar is redrawn in place (``\\r``) and has no newline until it ends, so anything else
written to the same terminal meanwhile (thermo rows on standard output, a message on
standard error) would continue its line. :func:`clear_line` erases every bar drawn now;
:class:`ClearingStream` wraps a stream so that each write calls it first, and
:func:`clear_before_output` puts that wrapper around ``sys.stdout`` for a block. An erased
bar is drawn again at its next update.
"""

from __future__ import annotations

import io
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TextIO

__all__ = ["ClearingStream", "ProgressBar", "clear_before_output", "clear_line"]

#: The bars whose text is on the terminal now (drawn, not erased, not ended).
_ON_SCREEN: list[ProgressBar] = []


class ProgressBar:
    """A one-line progress bar on standard error (only when it is a terminal)."""

    def __init__(self, enabled: bool, first: int, last: int, unit: str = "step") -> None:
        self.enabled = enabled and last > first and sys.stderr.isatty()
        self.first, self.last = first, last
        self.unit = unit  # what is counted, e.g. "step" or "points"
        self.start = self.shown = time.perf_counter()
        self.drawn = False
        self.every = max(1, min(500, (last - first) // 100 or 1))
        self._width = 0  # characters of the bar's text on the terminal now (0: none)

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
        text = f"[{bar:<30}] {100 * frac:5.1f}% {self.unit} {step}/{self.last} ETA {eta:6.1f} s"
        sys.stderr.write(f"\r{text}")
        if final:
            sys.stderr.write("\n")
            self._forget()
        else:
            self._width = len(text)
            if self not in _ON_SCREEN:
                _ON_SCREEN.append(self)
        sys.stderr.flush()

    def clear(self) -> None:
        """Erase the bar's text and put the cursor at the start of its line."""
        if self._width:
            sys.stderr.write("\r" + " " * self._width + "\r")
            sys.stderr.flush()
            self._forget()

    def _forget(self) -> None:
        self._width = 0
        if self in _ON_SCREEN:
            _ON_SCREEN.remove(self)


def clear_line() -> None:
    """Erase every progress bar on the terminal now; call before writing other output."""
    for bar in list(_ON_SCREEN):
        bar.clear()


class ClearingStream(io.TextIOBase):
    """A text stream that erases the progress bars (:func:`clear_line`) before each write.

    Parameters
    ----------
    stream : text stream
        Where the text goes. Bars are erased only when it is a terminal (the bar and the
        text share a line only there).
    """

    def __init__(self, stream: TextIO) -> None:
        super().__init__()
        self.stream = stream

    def write(self, text: str) -> int:
        """Erase the bars (on a terminal), then write ``text``; returns its length."""
        if text and self.isatty():
            clear_line()
        self.stream.write(text)
        return len(text)

    def flush(self) -> None:
        """Flush the wrapped stream."""
        self.stream.flush()

    def isatty(self) -> bool:
        """Whether the wrapped stream is a terminal."""
        return self.stream.isatty()

    def fileno(self) -> int:
        """The wrapped stream's file descriptor."""
        return self.stream.fileno()

    @property
    def encoding(self) -> str:  # type: ignore[override]
        """The wrapped stream's encoding."""
        return self.stream.encoding


@contextmanager
def clear_before_output() -> Iterator[None]:
    """``sys.stdout`` wrapped in a :class:`ClearingStream` for the block, then restored."""
    saved = sys.stdout
    if saved is None:  # no standard output at all (pythonw): nothing to wrap
        yield
        return
    sys.stdout = ClearingStream(saved)
    try:
        yield
    finally:
        sys.stdout = saved
