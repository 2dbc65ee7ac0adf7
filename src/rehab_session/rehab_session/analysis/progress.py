"""Progress of the analysis phases (reading, plots, CSV) on a stream such as sys.stderr.

On a terminal each phase draws a one-line bar redrawn with ``\\r``; otherwise (a log file, a pipe)
nothing but one plain line per finished phase, so logs stay readable.
"""
from __future__ import annotations

import time
from typing import Any, Callable, Optional

Progress = Callable[[int, int], None]  # (done, total)


class PhaseProgress:
    """Factory of per-phase progress callbacks: ``progress.phase('reading')(done, total)``."""

    def __init__(self, stream: Any, tty: Optional[bool] = None) -> None:
        """``tty``: draw bars (default: whether ``stream`` is a terminal)."""
        self.stream = stream
        self.tty = bool(getattr(stream, 'isatty', lambda: False)()) if tty is None else tty

    def phase(self, label: str) -> Progress:
        """Callback of one phase; the phase ends at the first call with ``done >= total``."""
        t0 = time.monotonic()
        state = {'shown': -1, 'ended': False}

        def show(done: int, total: int) -> None:
            if state['ended']:
                return
            frac = min(1.0, done / total) if total else 1.0
            end = done >= total
            if self.tty and (int(1000 * frac) != state['shown'] or end):
                state['shown'] = int(1000 * frac)
                self.stream.write(f'\r{label:8s} [{"#" * int(30 * frac):<30s}] {100 * frac:5.1f} %')
            if end:
                state['ended'] = True
                self.stream.write(f' {time.monotonic() - t0:.1f} s\n' if self.tty else
                                  f'{label}: done in {time.monotonic() - t0:.1f} s\n')
            self.stream.flush()
        return show


def no_progress(done: int, total: int) -> None:
    """The callback of a run without progress output."""
