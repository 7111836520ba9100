"""The rigid-tank FMU (models/rigid_tank.py over models/fmu_slave.py, slosh_fmu/fmi).

Built once per module with ``build_fmu.py``; driven through ``fmpy.simulate_fmu`` and
fmpy's low-level FMI 2.0 API. References: the closed-form response of a free mass to the
push F0 sin(pi t) (paper case C without liquid), Newton's law for the same-instant
accelerations, and the small-angle pendulum.
"""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmu_harness import Instance

ROOT = Path(__file__).resolve().parents[1]
DISCARD, FATAL = 2, 4
F0, MASS = 30.0, 100.0          # N, kg: paper case C's push and lighter tank


@pytest.fixture(scope="module")
def unzipdir(tmp_path_factory):
    out = tmp_path_factory.mktemp("dist")
    subprocess.run([sys.executable, str(ROOT / "build_fmu.py"), "--out", str(out),
                    "--only", "RigidTank", "--no-ssd"], check=True, capture_output=True)
    return Path(extract(str(out / "RigidTank.fmu"), unzipdir=str(tmp_path_factory.mktemp("unzip"))))


def test_push_alone_matches_the_closed_form(unzipdir):
    """Zero slosh input, push F0 sin(pi t) on m along x from rest:
    x = F0/m (t/pi - sin(pi t)/pi^2), v = F0 (1 - cos(pi t))/(pi m), a = F0 sin(pi t)/m."""
    result = simulate_fmu(str(unzipdir), start_time=0.0, stop_time=2.0, output_interval=0.01,
                          start_values={"push_amplitude": F0, "mass": MASS, "max_step": 1e-3},
                          output=["x", "vx", "ax", "y", "phi", "reaction_Fy"])
    t = result["time"]
    x = F0 / MASS * (t / math.pi - np.sin(math.pi * t) / math.pi**2)
    v = F0 * (1.0 - np.cos(math.pi * t)) / (math.pi * MASS)
    a = F0 * np.sin(math.pi * t) / MASS
    assert np.max(np.abs(result["x"] - x)) < 1e-6 * np.max(np.abs(x))
    assert np.max(np.abs(result["vx"] - v)) < 1e-6 * np.max(np.abs(v))
    assert np.max(np.abs(result["ax"] - a)) < 1e-9 * np.max(np.abs(a))
    assert np.all(result["y"] == 0.0) and np.all(result["phi"] == 0.0)     # prismatic-x
    assert np.allclose(result["reaction_Fy"], MASS * 9.81)                 # the floor


def test_accelerations_and_reactions_follow_the_inputs_at_once(unzipdir):
    """ax, ay, alpha and the reactions answer the inputs set at the same instant (the
    direct feedthrough ModelStructure declares); x, v do not."""
    inst = Instance(unzipdir)
    try:
        inst.init(mass=MASS, joint="free", gravity=0.0)
        inst.fmu.doStep(0.0, 0.01)
        before = inst.get("x", "vx", "ax")
        inst.set(slosh_Fx=20.0, ext_Fx=5.0, slosh_Fy=-10.0, slosh_Mz=3.0, ext_Mz=1.0)
        ax, ay, alpha, x, vx = inst.get("ax", "ay", "alpha", "x", "vx")
        assert ax == pytest.approx(25.0 / MASS) and ay == pytest.approx(-10.0 / MASS)
        assert alpha == pytest.approx(4.0 / 10.0)           # default inertia 10 kg m^2
        assert [x, vx] == before[:2] and before[2] == 0.0
        inst.fmu.doStep(0.01, 0.01)
        assert inst.get("vx")[0] == pytest.approx(0.25 * 0.01)
    finally:
        inst.free()


def test_prismatic_reaction_carries_weight_and_vertical_slosh(unzipdir):
    inst = Instance(unzipdir)
    try:
        inst.init(mass=MASS)
        inst.set(slosh_Fy=-1800.0, slosh_Mz=7.0)
        fy, mz, ay, alpha = inst.get("reaction_Fy", "reaction_Mz", "ay", "alpha")
        assert fy == pytest.approx(MASS * 9.81 + 1800.0) and mz == pytest.approx(-7.0)
        assert ay == pytest.approx(0.0, abs=1e-12) and alpha == pytest.approx(0.0, abs=1e-12)
    finally:
        inst.free()


def test_revolute_pendulum_period(unzipdir):
    """A revolute joint 0.5 m above C: small swings with period 2 pi sqrt((J + m r^2)/(m g r))."""
    r, inertia = 0.5, 10.0
    result = simulate_fmu(str(unzipdir), start_time=0.0, stop_time=4.0, output_interval=0.01,
                          start_values={"mass": MASS, "inertia": inertia, "joint": "revolute",
                                        "max_step": 0.002,
                                        "pivot_x": 0.0, "pivot_y": r, "phi0": 0.05, "x0": r * math.sin(0.05),
                                        "y0": r - r * math.cos(0.05)},
                          output=["phi"])
    phi = result["phi"]
    crossings = result["time"][1:][np.diff(np.sign(phi)) > 0]    # upward zero crossings
    period = np.mean(np.diff(crossings))
    expected = 2 * math.pi * math.sqrt((inertia + MASS * r * r) / (MASS * 9.81 * r))
    assert period == pytest.approx(expected, rel=2e-3)


