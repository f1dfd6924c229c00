"""Many problems at once: `solve_many`, on the local cores or on any
`concurrent.futures.Executor` (a Dask cluster's ``Client.get_executor()``, a
`ProcessPoolExecutor`, ...)."""

from __future__ import annotations

import contextlib
import inspect
import multiprocessing
import os
import pickle
import tempfile
import threading
import time
import uuid
import warnings
from concurrent.futures import Executor, Future, ProcessPoolExecutor, ThreadPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Dict, Iterable, Iterator, List, Optional, Sequence, Union, cast

from ._errors import HstrajError, invalid, shown, wrong_type
from ._hs import one_thread_per_solve, stopped_by
from ._problem import Problem
from ._result import Result
from ._solve import METHODS, check_method, solve
from ._validate import as_flag

Outcome = Union[Result, Exception]

#: Batches per worker when `solve_many` chooses the batch size: enough that a slow batch at
#: the end does not leave the other workers idle for long, few enough that the cost of each
#: task (pickling, a round trip to the worker) is shared by many problems. Not tuned: 1,000
#: paper-size problems (about 10 ms each) make batches of 63 on 2 workers.
BATCHES_PER_WORKER = 8

#: Seconds a process pool of 2 workers takes to start and to solve its first batch beyond
#: what the batch itself costs (each worker is a new interpreter that imports numpy, SciPy and
#: casadi): 0.72-1.22 s, median 0.76, with CI running beside it; 0.58 s in a quieter run.
#: Below this much work `solve_many` solves here instead (BENCHMARKS.md, "Many problems").
POOL_START_UP = 0.6


def _solve_batch(problems: Sequence[Problem], options: Dict[str, Any]) -> List[Outcome]:
    """Runs in the worker: each problem's result, or the error it raised, in order; each
    solve on this thread alone (`one_thread_per_solve`: every worker has a core)."""
    outcomes: List[Outcome] = []
    with one_thread_per_solve():
        for problem in problems:
            try:
                outcomes.append(solve(problem, **options))
            except Exception as err:  # noqa: BLE001 - returned in the problem's place, by design
                outcomes.append(err)
    return outcomes


def _solve_batch_stoppable(
    problems: Sequence[Problem], options: Dict[str, Any], stop: threading.Event
) -> List[Outcome]:
    """Runs on a worker thread of the package's own thread pool: `_solve_batch`, its
    searches stopped once `stop` is set (a Ctrl-C in the main thread sets it: signals reach
    only that thread)."""
    with stopped_by(stop):
        return _solve_batch(problems, options)


def _solve_batch_to_file(problems: Sequence[Problem], options: Dict[str, Any], directory: str) -> str:
    """Runs in a worker of the package's own pool: `_solve_batch`'s outcomes pickled into a
    new file of `directory`, whose path is what goes back through the pool's pipe.

    Why not the outcomes themselves: a worker killed while it writes a result larger than
    the pipe's buffer leaves a partial message in it, and CPython's ProcessPoolExecutor then
    waits for the rest forever (its manager thread blocked in ``recv``, the other workers
    on the lock the dead one held; the pool never reports itself broken). Seen as an
    occasional hang of tests/test_hostile.py's killed-worker test in CI; a pool whose workers
    return 50 MB, one killed at a random time, hung in 5 of 10 runs, and in none of 10 with
    the 50 MB going through files as here. A path is far shorter than
    ``PIPE_BUF``, so its write is atomic: the worker dies before it or after it. The file is
    written under a temporary name and renamed, so a file that exists is complete."""
    outcomes = _solve_batch(problems, options)
    path = os.path.join(directory, f"{uuid.uuid4().hex}.pickle")
    with open(path + ".part", "wb") as file:
        pickle.dump(outcomes, file, protocol=pickle.HIGHEST_PROTOCOL)
    os.replace(path + ".part", path)
    return path


def _read_outcomes(path: str) -> List[Outcome]:
    """The outcomes a worker wrote (`_solve_batch_to_file`), its file removed. Only files
    this process's pool wrote into its own temporary directory are read."""
    with open(path, "rb") as file:
        outcomes = pickle.load(file)
    os.remove(path)
    return outcomes


def _check_options(options: Dict[str, Any]) -> None:
    """Options that no problem could take raise here, once, instead of once per problem."""
    signature = inspect.signature(solve)
    try:
        signature.bind(None, **options)
    except TypeError:
        unknown = sorted(set(options) - set(signature.parameters))
        raise wrong_type(
            f"solve_many() got an unexpected keyword {shown(unknown[0])} (not a solve option)", unknown[0]
        ) from None
    if "problem" in options:
        raise wrong_type("solve_many takes the problems as its first argument, not problem=", "problem")
    if options.get("method") is not None:
        check_method(options["method"])
    if options.get("progress"):
        raise invalid("progress= is per solve; solve_many(progress=True) shows one bar over the problems", "progress")


