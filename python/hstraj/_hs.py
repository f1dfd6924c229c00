"""The Harmony Search back end: the core's search (`rust/harmony.rs`, `rust/search.rs`)
from Python, with its progress bar and time limit, its best run as a `Result`."""

from __future__ import annotations

import time

from ._core import HarmonyConfig, SearchRun
from ._problem import Problem
from ._result import Result, Status, best_of


def _run_result(problem: Problem, run: SearchRun, settings: dict, wall_time: float) -> Result:
    return Result(
        problem,
        problem.variables(run.intervals, run.free_positions),
        method="hs",
        status=Status(run.status),
        nit=run.iterations,
        nfev=run.evaluations,
        history=run.history,
        history_iterations=run.history_iterations,
        seed=run.seed,
        wall_time=wall_time,
        settings={**settings, "seed": run.seed},
    )


def harmony_search(
    problem: Problem,
    config: HarmonyConfig,
    *,
    time_limit=None,
    progress: bool = False,
    starts=None,
    fill_memory: bool = False,
) -> Result:
    """Harmony Search runs of `config` on `problem`, the best of them as a `Result`; `starts`
    (decision vectors, one per row) are put in every run's memory (in turn in every member
    of it with `fill_memory`)."""
    bar = None
    callback = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=config.iterations * config.runs, unit="it", unit_scale=True, desc="hstraj")

        def callback(done: int) -> None:
            bar.update(done - bar.n)

    start = time.perf_counter()
    try:
        raw_runs = problem._core.harmony_search(
            config, time_limit=time_limit, progress=callback, starts=starts, fill_memory=fill_memory
        )
        if bar is not None:
            bar.update(bar.total - bar.n)  # the last poll comes before the end of the run
    finally:
        if bar is not None:
            bar.close()
    wall_time = time.perf_counter() - start
    recorded = config.to_dict()
    if time_limit is not None:
        recorded["time_limit"] = time_limit
    results = [_run_result(problem, run, recorded, wall_time) for run in raw_runs]
    # Feasibility first, then objective, as the core ranks them.
    best = best_of(results)
    if len(results) > 1:
        best = Result(
            problem,
            best.x,
            method="hs",
            status=best.status,
            nit=sum(r.nit for r in results),
            nfev=sum(r.nfev for r in results),
            history=best.history,
            history_iterations=best.history_iterations,
            seed=best.seed,
            wall_time=wall_time,
            runs=tuple(results),
            settings=recorded,
        )
    if best.status == Status.INTERRUPTED:
        interrupted = KeyboardInterrupt("hstraj.solve interrupted; the best point so far is in .result")
        interrupted.result = best  # type: ignore[attr-defined]
        raise interrupted
    return best
