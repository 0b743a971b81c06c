"""One BLAS thread for the iterations on small matrices, safe across threads.

The G-K iteration and the reproduction multiply many small matrices; with a
multi-threaded BLAS each product wakes and synchronises worker threads, which costs
more than the product (measured here: a G-K fit of 2 400 points took 10x longer with
two OpenBLAS threads than with one while the other core was busy). As scikit-learn's
KMeans does for its Lloyd iterations, these loops run with one BLAS thread.

The BLAS thread count is a setting of the whole process, not of a Python thread. A
plain ``threadpoolctl`` limit records the count on entry and restores it on exit, so
two fits in two threads interleave badly: the second records the first's limit (one
thread) and restores it last, leaving the process at one BLAS thread for good. Here
the limit is reference-counted under a lock: the first block to enter sets it, the
last to leave restores what was there before the first, and nested or concurrent
blocks in between change nothing. Since these changes are serialised by the lock,
the thread making one takes control of OpenBLAS for it (threadpoolctl >= 3.8 lets
only one "controlling" thread change OpenBLAS's pool and silently ignores the
others, which would make the restoring thread's call a no-op) and hands it back.
"""

import threading
from contextlib import contextmanager
from functools import lru_cache


@lru_cache(maxsize=1)
def _controller():
    """The BLAS libraries loaded by NumPy and SciPy, found once (about 2 ms)."""
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()


@lru_cache(maxsize=1)
def _blas_controllers():
    """The controllers of the BLAS libraries alone."""
    return tuple(_controller().select(user_api="blas").lib_controllers)


def _single_threaded():
    """Whether every BLAS library already runs one thread (then nothing to limit:
    ``OMP_NUM_THREADS=1``, or a one-core machine); about a microsecond."""
    return all(lib.num_threads == 1 for lib in _blas_controllers())


def _release_openblas_control():
    """Let any thread change OpenBLAS's process-wide pool (threadpoolctl >= 3.8)."""
    import threadpoolctl

    controller = getattr(threadpoolctl, "OpenBLASController", None)
    clear = getattr(controller, "clear_controlling_thread", None)
    if clear is not None:
        clear(force=True)


class _SharedLimit:
    """A process-wide BLAS limit entered and left by any number of threads.

    Attributes
    ----------
    depth : int
        Number of blocks currently inside the limit (all threads together).
    """

    def __init__(self):
        self._lock = threading.Lock()
        self._limiter = None
        self.depth = 0

    def enter(self):
        with self._lock:
            if self.depth == 0 and not _single_threaded():
                _release_openblas_control()
                self._limiter = _controller().limit(limits=1, user_api="blas")
                _release_openblas_control()
            self.depth += 1

    def leave(self):
        with self._lock:
            self.depth -= 1
            if self.depth == 0 and self._limiter is not None:
                limiter, self._limiter = self._limiter, None
                _release_openblas_control()
                limiter.restore_original_limits()
                _release_openblas_control()


_SHARED_LIMIT = _SharedLimit()


@contextmanager
def single_blas_thread():
    """Limit the BLAS libraries to one thread inside the block.

    Re-entrant and thread-safe: the limit set by the outermost block of all
    threads is lifted, and the previous thread counts restored, when the last
    block ends.
    """
    _SHARED_LIMIT.enter()
    try:
        yield
    finally:
        _SHARED_LIMIT.leave()