def _workers(executor: Optional[Executor]) -> int:
    if executor is None:
        return os.cpu_count() or 1
    max_workers = getattr(executor, "_max_workers", None)  # ProcessPoolExecutor, ThreadPoolExecutor
    if isinstance(max_workers, int):
        return max_workers
    client = getattr(executor, "_client", None)  # dask.distributed's ClientExecutor
    if client is not None:
        try:
            return max(1, sum(client.nthreads().values()))
        except Exception:  # noqa: BLE001 - only a hint for the batch size
            pass
    return os.cpu_count() or 1


#: What a worker process that cannot start says, and what `solve_many` warns of then.
WORKERS_CANNOT_START = (
    "worker processes start by importing the main script, so a script that calls"
    ' solve_many must call it under `if __name__ == "__main__":` (else each worker runs the'
    " script again, solve_many included)"
)


def _worker_started(started) -> None:
    """A worker process's initializer: it runs once the worker has imported the main
    script, so a pool whose `started` is still unset has had no worker that could work."""
    started.set()


class _LocalPool:
    """A local pool (`executor`) and, for a process pool, the event its first worker to
    start sets (`started`; None for threads)."""

    def __init__(self, method: Optional[str], workers: int) -> None:
        """Threads for the methods whose solves run without the GIL (`Method.gil_free`:
        Harmony Search alone, whose Rust core releases it; 1,000 paper-size problems: 2.6 s
        on threads, 4.1 s on processes, 5.1 s in a loop); processes for every method with a
        local solver, which holds the GIL in SciPy or casadi (5.1 s on processes, 10.5 s on
        threads, 7.9 s in a loop). BENCHMARKS.md, "Many problems"."""
        self.started: Any = None
        self.executor: Executor
        if METHODS[method or "auto"].gil_free:
            self.executor = ThreadPoolExecutor(max_workers=workers)
            return
        # Each worker's solves use one BLAS thread, as every solve does (`_blas`): a thread
        # per core in every worker fought over the cores (200 paper-size problems: 9.1 s
        # instead of 1.5 s on 2 workers, BENCHMARKS.md, "Many problems").
        context = multiprocessing.get_context("spawn")
        self.started = context.Event()
        self.executor = ProcessPoolExecutor(
            max_workers=workers, mp_context=context, initializer=_worker_started, initargs=(self.started,)
        )

    def none_started(self) -> bool:
        """Whether this is a process pool none of whose workers got as far as working."""
        return self.started is not None and not self.started.is_set()


