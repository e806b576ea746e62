"""Ctrl-C is an interruption, whatever the code it lands in makes of it.

Python raises KeyboardInterrupt wherever the main thread is when SIGINT arrives. Code that
catches broad exceptions turns it into something else: Exudyn calls crashlab's Python user
functions from C++, catches the KeyboardInterrupt and reports a failed solve ("settling did
not converge"); Exudyn's import wrapper reports it as a broken installation. Inside
:func:`interrupt_wins`, an exception that follows a Ctrl-C is re-raised as the
KeyboardInterrupt it was (exit code 130 at the command line).
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

__all__ = ["interrupt_wins"]


@contextmanager
def interrupt_wins() -> Iterator[None]:
    """Ctrl-C inside the block ends it in KeyboardInterrupt, whatever the code made of it.

    The handler notes that Ctrl-C was pressed (and raises KeyboardInterrupt as Python's
    default one does), so the block ends as what it is: an interruption (exit 130, not a
    solver failure, not stored as a failed run). Only in the main thread, and only where
    SIGINT has a Python handler (an ignored SIGINT stays ignored).
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.getsignal(signal.SIGINT)
    if not callable(previous):  # SIG_IGN (a Dask worker, the plot child) or SIG_DFL: leave it
        yield
        return
    pressed: list[bool] = []

    def note(signum: int, frame: Any) -> None:
        pressed.append(True)
        previous(signum, frame)  # the default handler raises KeyboardInterrupt

    signal.signal(signal.SIGINT, note)
    try:
        yield
    except KeyboardInterrupt:
        raise
    except BaseException:
        if pressed:
            raise KeyboardInterrupt from None
        raise
    finally:
        signal.signal(signal.SIGINT, previous)
    if pressed:
        raise KeyboardInterrupt