def test_state_round_trip_is_bit_identical(unzipdir):
    inst = Instance(unzipdir)
    try:
        inst.init(mass=MASS, push_amplitude=F0)
        inst.set(slosh_Fx=3.0)
        inst.fmu.doStep(0.0, 0.01)
        state = inst.fmu.getFMUstate()
        blob = inst.fmu.serializeFMUstate(state)

        def two_steps():
            rows = []
            for n, fx in ((1, -2.0), (2, 4.0)):
                inst.set(slosh_Fx=fx)
                inst.fmu.doStep(n * 0.01, 0.01)
                rows.append(tuple(inst.get(*inst.outputs)))
            return rows

        first = two_steps()
        inst.fmu.setFMUstate(state)
        second = two_steps()
        inst.fmu.setFMUstate(inst.fmu.deSerializeFMUstate(blob))
        third = two_steps()
        assert first == second == third
        inst.fmu.freeFMUstate(state)
    finally:
        inst.free()


@pytest.mark.parametrize("values, words", [
    ({"mass": -1.0}, ["mass", "-1.0", "> 0"]),
    ({"inertia": 0.0}, ["inertia", "0.0", "> 0"]),
    ({"joint": "hinge"}, ["joint", "'hinge'", "prismatic-x", "revolute", "free"]),
    ({"vy0": 1.0}, ["vx0, vy0, omega0", "prismatic-x"]),
    ({"max_step": 0.0}, ["max_step", "0.0", "> 0"]),
])
def test_bad_parameter_is_refused_at_initialisation(unzipdir, values, words):
    inst = Instance(unzipdir)
    try:
        with pytest.raises(FMICallException) as err:
            inst.init(**values)
        assert err.value.status == FATAL
        text = inst.log_text()
        for word in words:
            assert word in text, (word, text)
    finally:
        inst.free()


def test_wrong_variable_type_is_an_error_not_a_crash(unzipdir):
    """pythonfmu raises on a Real set to a String variable: the slave logs it and keeps the
    wrapper's reference counts right (the process must not crash at exit)."""
    inst = Instance(unzipdir)
    try:
        with pytest.raises(FMICallException) as err:
            inst.fmu.setReal([inst.vars["joint"].valueReference], [1.0])
        assert err.value.status == FATAL and "not of type Real" in inst.log_text()
    finally:
        inst.free()


def test_non_finite_input_is_discarded_and_the_instance_recovers(unzipdir):
    inst = Instance(unzipdir)
    try:
        inst.init(mass=MASS, push_amplitude=F0)
        inst.fmu.doStep(0.0, 0.01)
        state = inst.fmu.getFMUstate()
        x = inst.get("x")
        inst.set(ext_Fx=float("inf"))
        with pytest.raises(FMICallException) as err:
            inst.fmu.doStep(0.01, 0.01)
        assert err.value.status == DISCARD and "'ext_Fx': inf" in inst.log_text()
        assert inst.get("x") == x
        inst.fmu.setFMUstate(state)
        inst.set(ext_Fx=0.0)
        inst.fmu.doStep(0.01, 0.01)
        assert inst.get("x")[0] > x[0]
        inst.fmu.freeFMUstate(state)
    finally:
        inst.free()


def test_wall_mode_outputs_follow_the_stiffness_inputs(unzipdir):
    """The tank-wall limit: with wall-layer stiffness k set on the inputs, the tank
    on prismatic-x rattles at omega_w = sqrt(k_x / m) (only x is free) and a free tank at
    the highest of sqrt(k_x/m), sqrt(k_y/m), sqrt(k_phi/J) (diagonal, about C);
    max_communication_step = tank_step_factor / omega_w; no stiffness, no limit; a
    revolute joint at distance r below the pivot: omega^2 = (k_x r^2 + k_phi) / (J + m r^2)."""
    k = dict(wall_stiffness_x=3.0e6, wall_stiffness_y=5.0e6, wall_stiffness_phi=2.0e4)
    for joint, expect in (("prismatic-x", math.sqrt(3.0e6 / MASS)),
                          ("free", max(math.sqrt(5.0e6 / MASS), math.sqrt(2.0e4 / 10.0)))):
        inst = Instance(unzipdir)
        try:
            inst.init(mass=MASS, inertia=10.0, joint=joint, tank_step_factor=0.3)
            omega, step = inst.get("wall_omega", "max_communication_step")
            assert omega == 0.0 and step >= 1e300                     # inputs still 0
            inst.set(**k)
            omega, step = inst.get("wall_omega", "max_communication_step")
            assert omega == pytest.approx(expect, rel=1e-12)
            assert step == pytest.approx(0.3 / expect, rel=1e-12)
        finally:
            inst.free()
    inst = Instance(unzipdir)
    try:
        r = 1.0
        inst.init(mass=MASS, inertia=10.0, joint="revolute", pivot_x=0.0, pivot_y=r, gravity=0.0)
        inst.set(**k)
        omega = inst.value("wall_omega")
        assert omega == pytest.approx(math.sqrt((3.0e6 * r * r + 2.0e4) / (10.0 + MASS * r * r)),
                                      rel=1e-9)
    finally:
        inst.free()