def solve_many(
    problems: Iterable[Problem],
    *,
    executor: Optional[Executor] = None,
    raise_errors: bool = False,
    batch_size: Optional[int] = None,
    progress: bool = False,
    **solve_options,
) -> List[Outcome]:
    """Solve every problem with `hstraj.solve(problem, **solve_options)`; one `Result` per
    problem, in order.

    executor : a `concurrent.futures.Executor` to run on, e.g. a Dask cluster's
        ``distributed.Client(...).get_executor()``, which spreads the problems over its
        machines. By default one worker per local core: threads for ``method="hs"`` (the
        Rust search releases the GIL), else a process pool (the local solvers hold it),
        each measured the faster (BENCHMARKS.md, "Many problems"). The pool starts its
        processes with "spawn", so a script that calls this needs the usual
        ``if __name__ == "__main__":`` guard (without it no worker can start: the problems
        are then solved here, one after another, with a RuntimeWarning that says so).
    raise_errors : by default a problem whose solve raises gets that error (an
        `HstrajError`, say) in its place in the list, and the others are solved all the same;
        a task that fails as a whole (a cluster that lost it) gives its error to each
        problem of its batch. True raises the first such error, in the problems' order,
        instead.
    batch_size : problems per task (default: the problems spread over 8 tasks per worker):
        larger batches cost less per problem, smaller ones balance the load better.
    progress : a tqdm bar over the problems.
    **solve_options : any keyword of `hstraj.solve` (``method=``, ``iterations=``, ...).

    Results come back as the problems were solved on the workers: the same values and bits
    as a `solve` call here (every solve uses one BLAS thread), with their own wall times.

    A worker process of the default pool that dies (killed, out of memory) breaks the pool,
    and every batch not finished is lost with it: those batches run again on a fresh pool,
    and what a second pool loses runs batch by batch, each on a pool of its own, so that
    only a batch that kills its worker twice gets `BrokenProcessPool` (each of its problems).
    Ctrl-C terminates the workers (it does not wait for their batches) and raises
    `KeyboardInterrupt` with ``results``: every finished outcome in its problem's place and
    None for the others. (On an executor of your own, retries are the executor's: Dask
    re-runs the tasks of a lost worker.) Without an executor, a batch so small that
    starting worker processes would cost more than it saves (the first problem, timed here,
    says so) is solved in this process.
    """
    # A spawned worker process still importing the main script (multiprocessing's own test,
    # `_check_not_importing_main`): the script has no main guard and runs again here. Starting
    # a pool from it would fail with multiprocessing's RuntimeError; this says why at once.
    if getattr(multiprocessing.current_process(), "_inheriting", False):
        raise HstrajError(f"solve_many was called as a worker process started: {WORKERS_CANNOT_START}")
    if isinstance(problems, Problem) or not hasattr(problems, "__iter__"):
        raise wrong_type(
            f"solve_many takes an iterable of problems, got {type(problems).__name__} (for one problem: solve)",
            "problems",
        )
    problems = list(problems)
    for i, problem in enumerate(problems):
        if not isinstance(problem, Problem):
            raise wrong_type(f"problems[{i}] must be an hstraj.Problem, got {type(problem).__name__}", "problems")
    _check_options(solve_options)
    if executor is not None and not isinstance(executor, Executor):
        raise wrong_type(
            f"executor must be a concurrent.futures.Executor, got {type(executor).__name__}", "executor", executor
        )
    if batch_size is not None and (isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1):
        raise invalid(f"batch_size must be a positive int, got {shown(batch_size)}", "batch_size", value=batch_size)
    raise_errors = as_flag("raise_errors", raise_errors)
    if not problems:
        return []
    bar = None
    if as_flag("progress", progress):
        from tqdm.auto import tqdm

        bar = tqdm(total=len(problems), unit="problem")
    done = _Finished(len(problems), bar)
    try:
        _solve_all(problems, executor, batch_size, solve_options, done, raise_errors)
    except KeyboardInterrupt:
        interrupted = KeyboardInterrupt("hstraj.solve_many interrupted; what finished is in .results")
        interrupted.results = list(done.outcomes)  # type: ignore[attr-defined]
        raise interrupted from None
    finally:
        if bar is not None:
            bar.close()
    # Every problem has its outcome now (a batch that could not run has its error).
    return cast(List[Outcome], list(done.outcomes))


class _Finished:
    """The outcome of every problem finished so far (None for the others), in the
    problems' order, and the progress bar over them."""

    def __init__(self, count: int, bar) -> None:
        self.outcomes: List[Optional[Outcome]] = [None] * count
        self.bar = bar

    def record(self, start: int, outcomes: List[Outcome], raise_errors: bool) -> None:
        self.outcomes[start : start + len(outcomes)] = outcomes
        if self.bar is not None:
            self.bar.update(len(outcomes))
        if raise_errors:
            self.raise_first()

    def raise_first(self) -> None:
        """The first error of the outcomes, in the problems' order, once every outcome
        before it is known (`raise_errors=True`)."""
        for outcome in self.outcomes:
            if outcome is None:
                return
            if isinstance(outcome, Exception):
                raise outcome


