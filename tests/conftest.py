"""The fixtures of the Python tests (what they share otherwise is in `helpers`)."""

import signal

import pytest

import hstraj
from helpers import CASES

# The Ctrl-C tests send SIGINT to child interpreters and to this one. A run started with
# SIGINT ignored (a background job of a shell without job control, as `(cmd &)` in a
# script) would pass that on: an interpreter that starts with SIGINT ignored installs no
# KeyboardInterrupt handler, and its children inherit the ignoring through exec, so those
# tests failed for the way the run was started (8 of them, "the child did not stop on
# SIGINT"), not for the code. With the handler installed here, the children start with
# SIGINT's default disposition, as from a terminal.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(params=range(len(CASES)), ids=lambda i: f"case{i}")
def case(request):
    return CASES[request.param]


@pytest.fixture(scope="session")
def paper():
    return hstraj.paper_problem()
