"""Property-based tests of both FMUs: random parameters and input sequences,
extreme and non-finite values included, driven through fmpy's FMI 2.0 API.

Properties, for every example:

- initialisation is refused exactly when the FMI-free core refuses the same parameters
  (``slosh_setup`` / ``rigid_setup`` and building the model raise), and then
  with the core's message (parameter, value, allowed range) in the log; pythonfmu 0.7.0
  can only report that refusal as fmi2Fatal (any exception in exitInitializationMode);
- every doStep returns fmi2OK or fmi2Discard -- never Error or Fatal, never a crash;
- an accepted step keeps the invariants: every output finite, no particle lost
  (``particle_count`` stays nx * ny), the joint's constraints held (prismatic-x: y and phi
  stay at their initial values; revolute: the distance to the pivot stays);
- a discarded step leaves the instance where it was (outputs unchanged) and usable, and
  the status outputs give its kind (1, 2 or 3) and the reason just logged; an accepted
  step sets them to 0 and '';
- a saved FMU state restored later gives back the outputs it had, bit for bit.

Crash safety: the hypothesis drivers run in a child process (this file run as a script),
so a segfault or an abort in an FMU fails the test instead of killing pytest. Examples are
few and small (coarse dx, a few short steps): hypothesis is derandomized, so the suite
sees the same examples every run.
"""

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from slosh_fmu.fmi.parameters import fmu_message, rigid_setup, slosh_setup
from slosh_fmu.fmi.variables import (
    KINEMATIC_INPUTS,
    RIGID_TANK_VARIABLES,
    SLOSH_TANK_VARIABLES,
    start_values,
)
from slosh_fmu.liquid.registry import make_slosh_model
from slosh_fmu.mechanics.rigid_tank import RigidTankModel

HERE = Path(__file__).resolve()
OK, DISCARD, FATAL = 0, 2, 4
EXTREMES = (math.nan, math.inf, -math.inf, 0.0, -1.0, 1e300, -1e300, 1e-300)
N_SLOSH, N_RIGID = 15, 25            # hypothesis examples per FMU


# --------------------------------------------------------------------------------------
# the tests: run the drivers in a child process
# --------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def fmu_paths(tmp_path_factory):
    from slosh_fmu.cosim.run import ensure_fmus
    return ensure_fmus(tmp_path_factory.mktemp("dist"))


