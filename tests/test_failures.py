"""Detecting trouble and failing cleanly: the SPH step checks, bad parameters
refused at initialisation by the core and by both FMUs, steps refused by the FMUs, what of
it reaches a host without debug logging (the logger callback, the status outputs
``status_code`` and ``status_message``), and the master's reaction to a discarded step
(retry with a smaller H from saved states, else stop and keep every row).

References: each check is provoked by a state built to violate exactly that check (so the
test fails if the check is missing or names the wrong thing); the master's retry is
checked against the same run whose FMU refuses before computing anything (the saved
states must make both bit-identical); the rows kept are compared with the CSV written.
"""

import math

import numpy as np
import pytest
from fmpy import extract
from fmpy.fmi1 import FMICallException
from fmu_harness import Instance

from slosh_fmu.cosim.fmpy_component import FMUComponent
from slosh_fmu.cosim.masters import Master
from slosh_fmu.cosim.run import ensure_fmus
from slosh_fmu.errors import ParameterError, SimulationDiverged
from slosh_fmu.fmi.parameters import rigid_setup, slosh_setup
from slosh_fmu.fmi.variables import RIGID_TANK_VARIABLES, SLOSH_TANK_VARIABLES, start_values
from slosh_fmu.mechanics.rigid_tank import RigidTankModel
from slosh_fmu.scene.derive import sph_config
from slosh_fmu.scene.model import Liquid, SPHSettings, Tank
from slosh_fmu.sph.solver import DT_COLLAPSE, SPHSolver

OK, DISCARD, FATAL = 0, 2, 4
DX = 0.048                       # m: tank B with 4 layers, 20 x 4 = 80 particles
SLOSH = dict(dx=DX)
RIGID = dict(mass=100.0, push_amplitude=30.0)


# --------------------------------------------------------------------------------------
# the SPH step checks (core)
# --------------------------------------------------------------------------------------
def small_solver(**liquid):
    return SPHSolver(sph_config(Tank(0.96, 1.0), Liquid(0.192, **liquid),
                                SPHSettings.from_dict({"dx": DX, "preset": "clean"})))


def provoke(solver, what):
    s = solver.state
    if what == "nan":
        s.vy[3] = math.nan
    elif what == "density":
        s.rho[5] = 1.5 * solver.cfg.rho0
    elif what == "outside":
        s.x[7] = -0.01
    elif what == "dt":
        s.vx[0] = 2.0 / DT_COLLAPSE * solver.cfg.c0     # dt = cfl h / (c0 + |v|max)


@pytest.mark.parametrize("what, check, value", [
    ("nan", "non-finite vy", 1.0),
    ("density", "max |rho/rho0 - 1|", 0.5),
    ("outside", "particles outside the tank", 1.0),
    ("dt", "time step dt (s)", None),
])
def test_each_step_check_names_time_check_and_value(what, check, value):
    solver = small_solver()
    solver.check_health()                    # the hydrostatic start passes every check
    solver.time = 1.25
    provoke(solver, what)
    with pytest.raises(SimulationDiverged) as err:
        solver.check_health()
    e = err.value
    assert e.time == 1.25 and e.check == check
    if value is not None:
        assert e.value == pytest.approx(value, rel=0.01)
    else:    # the collapsed step: cfl h / (c0 + 2000 c0) against DT_COLLAPSE cfl h / c0
        c = solver.cfg
        assert e.value == pytest.approx(c.cfl * c.h / (c.c0 * (1 + 2.0 / DT_COLLAPSE)))
        assert e.value < DT_COLLAPSE * c.cfl * c.h / c.c0
    assert "t = 1.25 s" in str(e) and check in str(e) and f"{e.value:.6g}" in str(e)


