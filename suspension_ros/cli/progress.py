"""A one-line progress bar for long bag reads: messages read / total and the rate, on a terminal.

:class:`ProgressBar` is the ``progress(messages_read, messages_in_bag)`` callback of the bag
analysis (:func:`~suspension_ros.analysis.bag.analyze_bag`). It draws only on a stream that is a
terminal (``isatty()``), redraws at most every :data:`REDRAW_S` and not before
:data:`FIRST_DRAW_S` have passed (a bag read in a second shows nothing), and ends its line when
closed. On anything else (a pipe, a file, a test's captured stderr) it writes nothing, so output
that is parsed or logged stays clean.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TextIO

__all__ = ['FIRST_DRAW_S', 'REDRAW_S', 'ProgressBar']

#: Seconds after the start before the bar is first drawn.
FIRST_DRAW_S = 0.5
#: Least time between two redraws, s.
REDRAW_S = 0.2
#: Width of the bar itself, characters.
BAR_WIDTH = 24


def _rate(per_s: float) -> str:
    """``812k msg/s``, ``1.25M msg/s``, ``950 msg/s``."""
    if per_s >= 1e6:
        return f'{per_s / 1e6:.2f}M msg/s'
    if per_s >= 1e3:
        return f'{per_s / 1e3:.0f}k msg/s'
    return f'{per_s:.0f} msg/s'


class ProgressBar:
    """Messages read / total and rate, redrawn in place on a terminal (module docstring).

    Parameters
    ----------
    stream : text stream
        Where to draw (stderr); nothing is written unless ``stream.isatty()``.
    label : str
        What is read (the bag's path), at the start of the line.
    enabled : bool
        False: never draw (``--no-progress``).
    clock : callable
        Monotonic time in s (a test's fake clock).
    """

    def __init__(
        self,
        stream: TextIO,
        label: str,
        *,
        enabled: bool = True,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        isatty = getattr(stream, 'isatty', None)
        self.active = bool(enabled and callable(isatty) and isatty())
        self.stream = stream
        self.label = label
        self._clock = clock
        self._start = clock()
        self._drawn_at: float | None = None
        self._width = 0
        self._last: tuple[int, int] = (0, 0)

    def line(self, done: int, total: int, elapsed_s: float) -> str:
        """The text of the bar for ``done`` of ``total`` messages after ``elapsed_s`` s."""
        fraction = min(1.0, done / total) if total > 0 else 0.0
        filled = int(round(fraction * BAR_WIDTH))
        bar = '#' * filled + '-' * (BAR_WIDTH - filled)
        rate = _rate(done / elapsed_s) if elapsed_s > 0 else '-'
        return (
            f'{self.label}: [{bar}] {done:,} / {total:,} messages ({100 * fraction:.0f} %), {rate}'
        )

    def __call__(self, done: int, total: int) -> None:
        """Note that ``done`` of ``total`` messages are read; redraw when due."""
        self._last = (done, total)
        if not self.active:
            return
        now = self._clock()
        due = FIRST_DRAW_S if self._drawn_at is None else REDRAW_S
        since = now - (self._start if self._drawn_at is None else self._drawn_at)
        if since >= due:
            self._draw(now)

    def _draw(self, now: float) -> None:
        text = self.line(*self._last, now - self._start)
        pad = max(0, self._width - len(text))
        self.stream.write('\r' + text + ' ' * pad)
        self.stream.flush()
        self._width = len(text)
        self._drawn_at = now

    def close(self) -> None:
        """Draw the last state and end the line (only if the bar was drawn at all)."""
        if self.active and self._drawn_at is not None:
            self._draw(self._clock())
            self.stream.write('\n')
            self.stream.flush()
            self._drawn_at = None

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
