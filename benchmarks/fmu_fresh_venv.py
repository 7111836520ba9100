"""Check that SloshTank.fmu runs in a fresh virtual environment without this project.

    python benchmarks/fmu_fresh_venv.py [--venv /tmp/slosh-fmu-fresh-venv]

Creates the environment if it is missing (``python -m venv`` and ``pip install numpy numba
scipy fmpy==0.3.32``: no pythonfmu, no slosh-fmu; needs the package index), builds the FMU
with this checkout, and in that environment simulates 0.2 s with ``fmpy.simulate_fmu``,
printing the slosh force, the modules the FMU imported and the wall time. The test suite
emulates the same without network (``tests/test_fmu_slosh.py``, an isolated process that
can import this project and pythonfmu only from the FMU).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("numpy", "numba", "scipy", "fmpy==0.3.32")

RUN = r"""
import sys, time
t0 = time.perf_counter()
from fmpy import simulate_fmu
r = simulate_fmu(sys.argv[1], stop_time=0.2, output_interval=0.01,
                 output=["slosh_Fx", "slosh_Fy", "particle_count"])
print(f"simulated 0.2 s in {time.perf_counter() - t0:.2f} s: slosh_Fy(0.2 s) = "
      f"{r['slosh_Fy'][-1]:.1f} N, {r['particle_count'][-1]} particles")
print("imported:", sorted({m.split('.')[0] for m in sys.modules
                           if m.startswith(('slosh', 'pythonfmu'))}))
print("pythonfmu from:", sys.modules["pythonfmu"].__file__)
"""


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--venv", type=Path, default=Path(tempfile.gettempdir()) / "slosh-fmu-fresh-venv")
    args = parser.parse_args(argv)
    python = args.venv / "bin" / "python"
    if not python.exists():
        subprocess.run([sys.executable, "-m", "venv", str(args.venv)], check=True)
        subprocess.run([str(python), "-m", "pip", "install", "-q", *PACKAGES], check=True)
    with tempfile.TemporaryDirectory() as tmp:
        for absent in ("pythonfmu", "slosh_fmu"):
            probe = subprocess.run([str(python), "-c", f"import {absent}"], cwd=tmp,
                                   capture_output=True)
            if probe.returncode == 0:
                print(f"{absent} is importable in {args.venv}: not a fresh environment")
                return 1
        subprocess.run([sys.executable, str(ROOT / "build_fmu.py"), "--out", tmp, "--only",
                        "SloshTank", "--no-ssd"], check=True, capture_output=True)
        run = subprocess.run([str(python), "-c", RUN, str(Path(tmp) / "SloshTank.fmu")],
                             cwd=tmp, text=True, capture_output=True)
    print(run.stdout, run.stderr[-2000:] if run.returncode else "", sep="")
    print("OK" if run.returncode == 0 else f"FAILED (exit {run.returncode})")
    return run.returncode


if __name__ == "__main__":
    sys.exit(main())
