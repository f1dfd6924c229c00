"""The fixtures of the Python tests (what they share otherwise is in `helpers`)."""

import pytest

import hstraj
from helpers import CASES


@pytest.fixture(params=range(len(CASES)), ids=lambda i: f"case{i}")
def case(request):
    return CASES[request.param]


@pytest.fixture(scope="session")
def paper():
    return hstraj.paper_problem()
