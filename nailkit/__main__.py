"""``python -m nailkit`` and the ``nailkit`` console script.

The first lines make SIGINT and SIGTERM end the process at once with one line: until
:func:`nailkit.cli.main` installs its own handlers nothing has been written, so there is
nothing to clean up (and a KeyboardInterrupt inside a half-imported extension module could
otherwise end in a traceback or a crash). Once the command is done the process exits at
once, ignoring both signals: nothing is left to interrupt, and interpreter teardown (where
Python's default SIGTERM would kill it silently) is skipped.
"""

import os
import signal
import sys

_STARTED: list[bool] = []
"""Non-empty once :func:`nailkit.cli.main` runs (it handles the signals from then on)."""


def _stop(signum, frame):  # pragma: no cover - runs in a killed process
    if _STARTED:
        return
    os.write(2, f"nailkit: interrupted ({signal.Signals(signum).name})\n".encode())
    os._exit(128 + signum)


for _signum in (signal.SIGINT, signal.SIGTERM):
    signal.signal(_signum, _stop)


def run() -> int:
    """Run the command line of this process and exit with its code."""
    from nailkit.cli import main

    _STARTED.append(True)
    code = main()
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, signal.SIG_IGN)
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe: nothing more can be said
            pass
    os._exit(code)


if __name__ == "__main__":
    sys.exit(run())
