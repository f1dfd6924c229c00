"""The failures a hostile-user probe found (issue 17), one test per class of bug: resource
bombs, aborts, errors that are not `HstrajError`, values taken that should be refused. Each
test failed on the code before its fix."""

import numpy as np
import pytest

import hstraj
from hstraj import InvalidArgumentError

P = hstraj.paper_problem()


@pytest.fixture(scope="module")
def trajectory():
    return hstraj.solve(P).trajectory


# -- sampling that cannot fit raises, before allocating (it aborted the interpreter) ------


@pytest.mark.parametrize(
    "export",
    [
        lambda t, tmp: t.to_csv(tmp / "x.csv", dt=t.duration / 9.9e8),
        lambda t, tmp: t.to_joint_trajectory(dt=1e-7),
        lambda t, tmp: t.sample_uniform(1e-300),
        lambda t, tmp: t.to_joint_trajectory(dt=t.duration / 1e6),
    ],
)
def test_sampling_that_cannot_fit_names_dt_the_count_and_the_bytes(trajectory, tmp_path, export):
    with pytest.raises(InvalidArgumentError, match=r"dt = .* asks for \d+ samples \(.*B\).*use a larger dt") as err:
        export(trajectory, tmp_path)
    assert err.value.quantity == "dt"


def test_too_many_sample_times_raise_before_allocating(trajectory):
    with pytest.raises(InvalidArgumentError, match=r"asks for 600000000 sample values \(19.2 GB\)"):
        trajectory.sample(np.zeros(100_000_000))


def test_a_rosbag_that_cannot_fit_raises_before_writing(trajectory, tmp_path):
    pytest.importorskip("rosbags")
    with pytest.raises(InvalidArgumentError, match="dt = "):
        trajectory.to_rosbag(tmp_path / "bag", dt=trajectory.duration / 9.9e8)
    assert not (tmp_path / "bag").exists()


def test_sampling_within_the_budget_still_works(trajectory):
    # 100,000 samples at 6 joints: 20 MB.
    assert len(trajectory.sample_uniform(trajectory.duration / 99_999.5)) == 100_001


# -- Harmony Search with free knots is never slower than its start ------------------------


def test_harmony_search_at_the_most_free_knots_is_never_slower_than_its_start():
    # The start (the pre-search's motion with 1000 knots per interval inserted on it) has
    # intervals 390 times apart, more than the search's interval ratios span: clamped into
    # them it was a 466.9 s motion, returned as the result.
    problem = P.with_free_knots(1000)
    result = hstraj.solve(problem, method="hs", iterations=2000, seed=0)
    pre_search = hstraj.solve(P, method="hs", iterations=200, seed=0)
    assert result.feasible
    assert result.total_time <= pre_search.total_time * (1 + 1e-12)
