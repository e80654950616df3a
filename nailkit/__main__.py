"""``python -m nailkit`` and the ``nailkit`` console script.

The first lines make SIGINT and SIGTERM end the process at once with one line: until
:func:`nailkit.cli.main` installs its own handlers nothing has been written, so there is
nothing to clean up (and a KeyboardInterrupt inside a half-imported extension module could
otherwise end in a traceback or a crash).
"""

import os
import signal
import sys


def _stop(signum, frame):  # pragma: no cover - runs in a killed process
    os.write(2, f"nailkit: interrupted ({signal.Signals(signum).name})\n".encode())
    os._exit(128 + signum)


for _signum in (signal.SIGINT, signal.SIGTERM):
    signal.signal(_signum, _stop)


def run() -> int:
    """Run the command line of this process."""
    from nailkit.cli import main

    return main()


if __name__ == "__main__":
    sys.exit(run())
