"""Session-wide test settings.

The FMU tests load pythonfmu FMUs into this interpreter through fmpy. Their shared
libraries' teardown at interpreter exit sometimes corrupts the heap ("corrupted
double-linked list", SIGABRT) after every test has passed — measured in 1 to 2 of 3 runs of
the FMU test files, with and without this session's changes. Until the cause in the
FMU/host teardown is found, the test process leaves with os._exit once pytest has written
everything, with pytest's own exit status, so that a teardown crash cannot turn a passing
run red (nor hide a failing one).
"""

import os
import sys

import pytest

_EXIT_STATUS = [0]


def pytest_sessionfinish(session, exitstatus):
    _EXIT_STATUS[0] = int(exitstatus)


@pytest.hookimpl(trylast=True)
def pytest_unconfigure(config):
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(_EXIT_STATUS[0])
