"""hstraj.solve_many: order, errors in place, executors (threads, processes, a real Dask
LocalCluster), and its argument checks."""

import pickle
import subprocess
import sys
from concurrent.futures import Future, ThreadPoolExecutor
from concurrent.futures.process import BrokenProcessPool

import numpy as np
import pytest

import hstraj


def paper_like(count, seed=0):
    rng = np.random.default_rng(seed)
    paper = hstraj.paper_problem()
    w = np.asarray(paper.waypoints)
    return [
        hstraj.Problem(
            w + rng.uniform(-20, 20, size=w.shape), paper.max_velocity, paper.max_acceleration, paper.max_jerk
        )
        for _ in range(count)
    ]


@pytest.fixture(scope="module")
def batch():
    return paper_like(6)


@pytest.fixture(scope="module")
def expected(batch):
    return [hstraj.solve(p, method="sqp").total_time for p in batch]


def totals(outcomes):
    return [o.total_time for o in outcomes]


def test_threads_keep_the_order_and_the_values(batch, expected):
    with ThreadPoolExecutor(2) as pool:
        outcomes = hstraj.solve_many(batch, executor=pool, method="sqp", batch_size=1)
    assert totals(outcomes) == expected
    assert [o.problem for o in outcomes] == batch


def test_a_small_batch_is_solved_here(batch, expected, monkeypatch):
    # Six SLSQP solves take milliseconds: starting worker processes would cost more.
    def no_pool(*args):
        raise AssertionError("a pool was started")

    monkeypatch.setattr(hstraj._batch, "_LocalPool", no_pool)
    assert totals(hstraj.solve_many(batch, method="sqp")) == expected


def test_the_default_process_pool(batch, expected, monkeypatch):
    monkeypatch.setattr(hstraj._batch, "POOL_START_UP", 0.0)  # as for a batch worth a pool
    outcomes = hstraj.solve_many(batch, method="sqp")
    assert all(isinstance(o, hstraj.Result) for o in outcomes)
    # One BLAS thread per worker against this process's own: SLSQP's rounding may differ.
    np.testing.assert_allclose(totals(outcomes), expected, rtol=1e-12)


def test_an_error_stays_in_its_place_or_is_raised(batch, monkeypatch):
    # x0 has one value per interval: right for the paper-size problems (5 intervals), wrong
    # for one with 2 via-points (3), which fails in its solve, on a worker, alone.
    short = hstraj.Problem([[0.0, 0.0], [10.0, -5.0]], 50.0, 100.0, 500.0)
    x0 = np.full(5, 1.0)
    with ThreadPoolExecutor(2) as pool:
        outcomes = hstraj.solve_many([batch[0], short, batch[1]], executor=pool, method="sqp", x0=x0, batch_size=1)
        assert isinstance(outcomes[0], hstraj.Result) and outcomes[0].feasible
        assert isinstance(outcomes[1], hstraj.InvalidArgumentError) and outcomes[1].quantity == "x0"
        assert isinstance(outcomes[2], hstraj.Result) and outcomes[2].feasible
        assert outcomes[0].total_time == hstraj.solve(batch[0], method="sqp", x0=x0).total_time
        with pytest.raises(hstraj.InvalidArgumentError, match="x0"):
            hstraj.solve_many([batch[0], short, batch[1]], executor=pool, method="sqp", x0=x0, raise_errors=True)
    # The same through the default process pool: the error crosses the process boundary.
    monkeypatch.setattr(hstraj._batch, "POOL_START_UP", 0.0)
    outcomes = hstraj.solve_many([batch[0], short, batch[1]], method="sqp", x0=x0, batch_size=1)[1:]
    assert isinstance(outcomes[0], hstraj.InvalidArgumentError) and outcomes[0].quantity == "x0"
    assert isinstance(outcomes[1], hstraj.Result)


