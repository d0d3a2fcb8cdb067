"""Ctrl-C in background mode: stop after the current render instead of losing it.

A KeyboardInterrupt raised while Cycles renders surfaces inside Cycles' own Python callback,
where Blender prints it and carries on, so the comparison would never stop. While a
synchronous comparison runs headless, the first Ctrl-C only sets a flag that the loop
checks between renders; a second one interrupts at once, as usual.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
from collections.abc import Callable, Iterator


@contextlib.contextmanager
def stop_between_renders(enabled: bool = True) -> Iterator[Callable[[], bool]]:
    """Yield a function telling whether Ctrl-C was pressed."""
    hit = [False]
    usable = enabled and threading.current_thread() is threading.main_thread()
    previous = signal.getsignal(signal.SIGINT) if usable else None
    if previous in (None, signal.SIG_IGN):  # not ours to handle (e.g. a background job)
        usable = False
    if not usable:
        yield lambda: hit[0]
        return

    def handler(signum, frame) -> None:
        if hit[0]:
            raise KeyboardInterrupt
        hit[0] = True
        sys.stderr.write("\nCtrl-C: stopping after the current render (Ctrl-C again stops "
                         "at once)\n")
        sys.stderr.flush()

    signal.signal(signal.SIGINT, handler)
    try:
        yield lambda: hit[0]
    finally:
        signal.signal(signal.SIGINT, previous)
