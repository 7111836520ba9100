"""The package's public entry points: one function per way of running a scene.

- :func:`simulate` runs a scene in one process: under its prescribed tank motion, or, for
  a coupled scene (a ``[body]`` table), with the paper's monolithic solver;
- :func:`cosimulate` runs a coupled scene as a co-simulation of the two FMUs
  (``SloshTank.fmu``, ``RigidTank.fmu``, built on first use) under a master algorithm.

Both take a :class:`~slosh_fmu.scene.model.Scene` or a scene's name or path, and return a
result with ``table`` (a structured numpy array: a ``time`` field and one field per
variable), ``success`` and ``message`` (a physical failure is reported there, with every
row up to it kept; a misuse raises :class:`~slosh_fmu.errors.ParameterError`), and
``to_csv(path)``.

    >>> import slosh_fmu
    >>> r = slosh_fmu.cosimulate("paper-c-30N-100kg", master="iqn-ils", step=0.01)
    >>> r.success, r["vx"][-1]
"""

from __future__ import annotations

from pathlib import Path

from .cosim.masters import EXTRAPOLATIONS, MASTERS, CosimResult
from .cosim.run import cosimulate as _cosimulate
from .errors import ParameterError, check_choice, check_positive
from .liquid.registry import FIDELITIES
from .scene.loader import load_scene
from .scene.model import Scene
from .simulation.monolithic import simulate_coupled
from .simulation.prescribed import simulate as _simulate_prescribed
from .simulation.recorder import RunResult


def _scene(scene) -> Scene:
    if isinstance(scene, Scene):
        return scene
    if isinstance(scene, (str, Path)):
        return load_scene(scene)
    raise ParameterError(f"scene = {scene!r} must be a Scene, a shipped scene's name or a "
                         "path to a .toml file")


def simulate(scene, *, duration: float | None = None, dx: float | None = None,
             progress: bool = False, snapshot_times=None) -> RunResult:
    """Run ``scene`` in one process and return its :class:`RunResult`.

    A prescribed-motion scene runs the SPH liquid under its ``[motion]``; a coupled scene
    (``[body]``) runs liquid and tank together with the monolithic solver. ``duration``
    (s) and ``dx`` (m) override the scene's; ``snapshot_times`` (s) its free-surface
    snapshots; ``progress`` shows a progress bar.
    """
    s = _scene(scene)
    if dx is not None:
        s = s.replace(sph={"dx": dx})
    if s.body is not None:
        return simulate_coupled(s, duration=duration, progress=progress,
                                snapshot_times=snapshot_times)
    return _simulate_prescribed(s, duration=duration, progress=progress,
                                snapshot_times=snapshot_times)


def cosimulate(scene, *, master: str = "iqn-ils", step: float = 0.005,
               fidelity: str = "sph", duration: float | None = None, dx: float | None = None,
               extrapolation: str = "constant", wall_limit: bool = True,
               fmu_dir="dist", out_csv=None, progress: bool = False,
               slosh_parameters: dict | None = None, **master_options) -> CosimResult:
    """Co-simulate a coupled scene: the slosh FMU and the rigid-tank FMU under ``master``.

    ``master``: one of ``jacobi``, ``gauss-seidel``, ``iterative``, ``aitken``,
    ``iqn-ils`` (the default: it takes a light tank's tank-wall mode implicitly, where the
    explicit ones can feed it, theory.md §8.4); ``step``: the communication step H (s); ``fidelity``: the slosh FMU's
    liquid model (``sph``, ``linear``, ``frozen``, ``auto``); ``extrapolation`` of the
    explicit masters' exchanged load (``constant``, ``linear``); ``wall_limit``: split H
    into the substeps a light tank's tank-wall mode needs; ``fmu_dir``: where the FMUs are
    (built there when missing or stale); ``out_csv``: also append each row to this file as
    it is computed; ``slosh_parameters``: further slosh FMU parameters by name;
    ``master_options``: ``tol``, ``max_iter``, ``force``, ``max_halvings``, ``wall_span``
    (how many times the rigid FMU's ``max_communication_step`` one substep may span,
    theory.md eq. (77); default 1 for ``jacobi`` and ``gauss-seidel``, 4 for the iterative
    masters).
    """
    check_choice("master", master, MASTERS)
    if master_options.get("wall_span") is not None:
        check_positive("wall_span", master_options["wall_span"])
    check_choice("fidelity", fidelity, tuple(FIDELITIES))
    check_choice("extrapolation", extrapolation, EXTRAPOLATIONS)
    check_positive("step", step)
    s = _scene(scene)
    if dx is not None:
        s = s.replace(sph={"dx": dx})
    overrides = {"fidelity": fidelity, **(slosh_parameters or {})}
    return _cosimulate(s, master=master, step=step, duration=duration, fmu_dir=fmu_dir,
                       extrapolation=extrapolation, progress=progress, out_csv=out_csv,
                       slosh_parameters=overrides, wall_limit=wall_limit, **master_options)