def test_arguments_are_checked_before_any_work(batch):
    with pytest.raises(hstraj.ArgumentTypeError, match=r"problems\[1\]"):
        hstraj.solve_many([batch[0], "not a problem"])
    with pytest.raises(hstraj.ArgumentTypeError, match="iteration"):
        hstraj.solve_many(batch, iteration=5)
    with pytest.raises(hstraj.InvalidArgumentError, match="method"):
        hstraj.solve_many(batch, method="newton")
    with pytest.raises(hstraj.ArgumentTypeError, match="executor"):
        hstraj.solve_many(batch, executor="dask")
    with pytest.raises(hstraj.InvalidArgumentError, match="batch_size"):
        hstraj.solve_many(batch, batch_size=0)
    assert hstraj.solve_many([]) == []


def test_results_and_errors_pickle(batch):
    # What crosses a process or machine boundary.
    result = hstraj.solve(batch[0], method="sqp")
    again = pickle.loads(pickle.dumps(result))
    assert again.total_time == result.total_time and again.problem == result.problem
    error = hstraj.InvalidArgumentError("x0 bad", quantity="x0", value=3)
    assert pickle.loads(pickle.dumps(error)).quantity == "x0"


def test_on_a_dask_local_cluster(batch, expected):
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
        distributed.Client(cluster) as client,
    ):
        outcomes = hstraj.solve_many(batch, executor=client.get_executor(), method="sqp")
        assert len(client.scheduler_info()["workers"]) == 2
    assert all(isinstance(o, hstraj.Result) and o.feasible for o in outcomes)
    np.testing.assert_allclose(totals(outcomes), expected, rtol=1e-12)


def test_harmony_search_on_the_default_threads_is_bit_identical(batch, capsys):
    outcomes = hstraj.solve_many(batch, method="hs", iterations=3000, seed=4, progress=True)
    assert totals(outcomes) == [hstraj.solve(p, method="hs", iterations=3000, seed=4).total_time for p in batch]
    assert "6/6" in capsys.readouterr().err  # the bar over the problems


class LosesOneTask(ThreadPoolExecutor):
    """An executor whose second task fails as a whole, as when a worker process dies."""

    def __init__(self):
        super().__init__(2)
        self.submitted = 0

    def submit(self, fn, *args, **kwargs):
        self.submitted += 1
        if self.submitted == 2:
            lost = Future()
            lost.set_exception(BrokenProcessPool("a worker died"))
            return lost
        return super().submit(fn, *args, **kwargs)


def test_a_lost_task_costs_only_its_own_problems(batch, expected):
    with LosesOneTask() as pool:
        outcomes = hstraj.solve_many(batch, executor=pool, method="sqp", batch_size=2)
    assert [type(o).__name__ for o in outcomes] == ["Result", "Result", "BrokenProcessPool", "BrokenProcessPool"] + [
        "Result"
    ] * 2
    assert totals([outcomes[i] for i in (0, 1, 4, 5)]) == [expected[i] for i in (0, 1, 4, 5)]
    with LosesOneTask() as pool, pytest.raises(BrokenProcessPool):
        hstraj.solve_many(batch, executor=pool, method="sqp", batch_size=2, raise_errors=True)


UNGUARDED_SCRIPT = """
import hstraj
from hstraj import _batch

_batch.POOL_START_UP = 0.0  # a pool, as for a batch worth one
problems = [hstraj.paper_problem().with_free_knots(0)] * 4
results = hstraj.solve_many(problems, method="sqp")  # no `if __name__ == "__main__":`
print("results:", [type(r).__name__ for r in results])
"""


def test_a_script_without_the_main_guard_gets_its_results_and_is_told_why(tmp_path):
    # Each spawned worker ran the script again and died; the batch came back as
    # BrokenProcessPool in place of 3 of 4 results after three tries per batch (22 s).
    script = tmp_path / "unguarded.py"
    script.write_text(UNGUARDED_SCRIPT)
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "results: ['Result', 'Result', 'Result', 'Result']"
    assert "RuntimeWarning: hstraj.solve_many: no worker process could start" in out.stderr
    assert 'if __name__ == "__main__":' in out.stderr
    # What each worker said as it died: hstraj's error, not multiprocessing's.
    assert "HstrajError: solve_many was called as a worker process started" in out.stderr
