"""The ``jacomp`` console script: Ctrl-C or SIGTERM during the imports (a second or two:
Pinocchio, MuJoCo, NumPy's C extensions) ends with one line and exit code 130 or 143 too, not a
traceback (an interrupt inside an extension's import would come out as an ImportError)."""

from __future__ import annotations

import os
import signal
import sys

_CODES = {signal.SIGINT: (130, "interrupted"), signal.SIGTERM: (143, "terminated")}


def _quit(signum: int, frame: object) -> None:
    code, what = _CODES[signal.Signals(signum)]
    os.write(2, f"\njacomp: {what} while starting; nothing was written\n".encode())
    os._exit(code)  # nothing is open yet: no file to leave whole


def main() -> int:
    previous = {s: signal.signal(s, _quit) for s in _CODES}
    try:
        from jacomp.cli import main as run
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    return run()


if __name__ == "__main__":
    sys.exit(main())
