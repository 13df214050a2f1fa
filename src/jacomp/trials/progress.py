"""A progress line for a campaign: trials done, the running fall rate of each
controller, and how many margins' bisections have ended."""

from __future__ import annotations

import sys
from typing import TextIO

from .execution import Progress

__all__ = ["ProgressLine"]


class ProgressLine:
    """Redraws one line on a terminal; elsewhere (logs) prints a line at each 10 %."""

    def __init__(self, stream: TextIO | None = None, *, label: str = "trials") -> None:
        self.stream = sys.stderr if stream is None else stream
        self.label = label
        self._tty = self.stream.isatty()
        self._decile = -1

    def __call__(self, progress: Progress) -> None:
        percent = 100 * progress.done // max(progress.total, 1)
        parts = [f"{self.label} {progress.done}/{progress.total} ({percent} %)"]
        if progress.falls:
            rates = ", ".join(
                f"{name} {falls}/{n}" + (f" ({100 * falls / n:.0f} %)" if n else "")
                for name, (falls, n) in progress.falls.items()
            )
            parts.append(f"falls: {rates}")
        if progress.margins:
            found = ", ".join(f"{name} {done}/{seeds}" for name, (done, seeds) in progress.margins.items())
            parts.append(f"margins found: {found}")
        text = "; ".join(parts)
        finished = progress.done >= progress.total
        if self._tty:
            print(f"\r{text}\x1b[K", end="\n" if finished else "", file=self.stream, flush=True)
        elif percent // 10 > self._decile:
            self._decile = percent // 10
            print(text, file=self.stream, flush=True)
