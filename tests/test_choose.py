"""The method table of `solve` (`_solve.METHODS`), its one option check and the default's
choice (`_solve.choose`), tested without solving."""

import inspect
import types

import numpy as np
import pytest

import hstraj
from helpers import random_problem
from hstraj import _solve


def test_the_default_chooses_by_free_knots_search_settings_and_size():
    small, long = random_problem(1, 2, _solve.AUTO_HS_UP_TO), random_problem(2, 2, _solve.AUTO_HS_UP_TO + 1)
    assert _solve.choose(small, wants_search=False) == "portfolio"
    assert _solve.choose(long, wants_search=False) == "long path"
    assert _solve.choose(small.with_free_knots(1), wants_search=False) == "free knots"
    assert _solve.choose(long.with_free_knots(1), wants_search=False) == "free knots"
    assert _solve.choose(long, wants_search=True) == "hybrid"


def test_the_table_is_read_only_and_names_every_method_solve_takes():
    with pytest.raises(TypeError):
        _solve.METHODS["mine"] = _solve.METHODS["hs"]  # type: ignore[index]
    assert isinstance(_solve.METHODS, types.MappingProxyType)
    assert list(_solve.METHODS) == ["auto", "hs", "sqp", "ipopt", "hybrid"]
    # Every keyword a method takes is a keyword of `solve`, and every keyword of `solve`
    # but the method itself is taken by some method.
    parameters = set(inspect.signature(hstraj.solve).parameters) - {"problem", "method"}
    taken = set().union(*(spec.keywords for spec in _solve.METHODS.values()))
    assert taken == parameters
    assert [m for m, spec in _solve.METHODS.items() if spec.gil_free] == ["hs"]


def test_the_search_settings_are_the_cores_list():
    fields = hstraj.HarmonyConfig.FIELDS
    assert isinstance(fields, tuple)
    assert list(fields) == list(hstraj.HarmonyConfig().to_dict())
    assert set(fields) <= set(inspect.signature(hstraj.solve).parameters)


@pytest.mark.parametrize(
    "method, keyword, takers",
    [
        ("sqp", "hms", "'auto', 'hs', 'hybrid'"),
        ("ipopt", "time_limit", "'auto', 'hs', 'hybrid'"),
        ("hs", "x0", "'auto', 'sqp', 'ipopt'"),
        ("hybrid", "x0", "'auto', 'sqp', 'ipopt'"),
    ],
)
def test_one_check_refuses_what_a_method_does_not_take(method, keyword, takers):
    with pytest.raises(hstraj.InvalidArgumentError, match=f"{keyword} does not apply to method='{method}'") as err:
        # `seed` first where the method takes it: the check names the first one it refuses.
        _solve.check_options(method, ["seed", keyword] if method in ("hs", "hybrid") else [keyword])
    assert takers in str(err.value) and err.value.quantity == keyword


def test_history_points_is_a_search_setting_of_solve():
    r = hstraj.solve(hstraj.paper_problem(), method="hs", iterations=2_000, history_points=7)
    # One point every iterations / history_points, and the first and the last.
    assert r.settings["history_points"] == 7 and len(r.history) <= 7 + 2
    assert np.all(np.diff(r.history) <= 0)