def test_a_very_viscous_liquid_is_not_a_collapsed_step():
    """The viscous step 0.125 h^2 rho / mu is small but constant (mu = 1e6 Pa s: 1e-3 of
    the acoustic step): the collapse is measured against it, not against cfl h / c0."""
    solver = small_solver(viscosity=1e6)
    c = solver.cfg
    assert solver.stable_dt() < DT_COLLAPSE * c.cfl * c.h / c.c0
    solver.check_health()


# --------------------------------------------------------------------------------------
# bad parameters: the core and both FMUs refuse them, naming parameter, value and range
# --------------------------------------------------------------------------------------
NAN = float("nan")
SLOSH_BAD = [
    ({"tank_length": 0.0}, ["tank_length", "0.0", "> 0"]),
    ({"tank_height": -1.0}, ["tank_height", "-1.0", "> 0"]),
    ({"tank_width": NAN}, ["tank_width", "nan", "not finite"]),
    ({"fill_depth": 0.0}, ["fill_depth", "0.0", "> 0"]),
    ({"fill_depth": 1.0}, ["fill_depth", "1.0", "below tank_height"]),
    ({"dx": 0.0}, ["dx", "0.0", "> 0"]),
    ({"dx": NAN}, ["dx", "nan", "not finite"]),
    ({"dx": 0.06}, ["dx", "0.06", "too coarse", "fill_depth", "dx <= 0.048"]),
    ({"dx": 1e-5}, ["dx", "1e-05", "particles", "dx >= "]),
    ({"tank_height": 1e7}, ["tank_height", "10000000.0", "tank_height <= "]),
    ({"kernel": "quintic"}, ["kernel", "'quintic'", "gaussian", "wendland-c2", "cubic-spline"]),
    ({"rho": NAN}, ["rho", "nan", "not finite"]),
    ({"gravity": -9.81}, ["gravity", "-9.81", "[0, 1000]"]),
    ({"cm_x": float("inf")}, ["cm_x", "inf", "not finite"]),
    ({"h_over_dx": 5.0}, ["h_over_dx", "5.0", "[0.8, 3]"]),
    ({"cfl": 0.0}, ["cfl", "0.0", "(0, 1]"]),
    ({"max_accel": NAN}, ["max_accel", "nan", "not finite"]),
    ({"wall_pressure": "suction"}, ["wall_pressure", "'suction'", "ghost", "field"]),
]
RIGID_BAD = [
    ({"mass": 0.0}, ["mass", "0.0", "> 0"]),
    ({"mass": NAN}, ["mass", "nan", "not finite"]),
    ({"inertia": -1.0}, ["inertia", "-1.0", "> 0"]),
    ({"joint": "hinge"}, ["joint", "'hinge'", "prismatic-x", "revolute", "free"]),
    ({"max_step": 0.0}, ["max_step", "0.0", "> 0"]),
    ({"x0": NAN}, ["x0", "nan", "not finite"]),
    ({"push_omega": -1.0}, ["push_omega", "-1.0", "[0, 1e+06]"]),
    ({"tank_step_factor": -0.1}, ["tank_step_factor", "-0.1", "[0, 2]"]),
]


def _assert_words(text, words):
    for w in words:
        assert w in text, (w, text)


@pytest.mark.parametrize("bad, words", SLOSH_BAD)
def test_core_refuses_bad_slosh_parameters(bad, words):
    values = start_values(SLOSH_TANK_VARIABLES)
    values.update(SLOSH, **bad)
    with pytest.raises(ParameterError) as err:
        slosh_setup(values)
    _assert_words(str(err.value), words)


@pytest.mark.parametrize("bad, words", RIGID_BAD)
def test_core_refuses_bad_rigid_parameters(bad, words):
    values = start_values(RIGID_TANK_VARIABLES)
    values.update(RIGID, **bad)
    with pytest.raises(ParameterError) as err:
        RigidTankModel(rigid_setup(values))
    _assert_words(str(err.value), words)


@pytest.fixture(scope="module")
def fmu_paths(tmp_path_factory):
    return ensure_fmus(tmp_path_factory.mktemp("dist"))