def _solve_all(
    problems: List[Problem],
    executor: Optional[Executor],
    batch_size: Optional[int],
    options: Dict[str, Any],
    done: _Finished,
    raise_errors: bool,
) -> None:
    """Every problem's outcome into `done`. Without an executor, for the methods that would
    start a process pool, the first problem is solved here and timed: when the rest would
    take less than the pool's start-up, they are solved here too."""
    workers = _workers(executor)
    first = 0
    if executor is None and not METHODS[options.get("method") or "auto"].gil_free and workers > 1:
        began = time.perf_counter()
        done.record(0, _solve_batch(problems[:1], options), raise_errors)
        first = 1
        if (time.perf_counter() - began) * (len(problems) - 1) <= POOL_START_UP:
            for i in range(1, len(problems)):
                done.record(i, _solve_batch([problems[i]], options), raise_errors)
            return
    rest = len(problems) - first
    if rest == 0:
        return
    size = batch_size or max(1, -(-rest // (BATCHES_PER_WORKER * workers)))
    starts = list(range(first, len(problems), size))
    batches = {start: problems[start : start + size] for start in starts}
    if executor is not None:
        _run_round(executor, starts, batches, options, done, raise_errors)
        return
    method = options.get("method")
    threads = METHODS[method or "auto"].gil_free
    stop = threading.Event()
    # A worker that dies breaks the whole pool, and every batch not finished gets
    # BrokenProcessPool. Those batches run again on a fresh pool; what a second pool loses
    # runs batch by batch on a pool of one worker, started again only after a batch broke
    # it, so that only a batch that kills its worker twice gets the error (a pool does not
    # say which batch its dead worker ran) and only such a batch costs a process's start
    # (one pool per lost batch took 8-10 s in the worker-kill tests).
    lost = starts
    with contextlib.ExitStack() as stack:
        # Processes send their outcomes through files (`_solve_batch_to_file`), threads
        # return them, and are stopped through `stop`.
        channel: Dict[str, Any] = (
            {"stop": stop}
            if threads
            else {"through": stack.enter_context(tempfile.TemporaryDirectory(prefix="hstraj-batch-"))}
        )
        for _attempt in range(2):
            if not lost:
                return
            with _own_pool(method, min(workers, len(lost)), stop) as pool:
                lost = _run_round(
                    pool.executor, lost, batches, options, done, raise_errors, keep_broken=False, **channel
                )
                if lost and pool.none_started():
                    # No worker could start (a script without the main guard: each died
                    # running it again): another pool would die the same way, three times
                    # per batch, so the batches are solved here instead.
                    warnings.warn(
                        "hstraj.solve_many: no worker process could start, so the problems were solved"
                        f" here, one after another; {WORKERS_CANNOT_START}",
                        RuntimeWarning,
                        stacklevel=3,
                    )
                    for start in lost:
                        done.record(start, _solve_batch(batches[start], options), raise_errors)
                    return
        while lost:
            with _own_pool(method, 1, stop) as pool:
                while lost and not _run_round(
                    pool.executor, [lost.pop(0)], batches, options, done, raise_errors, **channel
                ):
                    pass


def _run_round(
    pool: Executor,
    starts: List[int],
    batches: Dict[int, List[Problem]],
    options: Dict[str, Any],
    done: _Finished,
    raise_errors: bool,
    keep_broken: bool = True,
    through: Optional[str] = None,
    stop: Optional[threading.Event] = None,
) -> List[int]:
    """The batches at `starts` on `pool`, each outcome recorded as it finishes (a failed task
    gives its error to each of its problems). Returns the batches lost to a broken process
    pool, which are recorded as such (the error for each of their problems) only when
    `keep_broken`. `through` is set for the package's own pools (`_own_pool`): the
    directory their workers write their outcomes to (`_solve_batch_to_file`); `stop`, for
    the package's own thread pools, the event that stops their searches
    (`_solve_batch_stoppable`). Left early, it cancels the tasks not
    started, unless the pool is its own (`_own_pool` then terminates it: a cancelled task of
    a pool that breaks made Python 3.11's pool print InvalidStateError)."""
    owned = through is not None or stop is not None
    task: Any = _solve_batch
    extra: tuple = ()
    if through is not None:
        task, extra = _solve_batch_to_file, (through,)
    elif stop is not None:
        task, extra = _solve_batch_stoppable, (stop,)
    futures: Dict["Future[Any]", int] = {pool.submit(task, batches[start], options, *extra): start for start in starts}
    lost: List[int] = []
    try:
        for future in as_completed(futures):
            start = futures[future]
            try:
                outcomes = future.result() if through is None else _read_outcomes(future.result())
            except BrokenProcessPool as err:
                lost.append(start)
                if not keep_broken:
                    continue
                outcomes = [err] * len(batches[start])
            except Exception as err:  # noqa: BLE001 - the task itself failed (a worker lost, ...)
                outcomes = [err] * len(batches[start])
            done.record(start, outcomes, raise_errors)
    finally:
        if not owned:
            for future in futures:
                future.cancel()
    return sorted(lost)


@contextlib.contextmanager
def _own_pool(method: Optional[str], workers: int, stop: threading.Event) -> Iterator[_LocalPool]:
    """A local pool (`_LocalPool`) that is gone when the block is left: left early (Ctrl-C,
    an error raised), its processes are terminated, not waited for, and `stop` is set, which
    stops the searches of its threads."""
    pool = _LocalPool(method, workers)
    try:
        yield pool
    except BaseException:
        stop.set()
        _terminate(pool.executor)
        raise
    pool.executor.shutdown(wait=True)


def _terminate(pool: Executor) -> None:
    """Stops `pool` at once: its worker processes killed, its queued tasks cancelled."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for process in processes:
        process.terminate()
    if processes:
        # CPython before 3.12 (gh-94777): the call queue's feeder thread, blocked writing to a
        # pipe no worker reads any more, held the pool's manager thread and so the
        # interpreter's exit forever (a Ctrl-C of 2,000 problems on 3.9 hung at exit).
        # Closing the parent's read end makes those writes fail, as 3.12's own fix does.
        reader = getattr(getattr(pool, "_call_queue", None), "_reader", None)
        if reader is not None:
            reader.close()
    # Not `cancel_futures`: the tasks not started end as the broken pool's, uncancelled.
    pool.shutdown(wait=False, cancel_futures=not processes)
    # Reaped, so that none outlives the call: a terminated worker exits in milliseconds.
    for process in processes:
        process.join(timeout=1.0)
