"""The one progress line of the long commands (compare, sweep, stability-map, response, validate).

A :class:`Progress` rewrites one line of stderr in place (carriage return, then ANSI
erase-to-end-of-line), and only when asked to draw: :func:`jsblin.cli._common.progress`
turns it on when stderr is a terminal and ``--quiet`` is not given, so a redirected
stderr (a log file, a pipe, a CI job) never holds a carriage return or an escape.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ["Progress", "is_terminal"]


def is_terminal(stream: TextIO) -> bool:
    """Whether ``stream`` is an interactive terminal (False for a file, a pipe, a closed stream)."""
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):  # no isatty, or closed
        return False


class Progress:
    """A self-rewriting status line: ``label [#####-----] done/total text``.

    Parameters
    ----------
    label : str
        What is running (``"compare 737"``).
    enabled : bool
        Draw at all; when False every method does nothing.
    stream : text stream, optional
        Where to draw (default ``sys.stderr`` at construction).
    min_interval_s : float
        Least time between two redraws, s; the last step (``done == total``) is always drawn.

    Notes
    -----
    Use it as a context manager, or call :meth:`close`: the line is erased at the end, so
    what the command prints next starts on a clean line.
    """

    _WIDTH = 24

    def __init__(self, label: str, *, enabled: bool, stream: TextIO | None = None, min_interval_s: float = 0.1):
        self.label = label
        self.enabled = enabled
        self.stream = sys.stderr if stream is None else stream
        self.min_interval_s = min_interval_s
        self._last_draw = -float("inf")
        self._shown = False
        self._line = ""

    def update(self, done: int, total: int, text: str = "") -> None:
        """Show that ``done`` of ``total`` steps are done; ``text`` says which is running or how it stands."""
        if not self.enabled:
            return
        now = time.monotonic()
        if done < total and now - self._last_draw < self.min_interval_s:
            return
        self._last_draw = now
        filled = self._WIDTH if total <= 0 else int(self._WIDTH * min(done, total) / total)
        bar = "#" * filled + "-" * (self._WIDTH - filled)
        self._line = f"{self.label} [{bar}] {done}/{total}" + (f" {text}" if text else "")
        self.stream.write("\r" + self._line + "\x1b[K")
        self.stream.flush()
        self._shown = True

    def write(self, text: str) -> None:
        """Print the line ``text`` on the stream whether or not the progress line is drawn (a log
        line such as a finished item's result): above the progress line, which is drawn again."""
        if self._shown:
            self.stream.write("\r\x1b[K" + text + "\n\r" + self._line + "\x1b[K")
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def close(self) -> None:
        """Erase the line (if one was drawn)."""
        if self._shown:
            self.stream.write("\r\x1b[K")
            self.stream.flush()
            self._shown = False

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
