"""Many problems at once: `solve_many`, on the local cores or on any
`concurrent.futures.Executor` (a Dask cluster's ``Client.get_executor()``, a
`ProcessPoolExecutor`, ...)."""

from __future__ import annotations

import inspect
import multiprocessing
import os
import time
from concurrent.futures import Executor, Future, ProcessPoolExecutor, ThreadPoolExecutor
from typing import Any, Dict, Generator, Iterable, List, Optional, Sequence, Union

from ._errors import invalid, shown, wrong_type
from ._problem import Problem
from ._result import Result
from ._solve import check_method, solve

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


def _one_thread_per_worker() -> None:
    """The pool's initializer: one BLAS thread per worker process. Each worker is one of the
    cores already; with numpy's OpenBLAS starting a thread per core in every worker, SLSQP's
    small dense solves fought over the cores: 200 paper-size problems took 9.1 s on 2 workers
    instead of 1.5 s (BENCHMARKS.md, "Many problems"). Dask's workers do the same through
    their environment. threadpoolctl sets it at run time, after numpy has loaded."""
    from threadpoolctl import threadpool_limits

    threadpool_limits(1)


def _solve_batch(problems: Sequence[Problem], options: Dict[str, Any]) -> List[Outcome]:
    """Runs in the worker: each problem's result, or the error it raised, in order."""
    outcomes: List[Outcome] = []
    for problem in problems:
        try:
            outcomes.append(solve(problem, **options))
        except Exception as err:  # noqa: BLE001 - returned in the problem's place, by design
            outcomes.append(err)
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


def _local_pool(method: Optional[str], workers: int) -> Executor:
    """Threads for Harmony Search alone, whose Rust core releases the GIL (1,000 paper-size
    problems: 2.6 s on threads, 4.1 s on processes, 5.1 s in a loop); processes for every
    method with a local solver, which holds the GIL in SciPy or casadi (5.1 s on processes,
    10.5 s on threads, 7.9 s in a loop). BENCHMARKS.md, "Many problems"."""
    if method == "hs":
        return ThreadPoolExecutor(max_workers=workers)
    return ProcessPoolExecutor(
        max_workers=workers, mp_context=multiprocessing.get_context("spawn"), initializer=_one_thread_per_worker
    )


def _advance(bar, count: int):
    """A done-callback that moves the progress bar by one batch."""
    return lambda _future: bar.update(count)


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
        ``if __name__ == "__main__":`` guard.
    raise_errors : by default a problem whose solve raises gets that error (an
        `HstrajError`, say) in its place in the list, and the others are solved all the same;
        a task that fails as a whole (a worker process that died, a cluster that lost it)
        gives its error to each problem of its batch. True raises the first such error, in
        the problems' order, instead.
    batch_size : problems per task (default: the problems spread over 8 tasks per worker):
        larger batches cost less per problem, smaller ones balance the load better.
    progress : a tqdm bar over the problems.
    **solve_options : any keyword of `hstraj.solve` (``method=``, ``iterations=``, ...).

    Results come back as the problems were solved on the workers: the same values as a
    `solve` call here, with their own wall times. Without an executor, a batch so small that
    starting worker processes would cost more than it saves (the first problem, timed here,
    says so) is solved in this process.
    """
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
    if not problems:
        return []
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(problems), unit="problem")
    chunks = _outcomes_in_order(problems, executor, batch_size, solve_options, bar)
    try:
        outcomes: List[Outcome] = []
        for chunk in chunks:
            for outcome in chunk:
                if raise_errors and isinstance(outcome, Exception):
                    raise outcome
                outcomes.append(outcome)
        return outcomes
    finally:
        chunks.close()  # an early exit (an error raised, Ctrl-C) shuts the pool down now
        if bar is not None:
            bar.close()


def _outcomes_in_order(
    problems: List[Problem], executor: Optional[Executor], batch_size: Optional[int], options: Dict[str, Any], bar
) -> Generator[List[Outcome], None, None]:
    """The outcomes, a batch at a time, in the problems' order. Without an executor, for the
    methods that would start a process pool, the first problem is solved here and timed: when
    the rest would take less than the pool's start-up, they are solved here too."""
    workers = _workers(executor)
    rest = problems
    if executor is None and options.get("method") != "hs" and workers > 1:
        began = time.perf_counter()
        yield _advanced(bar, _solve_batch(problems[:1], options))
        rest = problems[1:]
        if (time.perf_counter() - began) * len(rest) <= POOL_START_UP:
            for problem in rest:
                yield _advanced(bar, _solve_batch([problem], options))
            return
        if not rest:
            return
    size = batch_size or max(1, -(-len(rest) // (BATCHES_PER_WORKER * workers)))
    batches = [rest[i : i + size] for i in range(0, len(rest), size)]
    pool = _local_pool(options.get("method"), min(workers, len(batches))) if executor is None else executor
    futures: List[Future] = []
    try:
        futures = [pool.submit(_solve_batch, batch, options) for batch in batches]
        if bar is not None:
            for future, batch in zip(futures, batches):
                future.add_done_callback(_advance(bar, len(batch)))
        for future, batch in zip(futures, batches):
            try:
                yield future.result()
            except Exception as err:  # noqa: BLE001 - the task itself failed (a worker died, ...)
                # Its problems get that error; the other batches' results are kept.
                yield [err] * len(batch)
    finally:
        for future in futures:
            future.cancel()
        if executor is None:
            pool.shutdown(wait=True, cancel_futures=True)


def _advanced(bar, outcomes: List[Outcome]) -> List[Outcome]:
    """`outcomes`, after moving the progress bar (if any) by their number."""
    if bar is not None:
        bar.update(len(outcomes))
    return outcomes
