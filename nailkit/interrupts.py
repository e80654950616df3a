"""SIGINT and SIGTERM as one clean stop: :class:`Interrupted`, held back while an output is committed.

:func:`handle_signals` (the CLI's first step) makes both signals raise :class:`Interrupted`
in the main thread, once: later signals are only noted, so the clean-up after the first runs
undisturbed. Inside :func:`deferred` (the renames that commit an output folder) a signal is
noted and raised when the block ends, so a commit is never cut in half. Where the handler is
not installed (library use), both do nothing and Ctrl-C is Python's KeyboardInterrupt.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
from collections.abc import Iterator

SIGNALS = (signal.SIGINT, signal.SIGTERM)
"""The signals handled as an interrupt."""


REDELIVERY_DELAY_S = 0.02
"""Delay before a swallowed interrupt is sent again, s (the hook must have returned by then)."""


class Interrupted(KeyboardInterrupt):
    """The run was stopped by SIGINT or SIGTERM; ``outcomes`` say what became of its outputs."""

    def __init__(self, signum: int, outcomes: list[str] = ()):
        self.signum = signum
        self.outcomes: list[str] = list(outcomes)
        super().__init__(signal.Signals(signum).name)

    @property
    def exit_code(self) -> int:
        """128 + the signal number, as a shell reports a process stopped by it (130, 143)."""
        return 128 + self.signum

    def message(self) -> str:
        """One line: the signal and the outcomes."""
        return "; ".join([f"interrupted ({signal.Signals(self.signum).name})", *self.outcomes])


class _Handler:
    """The installed handler; it holds the state of this process's interrupt."""

    def __init__(self) -> None:
        self.raised: int | None = None
        self.pending: int | None = None
        self.deferring = 0
        self.closed = False
        self.written: list[str] = []

    def __call__(self, signum: int, frame) -> None:
        if self.raised is not None or self.closed:
            return  # the run is already stopping (let its clean-up finish) or done
        if self.deferring:
            self.pending = self.pending or signum
            return
        self.raised = signum
        raise Interrupted(signum, self.written)


@contextlib.contextmanager
def handle_signals() -> Iterator[_Handler]:
    """SIGINT and SIGTERM raise :class:`Interrupted` inside the block; the previous handlers return after it.

    Yields the handler: its ``raised`` is the number of the signal raised, None before one came;
    setting its ``closed`` ignores later signals (the run is done).
    """
    handler = _Handler()
    if threading.current_thread() is not threading.main_thread():
        yield handler
        return
    previous = {s: signal.signal(s, handler) for s in SIGNALS}
    previous_hook = sys.unraisablehook
    sys.unraisablehook = _redeliver(handler, previous_hook)
    try:
        yield handler
    finally:
        sys.unraisablehook = previous_hook
        for s, old in previous.items():
            signal.signal(s, old)


@contextlib.contextmanager
def handled() -> Iterator[None]:
    """:func:`handle_signals` for the block unless a handler is installed already (the CLI's), so that library
    code that needs the interrupt to be clean (e.g. :func:`nailkit.routing.bench.run_benchmark`) gets it anyway."""
    if isinstance(signal.getsignal(signal.SIGINT), _Handler):
        yield
        return
    with handle_signals():
        yield


def _redeliver(handler: _Handler, previous_hook):
    """An unraisable hook that sends a swallowed :class:`Interrupted` again.

    The handler raises wherever the main thread happens to be; inside a weakref callback or a
    ``__del__`` Python can only print the exception and go on ("Exception ignored in ..."). The
    hook re-arms the handler and re-sends the signal, so the interrupt surfaces at the next
    ordinary line instead (sent from a timer thread after :data:`REDELIVERY_DELAY_S`: a handler
    run inside the hook itself would be swallowed again).
    """

    def hook(unraisable) -> None:
        exc = unraisable.exc_value
        if isinstance(exc, Interrupted) and handler.raised == exc.signum:
            handler.raised = None
            resend = threading.Timer(REDELIVERY_DELAY_S, os.kill, args=(os.getpid(), exc.signum))
            resend.daemon = True
            resend.start()
            return
        previous_hook(unraisable)

    return hook


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """Hold SIGINT and SIGTERM back during the block; one that came meanwhile is raised when it ends."""
    handler = signal.getsignal(signal.SIGINT)
    if not isinstance(handler, _Handler):
        yield
        return
    handler.deferring += 1
    try:
        yield
    finally:
        handler.deferring -= 1
    if not handler.deferring and handler.pending is not None and handler.raised is None:
        handler.raised, handler.pending = handler.pending, None
        raise Interrupted(handler.raised, handler.written)


def note_written(what: str) -> None:
    """Record that an output was committed, so that a later interrupt says so ("WHAT written completely")."""
    handler = signal.getsignal(signal.SIGINT)
    if isinstance(handler, _Handler):
        handler.written.append(f"{what} written completely")
