"""The test session runs numba's loops on one thread: the suite is one process on a
2-core machine (threads would only contend), and one thread compiles only the serial
builds of the pair loops (the threaded builds are tested where a test asks for them).
Set before any test module imports numba; an explicit NUMBA_NUM_THREADS wins."""

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
