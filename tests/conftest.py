"""Each test runs numba's loops on one thread of the test process (the slosh FMU's own
default, ``num_threads = 1``), except the tests marked ``threads``, which check the
threaded pair loops with every thread numba has. One thread builds only the serial
versions where a test does not ask for the threaded ones, and a suite on a busy machine
does not stall on contended threads."""

import numba
import pytest


@pytest.fixture(autouse=True)
def _numba_threads(request):
    wanted = numba.config.NUMBA_NUM_THREADS if request.node.get_closest_marker("threads") else 1
    previous = numba.get_num_threads()
    numba.set_num_threads(wanted)
    yield
    numba.set_num_threads(previous)
