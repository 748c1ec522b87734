"""A per-trial deadline that interrupts the trial's own thread, in-process or on a worker.

``signal.alarm`` only reaches the main thread, and Dask runs tasks in worker threads, so the
deadline is a timer that raises :class:`TrialTimeout` in the trial's thread through
``PyThreadState_SetAsyncExc``. The exception is raised at the next Python bytecode the
thread executes: a trial stuck inside one long C call is interrupted when that call returns.
"""

from __future__ import annotations

import ctypes
import threading
from types import TracebackType


class TrialTimeout(BaseException):
    """Raised inside a trial that overran its deadline.

    A BaseException so that a trial's own ``except Exception`` does not swallow it.
    """


def _set_async_exc(thread_id: int, exc: type[BaseException] | None) -> int:
    obj = ctypes.py_object(exc) if exc is not None else None
    return ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(thread_id), obj)


class Deadline:
    """Context manager: raise :class:`TrialTimeout` in this thread after ``seconds`` (s).

    ``seconds=None`` disables it. On a normal exit the timer is cancelled and any exception
    it queued but the thread had not yet raised is withdrawn, so it cannot escape later.
    """

    def __init__(self, seconds: float | None) -> None:
        self.seconds = seconds
        self._lock = threading.Lock()
        self._armed = False
        self._fired = False
        self._timer: threading.Timer | None = None
        self._thread_id = 0

    def _fire(self) -> None:
        with self._lock:
            if self._armed:
                self._fired = True
                _set_async_exc(self._thread_id, TrialTimeout)

    def __enter__(self) -> Deadline:
        if self.seconds is None:
            return self
        self._thread_id = threading.get_ident()
        self._armed = True
        self._timer = threading.Timer(self.seconds, self._fire)
        self._timer.daemon = True
        self._timer.start()
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if self._timer is None:
            return
        with self._lock:
            self._armed = False
            self._timer.cancel()
            if self._fired and exc_type is not TrialTimeout:
                # Queued but not yet raised: withdraw it.
                _set_async_exc(self._thread_id, None)