@pytest.fixture(scope="module")
def unzipped(fmu_paths, tmp_path_factory):
    return {p.stem: extract(str(p), unzipdir=str(tmp_path_factory.mktemp(p.stem)))
            for p in fmu_paths}


def _fmu_refuses(unzipdir, values, words):
    inst = Instance(unzipdir)
    try:
        with pytest.raises(FMICallException) as err:
            inst.init(**values)
        # pythonfmu 0.7.0 turns any exception in exitInitializationMode into fmi2Fatal:
        # the only refusal it can give there (the C++ wrapper never returns fmi2Error)
        assert err.value.status == FATAL
        _assert_words(inst.log_text(), words + ["parameters refused"])
    finally:
        inst.free()


@pytest.mark.parametrize("bad, words", SLOSH_BAD)
def test_slosh_fmu_refuses_bad_parameters_at_initialisation(unzipped, bad, words):
    _fmu_refuses(unzipped["SloshTank"], {**SLOSH, **bad}, words)


@pytest.mark.parametrize("bad, words", RIGID_BAD)
def test_rigid_fmu_refuses_bad_parameters_at_initialisation(unzipped, bad, words):
    _fmu_refuses(unzipped["RigidTank"], {**RIGID, **bad}, words)


def test_the_host_survives_refused_instances(unzipped):
    """After the refusals above in this process, a new instance of each FMU initialises and
    steps (the refused ones were freed without corrupting the host)."""
    for name, params in (("SloshTank", SLOSH), ("RigidTank", RIGID)):
        inst = Instance(unzipped[name])
        try:
            inst.init(**params)
            assert inst.step(0.0, 0.01) == OK
        finally:
            inst.free()


# --------------------------------------------------------------------------------------
# steps the FMUs refuse: Discard, a logged reason, the instance unchanged and usable
# --------------------------------------------------------------------------------------
def _outputs(inst):
    return tuple(inst.value(n) for n in inst.outputs)


@pytest.mark.parametrize("inputs, h, t, words", [
    ({"ax": 1e12}, 0.01, 0.0, ["failed", "1/8"]),             # blow-up: retried, then refused
    ({"vy": float("inf")}, 0.01, 0.0, ["non-finite input", "'vy': inf"]),
    ({}, 1e6, 0.0, ["SPH steps", "smaller communication step"]),
    ({}, 0.01, 1e10, ["|t| must be <= 1e+09"]),
    ({}, float("nan"), 0.0, ["H a finite number > 0"]),
])
def test_slosh_fmu_discards_and_stays_usable(unzipped, inputs, h, t, words):
    inst = Instance(unzipped["SloshTank"])
    try:
        inst.init(**SLOSH)
        assert inst.step(0.0, 0.01) == OK
        before = _outputs(inst)
        inst.set(**inputs)
        assert inst.step(t if t else 0.01, h) == DISCARD
        _assert_words(inst.log_text(), words)
        assert any(s == DISCARD for s, _, _ in inst.messages)
        assert _outputs(inst) == before                   # the liquid stayed at t
        inst.set(**{k: 0.0 for k in inputs})
        assert inst.step(0.01, 0.01) == OK                 # and steps on
        assert inst.value("particle_count") == 80
        assert all(math.isfinite(v) for v in _outputs(inst))
    finally:
        inst.free()


def test_absurd_acceleration_is_caught_by_a_named_check(unzipped):
    inst = Instance(unzipped["SloshTank"])
    try:
        inst.init(**SLOSH)
        inst.set(ax=1e12)
        assert inst.step(0.0, 0.01) == DISCARD
        text = inst.log_text()
        assert "SimulationDiverged" in text and "simulation diverged at t = " in text
        assert any(c in text for c in ("time step dt", "max |rho/rho0 - 1|", "outside the tank",
                                       "non-finite"))
    finally:
        inst.free()