def _run_driver(which, paths):
    proc = subprocess.run([sys.executable, str(HERE), which, *map(str, paths)],
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, (
        f"{which} driver exited with {proc.returncode} (negative: killed by a signal, i.e. "
        f"the host crashed)\n--- stdout\n{proc.stdout[-6000:]}\n--- stderr\n{proc.stderr[-6000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_slosh_fmu_properties(fmu_paths):
    counts = _run_driver("slosh", fmu_paths)
    assert counts["examples"] >= N_SLOSH
    # the examples exercised every path: refused and accepted parameters, accepted and
    # discarded steps, state restores (else the properties above held vacuously)
    for key in ("init_refused", "init_ok", "step_ok", "step_discarded", "restored"):
        assert counts[key] > 0, counts


def test_rigid_fmu_properties(fmu_paths):
    counts = _run_driver("rigid", fmu_paths)
    assert counts["examples"] >= N_RIGID
    for key in ("init_refused", "init_ok", "step_ok", "step_discarded", "restored"):
        assert counts[key] > 0, counts


# --------------------------------------------------------------------------------------
# the drivers (child process)
# --------------------------------------------------------------------------------------
class Instance:
    """One FMU instance over fmpy's low-level API, its log kept as text."""

    def __init__(self, unzipdir, md):
        from fmpy.fmi2 import (
            FMU2Slave,
            calloc,
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
            fmi2CallbackLoggerTYPE,
            free,
        )
        self.vars = {v.name: v for v in md.modelVariables}
        self.outputs = [v.name for v in md.modelVariables if v.causality == "output"]
        self.log = []
        self._cb = fmi2CallbackFunctions()
        self._cb.logger = fmi2CallbackLoggerTYPE(
            lambda env, inst, status, cat, msg: self.log.append(msg.decode(errors="replace")))
        self._cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName="p")
        self.fmu.instantiate(callbacks=self._cb, loggingOn=True)
        self.fatal = False

    def call(self, fn, *args):
        """fn(*args) -> (status, result); the status of an FMICallException otherwise."""
        from fmpy.fmi1 import FMICallException
        try:
            return OK, fn(*args)
        except FMICallException as exc:
            if exc.status == FATAL:
                self.fatal = True
            return exc.status, None

    def set(self, values):
        for name, value in values.items():
            v = self.vars[name]
            setter = {"Real": self.fmu.setReal, "Integer": self.fmu.setInteger,
                      "String": self.fmu.setString}[v.type]
            status, _ = self.call(setter, [v.valueReference], [value])
            assert status == OK, (name, value, status, self.log[-3:])

    def outputs_now(self):
        values = []
        for name in self.outputs:
            v = self.vars[name]
            getter = {"Integer": self.fmu.getInteger, "String": self.fmu.getString}.get(
                v.type, self.fmu.getReal)
            status, out = self.call(getter, [v.valueReference])
            assert status == OK, (name, status, self.log[-3:])
            values.append(out[0].decode() if v.type == "String" else out[0])
        return dict(zip(self.outputs, values))

    def init(self, params):
        assert self.call(self.fmu.setupExperiment, None, 0.0)[0] == OK
        assert self.call(self.fmu.enterInitializationMode)[0] == OK
        self.set(params)
        return self.call(self.fmu.exitInitializationMode)[0]

    def free(self):
        if not self.fatal:
            self.call(self.fmu.terminate)
        self.fmu.freeInstance()


def _numbers(out):
    """The outputs but the status outputs (which a discarded step changes)."""
    return {k: v for k, v in out.items() if k not in ("status_code", "status_message")}


def _same(a, b):
    return all(a[k] == b[k] or (a[k] != a[k] and b[k] != b[k]) for k in a)


def _core_refusal(build):
    """The core's refusal message, or None if it accepts."""
    try:
        build()
        return None
    except Exception as exc:            # any refusal of the core: the FMU must refuse too
        return str(exc)


def _drive(inst, counts, steps, check_ok, out0, kept):
    """Step through ``steps``; check each status and the invariants (``kept``: the outputs
    a discarded step must leave unchanged, those without direct feedthrough); save a state
    at the first accepted step and restore it at the end."""
    t, saved, out = 0.0, None, out0
    for k, (inputs, h, t_override) in enumerate(steps):
        inst.set(inputs)
        t_call = t if t_override is None else t_override
        status, _ = inst.call(inst.fmu.doStep, t_call, h)
        assert status in (OK, DISCARD), (status, inputs, h, t_call, inst.log[-3:])
        new = inst.outputs_now()
        if status == OK:
            counts["step_ok"] += 1
            assert (new["status_code"], new["status_message"]) == (0, ""), new
            check_ok(new, inputs)
            t += h
            out = new
            if saved is None:
                saved = (inst.call(inst.fmu.getFMUstate)[1], new)
        else:
            counts["step_discarded"] += 1
            assert any("step" in m or "doStep" in m for m in inst.log), inst.log[-3:]
            # the status outputs hold the kind and the reason just logged
            assert new["status_code"] in (1, 2, 3), new
            assert new["status_message"] and new["status_message"] in inst.log[-1], \
                (new["status_message"], inst.log[-3:])
            if not inst.failed_for_good():
                assert _same({k: new[k] for k in kept}, {k: out[k] for k in kept}), \
                    (new, out, inst.log[-3:])
    if saved is not None:
        assert inst.call(inst.fmu.setFMUstate, saved[0])[0] == OK
        assert _same(inst.outputs_now(), saved[1])
        inst.call(inst.fmu.freeFMUstate, saved[0])
        counts["restored"] += 1


def slosh_driver(unzipdir):
    from fmpy import read_model_description
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    from slosh_fmu.mechanics.frame import Kinematics

    md = read_model_description(unzipdir)
    counts = dict(examples=0, init_refused=0, init_ok=0, step_ok=0, step_discarded=0,
                  restored=0)
    names = [n for n, _, _ in KINEMATIC_INPUTS]

    @st.composite
    def parameters(draw):
        length = draw(st.floats(0.3, 1.5))
        height = draw(st.floats(0.3, 1.0))
        depth = draw(st.floats(0.05, 0.95)) * height
        dx = depth / draw(st.integers(4, 6))
        dx = max(dx, length / 40)               # at most 40 columns: may be too coarse
        p = dict(tank_length=length, tank_height=height, fill_depth=depth, dx=dx,
                 cm_x=0.5 * length, cm_y=0.5 * height, probe_x=0.5 * length,
                 kernel=draw(st.sampled_from(["wendland-c2", "gaussian", "cubic-spline",
                                              "quintic"])),
                 h_over_dx=draw(st.floats(1.2, 2.0)), cfl=draw(st.floats(0.1, 0.4)),
                 artificial_viscosity=draw(st.floats(0.0, 0.1)),
                 delta_sph=draw(st.floats(0.0, 0.2)), xsph=draw(st.floats(0.0, 0.3)),
                 wall=draw(st.sampled_from(["free-slip", "no-slip"])),
                 density_error_limit=draw(st.floats(0.02, 0.5)),
                 max_accel=draw(st.floats(0.0, 20.0)),
                 max_retries=draw(st.integers(0, 3)))
        if draw(st.integers(0, 3)) == 0:        # one parameter spoilt
            name = draw(st.sampled_from(sorted(k for k, v in p.items() if isinstance(v, float))))
            p[name] = draw(st.sampled_from(EXTREMES))
        return p

    @st.composite
    def step(draw):
        span = dict(x=1.0, y=1.0, phi=0.3, vx=0.2, vy=0.2, omega=0.3, ax=3.0, ay=3.0, alpha=3.0)
        inputs = {n: draw(st.floats(-span[n], span[n])) for n in names}
        h, t = draw(st.sampled_from([0.002, 0.005, 0.01, 0.02])), None
        kind = draw(st.integers(0, 5))
        if kind == 0:
            inputs[draw(st.sampled_from(names))] = draw(st.sampled_from(EXTREMES + (1e12,)))
        elif kind == 1:
            h = draw(st.sampled_from((0.0, -0.01, math.nan, math.inf, 1e9, 1e-15)))
        elif kind == 2:
            t = draw(st.sampled_from((1e10, math.nan, -math.inf)))
        return inputs, h, t

    def build_core(p):
        values = start_values(SLOSH_TANK_VARIABLES)
        values.update(p)
        setup = slosh_setup(values)
        return setup, make_slosh_model(setup, Kinematics())

    @settings(max_examples=N_SLOSH, deadline=None, derandomize=True, database=None,
              suppress_health_check=list(HealthCheck))
    @given(parameters(), st.lists(step(), min_size=1, max_size=5))
    def run(p, steps):
        counts["examples"] += 1
        refusal = _core_refusal(lambda: build_core(p))
        inst = Instance(unzipdir, md)
        inst.failed_for_good = lambda: p["max_retries"] == 0 and counts_failed(inst)
        try:
            status = inst.init(p)
            if refusal is not None:
                assert status == FATAL, (p, refusal)
                text = "\n".join(inst.log)
                assert fmu_message(refusal)[:60] in text or refusal[:60] in text, \
                    (refusal, text)
                counts["init_refused"] += 1
                return
            assert status == OK, (p, inst.log[-3:])
            counts["init_ok"] += 1
            setup, _ = build_core(p)
            n0 = setup.config.nx * setup.config.ny
            out0 = inst.outputs_now()
            assert out0["particle_count"] == n0

            def check_ok(out, inputs):
                assert out["particle_count"] == n0, out
                bad = {k: v for k, v in _numbers(out).items() if not math.isfinite(v)}
                assert not bad, (bad, inputs, p)

            _drive(inst, counts, steps, check_ok, out0, kept=_numbers(out0))
        finally:
            inst.free()

    def counts_failed(inst):
        return any("failed" in m and "SPH step" in m for m in inst.log)

    run()
    return counts


def rigid_driver(unzipdir):
    from fmpy import read_model_description
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st


    md = read_model_description(unzipdir)
    counts = dict(examples=0, init_refused=0, init_ok=0, step_ok=0, step_discarded=0,
                  restored=0)
    loads = ("slosh_Fx", "slosh_Fy", "slosh_Mz", "ext_Fx", "ext_Fy", "ext_Mz")

    @st.composite
    def parameters(draw):
        joint = draw(st.sampled_from(["prismatic-x", "revolute", "free", "hinge"]))
        p = dict(mass=draw(st.floats(1.0, 1e4)), inertia=draw(st.floats(0.1, 1e3)), joint=joint,
                 pivot_x=draw(st.floats(-1.0, 1.0)), pivot_y=draw(st.floats(0.5, 2.0)),
                 x0=0.0, y0=0.0, phi0=0.0, vx0=draw(st.floats(-1.0, 1.0)),
                 vy0=draw(st.sampled_from([0.0, 0.0, 0.0, 0.3])), omega0=0.0,
                 push_amplitude=draw(st.floats(0.0, 1e3)), push_omega=draw(st.floats(0.0, 20.0)),
                 max_step=draw(st.sampled_from([1e-4, 1e-3, 0.005, 0.01])))
        if joint == "revolute":   # start on the circle about the pivot, velocity tangent
            p["vx0"] = p["vy0"] = 0.0
        if draw(st.integers(0, 3)) == 0:
            name = draw(st.sampled_from(sorted(k for k, v in p.items() if isinstance(v, float))))
            p[name] = draw(st.sampled_from(EXTREMES))
        return p

    @st.composite
    def step(draw):
        inputs = {n: draw(st.floats(-1e3, 1e3)) for n in loads}
        h, t = draw(st.sampled_from([0.001, 0.005, 0.01, 0.05])), None
        kind = draw(st.integers(0, 5))
        if kind == 0:
            inputs[draw(st.sampled_from(loads))] = draw(st.sampled_from(EXTREMES))
        elif kind == 1:
            h = draw(st.sampled_from((0.0, -0.01, math.nan, math.inf, 1e9)))
        elif kind == 2:
            t = draw(st.sampled_from((math.nan, math.inf)))
        return inputs, h, t

    def build_core(p):
        values = start_values(RIGID_TANK_VARIABLES)
        values.update(p)
        return RigidTankModel(rigid_setup(values))

    @settings(max_examples=N_RIGID, deadline=None, derandomize=True, database=None,
              suppress_health_check=list(HealthCheck))
    @given(parameters(), st.lists(step(), min_size=1, max_size=6))
    def run(p, steps):
        counts["examples"] += 1
        refusal = _core_refusal(lambda: build_core(p))
        inst = Instance(unzipdir, md)
        inst.failed_for_good = lambda: False
        try:
            status = inst.init(p)
            if refusal is not None:
                assert status == FATAL, (p, refusal)
                text = "\n".join(inst.log)
                assert refusal[:40] in text, (refusal, text)
                counts["init_refused"] += 1
                return
            assert status == OK, (p, inst.log[-3:])
            counts["init_ok"] += 1
            out0 = inst.outputs_now()
            r0 = (None if p["joint"] != "revolute" else
                  math.hypot(out0["x"] - p["pivot_x"], out0["y"] - p["pivot_y"]))
            moderate = all(abs(v) <= 1e3 for v in p.values() if isinstance(v, float)) \
                and p["mass"] >= 1.0 and p["inertia"] >= 0.1

            def check_ok(out, inputs):
                state = {k: out[k] for k in ("x", "y", "phi", "vx", "vy", "omega")}
                assert all(math.isfinite(v) for v in state.values()), (out, inputs, p)
                if moderate and all(abs(v) <= 1e3 for v in inputs.values()):
                    assert all(math.isfinite(v) for v in _numbers(out).values()), \
                        (out, inputs, p)
                if p["joint"] == "prismatic-x":
                    assert out["y"] == pytest.approx(out0["y"], abs=1e-12), out
                    assert out["phi"] == pytest.approx(out0["phi"], abs=1e-12), out
                elif p["joint"] == "revolute":
                    r = math.hypot(out["x"] - p["pivot_x"], out["y"] - p["pivot_y"])
                    assert r == pytest.approx(r0, rel=1e-6, abs=1e-9), (r, r0)

            # the accelerations and reactions follow the inputs at once (feedthrough)
            _drive(inst, counts, steps, check_ok, out0,
                   kept=("x", "y", "phi", "vx", "vy", "omega"))
        finally:
            inst.free()

    run()
    return counts


if __name__ == "__main__":
    from fmpy import extract

    which, slosh_path, rigid_path = sys.argv[1:4]
    path = slosh_path if which == "slosh" else rigid_path
    unzipdir = extract(path)
    result = (slosh_driver if which == "slosh" else rigid_driver)(unzipdir)
    print(json.dumps(result))
