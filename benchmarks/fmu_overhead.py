"""The slosh FMU's overhead against the core alone on the same scene (target: < 5 %).

    python benchmarks/fmu_overhead.py [--duration 1] [--step 0.005] [--rounds 4]

Scene: paper case B's tank and sway (x = 5 mm sin(4.387 t)) with the FMU's default SPH
settings (dx = 0.02 m, 480 particles, the default liquid) and sound speed, one numba thread.

- core: ``simulate`` of the package with the sway prescribed and a sample (slosh load,
  three surface probes, momentum, energy) every H;
- FMU: SloshTank.fmu through fmpy's low-level API, the inputs set and all outputs read every
  communication step H.

Both run in this process on the *same* compiled kernels: the core is the FMU's bundled copy
of the package (``sys.modules``), so that numba's dispatch does not confuse two copies'
``PairParams`` named tuples (same field types, different classes: the copy used second
would resolve each call in Python, some 60 us more per call). Both take the same SPH steps
(sample and communication points cut them alike). Rounds alternate core / FMU; the median
and the best CPU time (``time.process_time``) and wall time are reported.
"""

from __future__ import annotations

import argparse
import importlib
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


class Fmu:
    """SloshTank.fmu instantiated once, through fmpy's low-level API."""

    NAMES = ("x", "y", "phi", "vx", "vy", "omega", "ax", "ay", "alpha")

    def __init__(self, unzipdir: Path):
        from fmpy import read_model_description
        from fmpy.fmi2 import FMU2Slave

        md = read_model_description(str(unzipdir))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.reals = [v.valueReference for v in md.modelVariables
                      if v.causality == "output" and v.type == "Real"]
        self.ints = [self.vr["particle_count"], self.vr["step_count"]]
        self.inputs = [self.vr[n] for n in self.NAMES]
        self.s = FMU2Slave(guid=md.guid, unzipDirectory=str(unzipdir),
                           modelIdentifier="SloshTank", instanceName="bench")
        self.s.instantiate()
        name = (unzipdir / "resources" / "slosh_fmu_bundle.txt").read_text().strip()
        self.package = name

    def run(self, motion, duration: float, step: float) -> int:
        s = self.s
        s.reset()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.setReal(self.inputs, list(motion.kinematics(0.0)))
        s.exitInitializationMode()
        for k in range(int(round(duration / step))):
            t = k * step
            s.setReal(self.inputs, list(motion.kinematics(t)))
            s.doStep(t, step)
            s.getReal(self.reals)
            s.getInteger(self.ints)
        return s.getInteger([self.vr["step_count"]])[0]


def core_scene(pkg: str, duration: float, step: float):
    """Paper case B's scene with the FMU's default SPH settings and sound speed, from
    package ``pkg``."""
    params = importlib.import_module(f"{pkg}.fmi.parameters")
    variables = importlib.import_module(f"{pkg}.fmi.variables")
    load_scene = importlib.import_module(f"{pkg}.scene").load_scene
    v = variables.start_values(variables.SLOSH_TANK_VARIABLES)
    sph = {k: v[k] for k in params._SPH_KEYS}
    sph["sound_speed"] = params.slosh_setup(v).config.c0   # the FMU's automatic c0
    return load_scene("paper-b").replace(sph=sph,
                                         output={"sample_interval": step, "snapshot_times": ()},
                                         duration=duration)


def timed(fn, *args):
    c0, t0 = time.process_time(), time.perf_counter()
    result = fn(*args)
    return time.perf_counter() - t0, time.process_time() - c0, result


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=1.0, help="s of simulated time per run")
    parser.add_argument("--step", type=float, default=0.005, help="H and sample interval, s")
    parser.add_argument("--rounds", type=int, default=4)
    args = parser.parse_args(argv)
    import numba
    from fmpy import extract

    numba.set_num_threads(1)
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([sys.executable, str(ROOT / "build_fmu.py"), "--out", tmp, "--only",
                        "SloshTank", "--no-ssd"], check=True, capture_output=True)
        unzip = Path(extract(str(Path(tmp) / "SloshTank.fmu"), unzipdir=str(Path(tmp) / "x")))
        fmu = Fmu(unzip)
        fmu.s.setupExperiment(startTime=0.0)
        fmu.s.enterInitializationMode()
        fmu.s.exitInitializationMode()           # imports the bundle, loads the kernels
        core_sim = importlib.import_module(f"{fmu.package}.simulation.prescribed")   # the bundled copy
        simulate = core_sim.simulate
        sc = core_scene(fmu.package, args.duration, args.step)
        motion = core_sim.motion_from_scene(sc)
        simulate(core_scene(fmu.package, 0.05, args.step))
        fmu.run(motion, 0.05, args.step)
        core, fmi = [], []
        for _ in range(args.rounds):
            wall, cpu, result = timed(simulate, sc)
            core.append((wall, cpu, result.steps))
            fmi.append(timed(fmu.run, motion, args.duration, args.step))
        fmu.s.terminate()
        fmu.s.freeInstance()
    n = int(round(args.duration / args.step))
    print(f"{args.duration:g} s simulated per run, H = {args.step:g} s ({n} steps), "
          f"{core[0][2]} SPH steps (core) / {fmi[0][2]} (FMU), {args.rounds} rounds")
    for label, k in (("cpu", 1), ("wall", 0)):
        for stat, f in (("median", statistics.median), ("best", min)):
            c, m = f(r[k] for r in core), f(r[k] for r in fmi)
            print(f"{label:4s} {stat:6s}: core {c:7.3f} s   FMU {m:7.3f} s   overhead "
                  f"{100.0 * (m / c - 1.0):+6.1f} % ({1e6 * (m - c) / n:+.0f} us per step H)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
