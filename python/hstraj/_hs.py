"""The Harmony Search back end: the core's search (`rust/harmony.rs`, `rust/search.rs`)
from Python, with its progress bar and time limit, its best run as a `Run`."""

from __future__ import annotations

import contextlib
import dataclasses
import threading
import time
from typing import Any, Callable, ClassVar, FrozenSet, Iterator, Mapping, Optional, Tuple

import numpy as np

from . import _budget
from ._core import HarmonyConfig, SearchRun
from ._errors import wrong_type
from ._problem import Problem
from ._run import Run, Status, best_of
from ._validate import as_flag, as_time_limit


@dataclasses.dataclass(frozen=True)
class SearchOptions:
    """The options of a Harmony Search (and of the methods that run one): its settings, the
    time limit in seconds (None: none) and the progress bar; `given` says whether the
    caller gave any of them but the time limit (the default method's choice,
    `_solve.choose`, depends on it: a time limit alone is no reason to search, the default
    keeps its own strategy within it)."""

    settings: HarmonyConfig = dataclasses.field(default_factory=HarmonyConfig)
    time_limit: Optional[float] = None
    progress: bool = False
    given: bool = False

    #: The keywords of `solve` these options are made from (`from_keywords`): every field of
    #: `HarmonyConfig` (the core's one list of them), a whole `config`, the time limit and
    #: the progress bar.
    KEYWORDS: ClassVar[FrozenSet[str]] = frozenset(HarmonyConfig.FIELDS) | {"config", "time_limit", "progress"}

    @classmethod
    def from_keywords(cls, given: Mapping[str, Any]) -> "SearchOptions":
        """The options of `solve`'s keywords `given` (those not None, each in `KEYWORDS`):
        `config` (default `HarmonyConfig()`) with the settings given replacing its fields."""
        config = given.get("config")
        fields = {name: value for name, value in given.items() if name in HarmonyConfig.FIELDS}
        if config is None:
            settings = HarmonyConfig(**fields)
        elif isinstance(config, HarmonyConfig):
            settings = config.replace(**fields) if fields else config
        else:
            raise wrong_type(f"config must be an hstraj.HarmonyConfig, got {type(config).__name__}", "config")
        return cls(
            settings,
            as_time_limit(given.get("time_limit")),
            as_flag("progress", given.get("progress", False)),
            given=any(name != "time_limit" for name in given),
        )


#: The event that stops this thread's searches (`stopped_by`), where one is set.
_stop = threading.local()


@contextlib.contextmanager
def stopped_by(event: threading.Event) -> Iterator[None]:
    """Within it, this thread's Harmony Searches stop, as on Ctrl-C, once `event` is set.
    For searches on worker threads (`solve_many`'s threads for method="hs"), which a Ctrl-C
    does not reach: signals go to the main thread, and without this its searches ran on to
    their last iteration after a Ctrl-C had ended the batch (and the interpreter's exit
    waited for them)."""
    _stop.event = event
    try:
        yield
    finally:
        _stop.event = None


#: Set on a thread whose solves each get one core, no more (`one_thread_per_solve`).
_serial = threading.local()


@contextlib.contextmanager
def one_thread_per_solve() -> Iterator[None]:
    """Within it, `InBackground` runs its work in the calling thread, before returning: for
    `solve_many`'s workers, where every core already has a solve of its own (a second
    thread per solve there measured slower: 1,000 paper-size problems on 2 workers took
    5.4-5.8 s against 5.3-5.4 s)."""
    before = getattr(_serial, "on", False)
    _serial.on = True
    try:
        yield
    finally:
        _serial.on = before


class InBackground:
    """`work` (a Harmony Search: the core releases the GIL while it runs) on a thread of its
    own, beside what this thread does meanwhile (an SLSQP solve, say); `result` waits for its
    run. `stop` stops its searches as a Ctrl-C would (`stopped_by`: signals reach only the
    main thread), and a Ctrl-C during `result`'s wait does so too: the run is then
    interrupted, with the best point so far. Within `one_thread_per_solve` the work is done
    at once, in this thread."""

    def __init__(self, work: Callable[[], Run]) -> None:
        self._stop = threading.Event()
        self._outcome: Optional[Tuple[Optional[Run], Optional[BaseException]]] = None
        self._thread: Optional[threading.Thread] = None
        if getattr(_serial, "on", False):
            self._outcome = (work(), None)
        else:
            self._thread = threading.Thread(target=self._work, args=(work,), name="hstraj-search", daemon=True)
            self._thread.start()

    def _work(self, work: Callable[[], Run]) -> None:
        try:
            with stopped_by(self._stop):
                self._outcome = (work(), None)
        except BaseException as err:  # noqa: BLE001 - raised again by `result`, in the caller's thread
            self._outcome = (None, err)

    def stop(self) -> None:
        self._stop.set()

    def result(self) -> Run:
        interrupted = False
        if self._thread is not None:
            try:
                self._thread.join()
            except KeyboardInterrupt:
                interrupted = True
                self._stop.set()
                self._thread.join()
        assert self._outcome is not None
        run, error = self._outcome
        if error is not None:
            raise error
        assert run is not None
        # A search that ended before it saw the stop still carries the Ctrl-C.
        return dataclasses.replace(run, status=Status.INTERRUPTED) if interrupted else run


def _as_run(problem: Problem, run: SearchRun, settings: dict, wall_time: float) -> Run:
    return Run(
        problem,
        np.concatenate([run.intervals, run.positions]),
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
) -> Run:
    """Harmony Search runs of `config` on `problem`, the best of them as a `Run`; `starts`
    (decision vectors, one per row) are put in every run's memory (in turn in every member
    of it with `fill_memory`). A Ctrl-C stops the runs: the best point so far, interrupted."""
    bar = None
    callback = None
    stop: Optional[threading.Event] = getattr(_stop, "event", None)
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=config.iterations * config.runs, unit="it", unit_scale=True, desc="hstraj")

    if bar is not None or stop is not None:

        def callback(done: int) -> None:
            # Called by the core every 20 ms; a KeyboardInterrupt raised here stops the runs
            # as a Ctrl-C does (their best points, interrupted).
            if stop is not None and stop.is_set():
                raise KeyboardInterrupt
            if bar is not None:
                bar.update(done - bar.n)

    # Within a composite strategy's deadline (`_budget`), no longer than the time left.
    time_limit = _budget.stage_limit(time_limit)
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
    results = [_as_run(problem, run, recorded, wall_time) for run in raw_runs]
    # Feasibility first, then objective, as the core ranks them.
    best = best_of(results)
    if len(results) > 1:
        best = Run(
            problem,
            best.x,
            method="hs",
            # Interrupted if any run was: a Ctrl-C stops the runs after it, whichever is best.
            status=Status.INTERRUPTED if any(r.interrupted for r in results) else best.status,
            nit=sum(r.nit for r in results),
            nfev=sum(r.nfev for r in results),
            history=best.history,
            history_iterations=best.history_iterations,
            seed=best.seed,
            wall_time=wall_time,
            runs=tuple(results),
            settings=recorded,
        )
    return best
