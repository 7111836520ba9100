"""Time from instantiation to the end of the first step of SloshTank.fmu, cold and warm.

    python benchmarks/fmu_startup.py [--fmu dist/SloshTank.fmu]

Each measurement runs in a fresh process that unzips the FMU into a new temporary folder,
as fmpy and libcosim do, and times fmi2Instantiate ... exitInitializationMode + one doStep
(H = 0.005 s) through fmpy's low-level API:

- cold: an empty content-keyed numba cache (a new ``$SLOSH_FMU_CACHE_DIR``): the kernels
  compile;
- warm: the same cache again, another fresh folder: the kernels load from the cache;
- stock: numba's own path-keyed cache (``$SLOSH_FMU_STOCK_NUMBA_CACHE``), second run: the
  fresh folder makes it as cold as the first.

Without ``--fmu`` the FMU is built into a temporary folder first.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

PROBE = r"""
import json, sys, time
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
d = extract(sys.argv[1])
md = read_model_description(d)
fx = [v.valueReference for v in md.modelVariables if v.name == "slosh_Fx"]
t0 = time.perf_counter()
s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="SloshTank", instanceName="b")
s.instantiate()
s.setupExperiment(startTime=0.0)
s.enterInitializationMode()
s.exitInitializationMode()
t1 = time.perf_counter()
s.doStep(0.0, 0.005)
s.getReal(fx)
t2 = time.perf_counter()
s.terminate(); s.freeInstance()
print(json.dumps({"init": t1 - t0, "first_step": t2 - t1, "total": t2 - t0}))
"""


def measure(fmu: Path, env: dict) -> dict:
    out = subprocess.run([sys.executable, "-c", PROBE, str(fmu)], check=True, text=True,
                         capture_output=True, env={**os.environ, **env})
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fmu", type=Path, help="SloshTank.fmu (default: build one)")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        fmu = args.fmu
        if fmu is None:
            subprocess.run([sys.executable, str(ROOT / "build_fmu.py"), "--out", tmp, "--only",
                            "SloshTank", "--no-ssd"], check=True, capture_output=True)
            fmu = Path(tmp) / "SloshTank.fmu"
        cache = {"SLOSH_FMU_CACHE_DIR": str(Path(tmp) / "numba-cache")}
        cold = measure(fmu, cache)
        warm = measure(fmu, cache)
        stock_env = {"SLOSH_FMU_STOCK_NUMBA_CACHE": "1"}
        measure(fmu, stock_env)
        stock = measure(fmu, stock_env)
    for label, r in (("cold (empty cache)", cold), ("warm (content-keyed cache)", warm),
                     ("numba stock cache, 2nd run", stock)):
        print(f"{label:28s} instantiate..init {r['init']:7.2f} s   first step "
              f"{r['first_step']:6.2f} s   total {r['total']:7.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
