"""One BLAS thread for every solve, so that a solve gives the same bits wherever it runs.

OpenBLAS splits a product among its threads differently for different thread counts, and
the sums then round differently: 20 of 20 perturbed paper problems ended up to 4.3e-14
apart with 2 threads and with 1, and `solve_many`'s workers (one thread each: a thread per
core in every worker fought over the cores, 9.1 s instead of 1.5 s for 200 problems) gave
35 of 40 results that were not the bits of `solve` here. The local solvers' products are
small: one thread was as fast as two (0.94-1.07x) on every size from 4 to 64 via-points
(BENCHMARKS.md, "One BLAS thread for every solve"), so every solve runs with one.

The limit is process-wide (threadpoolctl sets the library's own thread count), so solves in
concurrent threads share it: the first to enter sets it, the last to leave restores it,
whichever threads those are. (threadpoolctl >= 3.8 lets only the thread that first set a
pthreads OpenBLAS's limit set it again, so that Python threads do not fight over it; the
solves here take turns under one lock, so each takes that control before it sets.)
"""

from __future__ import annotations

import contextlib
import threading
from typing import Any, Iterator, Optional

_lock = threading.Lock()
_holders = 0
_limiter: Optional[Any] = None
_controller: Optional[Any] = None


def _blas_controller():
    """threadpoolctl's controller of the BLAS libraries loaded now (numpy's and SciPy's),
    found once: scanning the loaded libraries takes 0.6 ms, limiting through it 15 us."""
    global _controller
    if _controller is None:
        import scipy.linalg  # noqa: F401 - loads SciPy's BLAS, so that the controller sees it
        from threadpoolctl import ThreadpoolController

        _controller = ThreadpoolController()
    return _controller


def _take_control(controller) -> None:
    """Lets this thread set the libraries' limits (see the module's docstring)."""
    for library in controller.lib_controllers:
        clear = getattr(type(library), "clear_controlling_thread", None)  # threadpoolctl >= 3.8
        if clear is not None:
            clear(force=True)


@contextlib.contextmanager
def one_blas_thread() -> Iterator[None]:
    """Within it, every BLAS call of this process uses one thread."""
    global _holders, _limiter
    with _lock:
        if _holders == 0:
            controller = _blas_controller()
            _take_control(controller)
            _limiter = controller.limit(limits=1, user_api="blas")
        _holders += 1
    try:
        yield
    finally:
        with _lock:
            _holders -= 1
            if _holders == 0 and _limiter is not None:
                _take_control(_blas_controller())
                _limiter.restore_original_limits()
                _limiter = None