@pytest.mark.parametrize("params, inputs, h, words", [
    ({"max_step": 1e-9}, {}, 0.01, ["substeps", "larger max_step"]),
    ({}, {"slosh_Fx": float("nan")}, 0.01, ["non-finite input", "'slosh_Fx': nan"]),
    ({"mass": 1e-300}, {"ext_Fx": 1e300}, 0.01, ["rigid tank step from t = 0 s", "finite"]),
])
def test_rigid_fmu_discards_and_stays_usable(unzipped, params, inputs, h, words):
    inst = Instance(unzipped["RigidTank"])
    try:
        inst.init(**{**RIGID, **params})
        before = (inst.value("x"), inst.value("vx"))
        inst.set(**inputs)
        assert inst.step(0.0, h) == DISCARD
        _assert_words(inst.log_text(), words)
        assert (inst.value("x"), inst.value("vx")) == before
        inst.set(**{k: 0.0 for k in inputs})
        if "max_step" not in params:
            assert inst.step(0.0, h) == OK
            assert inst.value("vx") > 0.0
    finally:
        inst.free()


# --------------------------------------------------------------------------------------
# what reaches a host that did not turn on debug logging, or has no logger at all
# --------------------------------------------------------------------------------------
ERROR = 3
REFUSED, FAILED, UNUSABLE = 1, 2, 3          # status_code (slosh_fmu.fmi.variables)


@pytest.mark.parametrize("params, inputs, code, words", [
    ({}, {"ax": NAN}, REFUSED, ["non-finite input", "'ax': nan"]),
    ({"density_error_limit": 1e-4, "max_retries": 1}, {}, FAILED,
     ["max |rho/rho0 - 1|", "limit 0.0001", "1/2"]),
    ({"density_error_limit": 1e-4, "max_retries": 0}, {}, UNUSABLE,
     ["max |rho/rho0 - 1|", "max_retries = 0"]),
])
def test_slosh_discard_reason_without_debug_logging(unzipped, params, inputs, code, words):
    """loggingOn = False: the discarded step's reason reaches the host's logger once, with
    status discard, and the status outputs give its kind and the same reason; a later
    step sets them back to 0 and '' (a refused input), or is refused with code 3 while the
    instance is unusable (the liquid lost with max_retries = 0)."""
    inst = Instance(unzipped["SloshTank"], logging_on=False)
    try:
        inst.init(**SLOSH, **params)
        assert inst.status() == (0, "")
        inst.set(**inputs)
        assert inst.step(0.0, 0.01) == DISCARD
        status, message = inst.status()
        assert status == code
        _assert_words(message, words)
        assert inst.messages == [(DISCARD, "logStatusDiscard", message)]
        inst.set(**{k: 0.0 for k in inputs})
        if code == UNUSABLE:
            assert inst.step(0.0, 0.01) == DISCARD
            status, again = inst.status()
            assert status == UNUSABLE and "failed earlier" in again and message in again
        elif code == REFUSED:
            assert inst.step(0.0, 0.01) == OK
            assert inst.status() == (0, "")
    finally:
        inst.free()


def test_rigid_discard_reason_without_debug_logging(unzipped):
    inst = Instance(unzipped["RigidTank"], logging_on=False)
    try:
        inst.init(**RIGID)
        inst.set(slosh_Fx=NAN)
        assert inst.step(0.0, 0.01) == DISCARD
        status, message = inst.status()
        assert status == REFUSED and "'slosh_Fx': nan" in message and "tank stays" in message
        assert inst.messages == [(DISCARD, "logStatusDiscard", message)]
        inst.set(slosh_Fx=0.0)
        assert inst.step(0.0, 0.01) == OK and inst.status() == (0, "")
    finally:
        inst.free()


def test_debug_logging_passes_each_discard_once(unzipped):
    """loggingOn = True: pythonfmu's wrapper forwards the message; it must not come twice."""
    inst = Instance(unzipped["SloshTank"], logging_on=True)
    try:
        inst.init(**SLOSH)
        inst.set(vy=NAN)
        assert inst.step(0.0, 0.01) == DISCARD
        assert [m for m in inst.messages if m[0] == DISCARD] == \
            [(DISCARD, "logStatusDiscard", inst.status()[1])]
    finally:
        inst.free()


