"""Ctrl-C as a request, not an exception: a run stops at its next communication point.

A ``KeyboardInterrupt`` raised inside an FMI call unwinds through the FMU's C code (and, in the
Python flavour, through pythonfmu's embedded interpreter): measured, that ends in a
segmentation fault or a fatal FMU status, with nothing written. So while :func:`deferred` is
active, SIGINT only sets a flag; the master reads it at every communication point, ends the run
there and keeps what ran, and a command that runs several cases checks it between them.
"""

from __future__ import annotations

import signal
import sys
import threading
from contextlib import contextmanager

EXIT_CODE = 130  # what a shell reports for a command ended by SIGINT


class Interrupted(Exception):
    """Raised at a safe point after Ctrl-C, to end a command that has nothing left to keep."""


class _Flag:
    requested = False
    depth = 0


FLAG = _Flag()


def requested() -> bool:
    return FLAG.requested


def check() -> None:
    """At a safe point between pieces of work: stop if Ctrl-C was pressed."""
    if FLAG.requested:
        raise Interrupted("interrupted by the user")


def _on_sigint(signum, frame) -> None:
    if not FLAG.requested:
        print("\ninterrupted: stopping at the next communication point and keeping what ran", file=sys.stderr,
              flush=True)
    FLAG.requested = True


@contextmanager
def deferred():
    """Within this block SIGINT sets the flag instead of raising. Re-entrant; a no-op outside the
    main thread (signals are delivered there only). The flag stays set after the block, so that
    an outer loop sees it; :func:`clear` resets it."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.getsignal(signal.SIGINT) if FLAG.depth == 0 else None
    if FLAG.depth == 0:
        signal.signal(signal.SIGINT, _on_sigint)
    FLAG.depth += 1
    try:
        yield
    finally:
        FLAG.depth -= 1
        if FLAG.depth == 0:
            signal.signal(signal.SIGINT, previous if previous is not None else signal.default_int_handler)


def clear() -> None:
    FLAG.requested = False
