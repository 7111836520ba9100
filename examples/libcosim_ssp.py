"""Run the shipped SSP system of paper case C in libcosim, an FMI host other than fmpy.

``python build_fmu.py --out dist`` writes ``dist/paper-c.ssd``: SloshTank.fmu and
RigidTank.fmu with same-named variables connected and case C's parameters bound (tank B's
liquid, a 100 kg/m tank, 30 sin(pi t) N/m). libcosim (libcosimpy) reads it unchanged and
runs it with its fixed-step algorithm. A non-Python host needs libpython on its library
path for the Python FMUs; this script re-runs itself with ``LD_PRELOAD`` set to it.

    python build_fmu.py --out dist
    python examples/libcosim_ssp.py [--ssd dist/paper-c.ssd] [--step 0.001] [--duration 1]

The step: the file asks for 5 ms, but this light tank's ``max_communication_step`` (the
tank-wall limit, docs/fmu.md) is about 1 ms, which libcosim does not read; 1 ms is the
default here.
"""

import argparse
import os
import sys
import sysconfig
from pathlib import Path

from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver


def libpython() -> str | None:
    """This interpreter's shared libpython, or None if it has none."""
    name = sysconfig.get_config_var("LDLIBRARY") or ""
    path = Path(sysconfig.get_config_var("LIBDIR") or "", name)
    return str(path) if ".so" in name and path.is_file() else None


def run(ssd, step, duration):
    log_output_level(CosimLogLevel.ERROR)
    step_ns = round(step * 1e9)
    execution = CosimExecution.from_ssp_file(str(Path(ssd).resolve()), step_ns)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    index = {name: execution.slave_index_from_instance_name(name) for name in ("slosh", "tank")}
    refs = {name: {v.name.decode(): v.reference for v in execution.slave_variables(i)}
            for name, i in index.items()}
    rows = []
    for k in range(round(duration / step)):
        if not execution.step(1):
            raise RuntimeError(f"libcosim step {k + 1} failed")
        x, vx = observer.last_real_values(index["tank"], [refs["tank"]["x"], refs["tank"]["vx"]])
        (fx,) = observer.last_real_values(index["slosh"], [refs["slosh"]["slosh_Fx"]])
        rows.append(((k + 1) * step, x, vx, fx))
        if (k + 1) % round(0.1 / step) == 0:
            print(f"t = {(k + 1) * step:.2f} s: x = {x:.6f} m, vx = {vx:.6f} m/s, slosh_Fx = {fx:.3f} N")
    return rows


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ssd", default="dist/paper-c.ssd", help="the SSP system structure file")
    p.add_argument("--step", type=float, default=0.001, help="communication step (s)")
    p.add_argument("--duration", type=float, default=1.0, help="simulated time (s)")
    a = p.parse_args()
    lib = libpython()
    if lib and lib not in os.environ.get("LD_PRELOAD", ""):     # re-run with libpython preloaded
        env = dict(os.environ, LD_PRELOAD=" ".join(filter(None, [lib, os.environ.get("LD_PRELOAD")])))
        os.execve(sys.executable, [sys.executable, *sys.argv], env)
    run(a.ssd, a.step, a.duration)
