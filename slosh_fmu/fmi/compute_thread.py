"""The one thread in which an FMU process runs its numba code.

Inside a pythonfmu FMU, numba code run directly in an FMI call (Python entered from the C++
wrapper through ``PyGILState_Ensure``) was measured to end in a heap corruption at exit
now and then ("corrupted double-linked list"; a 10-line FMU holding one
``@njit(parallel=True)`` kernel, fmpy host: 22 of 60 runs; the same kernel in a Python
thread: 0 of 56). That abort has the signature of pythonfmu 0.7.0's own exit-time write
into freed memory, which the slaves now defuse (``guard_exit_teardown`` of
``models/fmu_slave.py``) and whose effect depends on the heap's layout, so the thread's
share in it is not established. The slosh FMU still does all its numba work in one
long-lived worker thread, shared by the instances of a process (a hand-off costs some
30 us): the one place where the FMU sets its numba thread count. concurrent.futures joins
it when the interpreter shuts down, before the ``atexit`` handlers run.
"""

from __future__ import annotations

import threading
from concurrent.futures import ThreadPoolExecutor

import numba

_WORKER = None
_WORKER_LOCK = threading.Lock()


def compute(n_threads: int, fn, *args):
    """Run ``fn(*args)`` with ``n_threads`` numba threads (0: numba's default) in this
    process's compute thread and return its result; exceptions propagate."""
    global _WORKER
    with _WORKER_LOCK:
        if _WORKER is None:
            _WORKER = ThreadPoolExecutor(max_workers=1, thread_name_prefix="slosh_fmu")
    return _WORKER.submit(_with_threads, n_threads, fn, args).result()


_WORKER_THREADS = [0]    # the compute thread's numba thread count (0: numba's default)


def _with_threads(n_threads, fn, args):
    """In the compute thread: set its numba thread count when it changes, then run."""
    if n_threads != _WORKER_THREADS[0]:
        full = numba.config.NUMBA_NUM_THREADS
        numba.set_num_threads(full if n_threads <= 0 else min(int(n_threads), full))
        _WORKER_THREADS[0] = n_threads
    return fn(*args)