@pytest.mark.parametrize("name, params", [("SloshTank", {**SLOSH, "dx": -0.01}),
                                          ("RigidTank", {**RIGID, "mass": 0.0})])
def test_refused_parameters_reach_a_host_without_debug_logging(unzipped, name, params):
    """An fmi2Fatal at initialisation comes with its reason, loggingOn = False."""
    inst = Instance(unzipped[name], logging_on=False)
    try:
        with pytest.raises(FMICallException) as err:
            inst.init(**params)
        assert err.value.status == FATAL
        (status, category, text), = inst.messages
        assert (status, category) == (ERROR, "logStatusError")
        _assert_words(text, [name, "parameters refused", "> 0"])
    finally:
        inst.free()


def test_wrong_accessor_is_an_error_with_its_reason_without_debug_logging(unzipped):
    inst = Instance(unzipped["RigidTank"], logging_on=False)
    try:
        inst.init(**RIGID)
        with pytest.raises(FMICallException):
            inst.fmu.getInteger([inst.vars["x"].valueReference])
        (status, _, text), = inst.messages
        assert status == ERROR and "get_integer failed" in text and "not of type Integer" in text
    finally:
        inst.free()


def test_restored_state_restores_the_status(unzipped):
    """The status outputs are part of the FMU state: restoring the state saved before a
    discarded step gives back code 0, and the step from there succeeds."""
    inst = Instance(unzipped["SloshTank"], logging_on=False)
    try:
        inst.init(**SLOSH)
        state = inst.fmu.getFMUstate()
        inst.set(ax=NAN)
        assert inst.step(0.0, 0.01) == DISCARD and inst.status()[0] == REFUSED
        inst.fmu.setFMUstate(state)
        assert inst.status() == (0, "")
        assert inst.step(0.0, 0.01) == OK
        inst.fmu.freeFMUstate(state)
    finally:
        inst.free()


def test_simulate_fmu_without_debug_logging_reports_the_failure(unzipped):
    """fmpy.simulate_fmu with debug_logging = False: the blow-up's reason reaches its
    logger, and the last row it records carries status_code 3 (max_retries = 0: the liquid
    is lost), what a host without any logger can read."""
    from fmpy import simulate_fmu

    got = []
    result = simulate_fmu(unzipped["SloshTank"], stop_time=0.05, output_interval=0.01,
                          debug_logging=False,
                          start_values={**SLOSH, "density_error_limit": 1e-4, "max_retries": 0},
                          logger=lambda env, name, status, cat, msg: got.append((status, msg)),
                          output=["slosh_Fx", "status_code"])
    assert result["time"][-1] == 0.0                    # fmpy ends the run at the discard
    assert list(result["status_code"]) == [0, UNUSABLE]
    assert [s for s, _ in got] == [DISCARD]
    assert b"max |rho/rho0 - 1|" in got[0][1]


# --------------------------------------------------------------------------------------
# the master's reaction
# --------------------------------------------------------------------------------------
class Flaky:
    """An FMUComponent whose doStep is discarded on a rule ``refuse(t, h)``. With
    ``compute_first`` the real FMU steps before the discard is reported (its state has
    moved: the master must restore it), else nothing is computed."""

    def __init__(self, comp, refuse, compute_first):
        self._c, self._refuse, self._first = comp, refuse, compute_first
        self.refused = []

    def __getattr__(self, name):
        return getattr(self._c, name)

    def step(self, t, h):
        if self._refuse(t, h):
            self.refused.append((round(t, 9), h))
            if self._first:
                self._c.step(t, h)
            return False
        return self._c.step(t, h)


