"""Serial builds of threaded numba kernels."""

from __future__ import annotations

import types


def serial_copy(fn):
    """``fn`` under another name, for its serial build. Numba's on-disk cache keys a
    function by module, qualified name and line, not by its compile flags: two builds of
    one Python function (threaded and serial) share one cache entry, and whichever was
    saved last is loaded for both (the serial path then ran the threaded code, with all
    its threads, on a busy machine 10-15x slower)."""
    g = types.FunctionType(fn.__code__, fn.__globals__, fn.__name__ + "_serial", fn.__defaults__,
                           fn.__closure__)
    g.__qualname__ = fn.__qualname__ + "_serial"
    g.__doc__ = fn.__doc__
    return g