def _coupled(fmu_paths, master, refuse=None, compute_first=False, halvings=3,
             slosh=None, rigid=None, duration=0.1, out_csv=None):
    s = FMUComponent(fmu_paths[0], "slosh", {**SLOSH, **(slosh or {})})
    r = FMUComponent(fmu_paths[1], "rigid", {**RIGID, **(rigid or {})})
    try:
        flaky = Flaky(s, refuse, compute_first) if refuse else s
        # at exactly H (the tank-wall limit would split H = 0.02 s of this 100 kg/m tank
        # into substeps; the subject here is the retry, test_coupling tests the limit)
        m = Master(flaky, r, 0.02, master=master, max_halvings=halvings, wall_limit=False)
        return m.run(duration, out_csv=out_csv), getattr(flaky, "refused", [])
    finally:
        s.close()
        r.close()


@pytest.mark.parametrize("master", ["gauss-seidel", "iqn-ils"])
def test_discarded_step_is_retried_with_smaller_h_from_saved_state(fmu_paths, master):
    """The slosh FMU refuses the step at t = 0.04 s with H = 0.02 s. Whether it computed
    first (state moved) or not, the master restores both FMUs and takes two steps of
    H / 2: the two runs agree bit for bit, the row records one halving."""
    refuse = lambda t, h: abs(t - 0.04) < 1e-9 and h > 0.015       # noqa: E731
    moved, log_m = _coupled(fmu_paths, master, refuse, compute_first=True)
    clean, log_c = _coupled(fmu_paths, master, refuse, compute_first=False)
    assert moved.success and clean.success
    assert len(log_m) >= 1 and len(log_c) >= 1
    assert len(moved.table) == len(clean.table) == 6
    for name in moved.table.dtype.names:
        np.testing.assert_array_equal(moved.table[name], clean.table[name], err_msg=name)
    assert list(moved.table["halvings"]) == [0, 0, 0, 1, 0, 0]
    assert moved.table["iterations"][3] >= 2          # two substeps, each one sweep or more


def test_iterative_master_finishes_with_its_best_iterate_when_an_iterate_is_refused(fmu_paths):
    """An IQN-ILS iterate whose sweep the slosh FMU discards (an extrapolated force the
    liquid cannot take) does not fail the step: the master restores both FMUs, drops its
    secant history and finishes the step with the best iterate so far, whose residual
    the row reports; the later steps converge again. Without a successful iterate yet (the
    first sweep refused) the step is retried with H halved, as before."""
    calls = {"n": 0}

    def refuse(t, h):   # the second sweep of the step from t = 0.04 s
        if abs(t - 0.04) < 1e-9:
            calls["n"] += 1
            return calls["n"] == 2
        return False

    r, log = _coupled(fmu_paths, "iqn-ils", refuse)
    assert r.success, r.message
    assert len(log) == 1
    T = r.table
    assert T["halvings"][3] == 0 and T["iterations"][3] == 3   # a sweep, one refused, the best
    assert 1e-6 < T["residual"][3] < np.inf                        # reported, not hidden
    assert np.all(T["residual"][4:] <= 1e-6)


def test_step_discarded_at_every_h_stops_and_keeps_every_row(fmu_paths, tmp_path):
    csv = tmp_path / "cut.csv"
    refuse = lambda t, h: t > 0.05                                   # noqa: E731
    result, log = _coupled(fmu_paths, "jacobi", refuse, halvings=2, out_csv=csv)
    assert not result.success
    assert "t = 0.06 s" in result.message and "discarded even with H / 4" in result.message
    assert len(log) == 3                                    # H, H/2, H/4 at t = 0.06
    np.testing.assert_allclose(result.table["time"], [0.0, 0.02, 0.04, 0.06])
    data = np.genfromtxt(csv, delimiter=",", names=True)
    assert data.dtype.names == result.table.dtype.names
    for name in data.dtype.names:
        np.testing.assert_allclose(data[name], result.table[name], rtol=1e-9, atol=1e-12)


def test_physical_blow_up_stops_the_master_with_the_rows_so_far(fmu_paths, tmp_path):
    """A push far beyond what the liquid's sound speed allows (100 kN on a 100 kg/m tank,
    c0 from gravity only): the density check fails inside the slosh FMU, its retries and
    the master's halvings fail too, and the run stops at a named time with every row
    before it, finite, in the CSV."""
    csv = tmp_path / "blow.csv"
    result, _ = _coupled(fmu_paths, "gauss-seidel", rigid={"push_amplitude": 1e5},
                         halvings=1, duration=0.4, out_csv=csv)
    assert not result.success, result.message
    assert "discarded even with H / 2" in result.message
    assert "max |rho/rho0 - 1|" in result.message or "time step" in result.message
    n = len(result.table)
    assert 2 <= n < 21
    assert all(np.all(np.isfinite(result.table[c])) for c in result.table.dtype.names)
    data = np.genfromtxt(csv, delimiter=",", names=True)
    assert data.shape == (n,)
    np.testing.assert_allclose(data["x"], result.table["x"], rtol=1e-9, atol=1e-15)


def test_fmus_without_saved_states_stop_at_once(fmu_paths):
    """If an FMU cannot save its state the master does not retry: one refusal stops it."""
    s = FMUComponent(fmu_paths[0], "slosh", SLOSH)
    r = FMUComponent(fmu_paths[1], "rigid", RIGID)
    try:
        s.can_save_state = False
        flaky = Flaky(s, lambda t, h: t > 0.01, compute_first=False)
        result = Master(flaky, r, 0.02, master="gauss-seidel", wall_limit=False).run(0.1)
        assert not result.success and "cannot save their state" in result.message
        assert len(flaky.refused) == 1 and len(result.table) == 2
    finally:
        s.close()
        r.close()


# --------------------------------------------------------------------------------------
# a representative point of the stability matrix (benchmarks/stability_matrix.py)
# --------------------------------------------------------------------------------------
def _momentum_error(table, tank_mass, f0, omega):
    """max |P - J| / max |J|: P = m vx + liquid_px, the system's momentum; J the push's
    impulse F0 (1 - cos(omega t)) / omega (the floor is frictionless, gravity vertical)."""
    p = tank_mass * table["vx"] + table["liquid_px"]
    j = f0 * (1.0 - np.cos(omega * table["time"])) / omega
    return float(np.max(np.abs(p - j)) / np.max(np.abs(j)))


@pytest.mark.parametrize("master", ["gauss-seidel", "iqn-ils"])
def test_added_mass_instability_at_mass_ratio_100(fmu_paths, master):
    """Tank B's liquid (184 kg/m) in a 1.84 kg/m tank, 500 N push, H = 0.01 s exchanged as
    it is (no tank-wall limit): the explicit Gauss-Seidel master's momentum error grows by
    orders of magnitude per step until the liquid's checks fail and the master stops
    (measured: at 0.03 s); IQN-ILS (with the limit, as by default) converges every step and
    keeps the momentum balance (measured 2e-5; bound 1e-3). With the limit Gauss-Seidel runs
    on, but its tank rattles: test_coupling.test_tank_wall_limit_*."""
    from slosh_fmu.cosim.run import cosimulate
    from slosh_fmu.scene.loader import load_scene

    mass = 0.96 * 0.192 * 1000.0 / 100.0
    scene = load_scene("paper-c-500N-100kg").replace(sph={"dx": DX}, body={"mass": mass})
    r = cosimulate(scene, master=master, step=0.01, duration=0.1,
                   fmu_dir=fmu_paths[0].parent, wall_limit=master != "gauss-seidel")
    err = _momentum_error(r.table, mass, 500.0, math.pi)
    if master == "gauss-seidel":
        assert not r.success and "discarded" in r.message
        assert 2 <= len(r.table) < 11 and err > 1.0
    else:
        assert r.success, r.message
        assert len(r.table) == 11 and err < 1e-3
