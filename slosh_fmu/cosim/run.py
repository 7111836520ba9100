"""A coupled run as a co-simulation of SloshTank.fmu and an FMU in the rigid tank's role.

The role of the rigid tank (the body the liquid rides on: kinematics ``x, y, phi, vx, vy,
omega, ax, ay, alpha`` out, the slosh load ``slosh_Fx, slosh_Fy, slosh_Mz`` in) can be
played by RigidTank.fmu (:func:`cosimulate`, a coupled scene) or by any FMU with those
names, for example the Structure FMU written in C (:func:`cosimulate_fmus`).
"""

from __future__ import annotations

import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

from ..errors import CouplingError
from ..fmi import build
from ..fmi.bundle import BUNDLE_NAME_FILE, bundle_name
from ..fmi.parameters import fmu_parameters
from .fmpy_component import FMUComponent
from .masters import CosimResult, Master

FMU_NAMES = ("SloshTank", "RigidTank")


def _fmu_bundle(path) -> str | None:
    """The bundle name an FMU carries (``resources/slosh_fmu_bundle.txt``), or None."""
    try:
        with zipfile.ZipFile(path) as z:
            return z.read(f"resources/{BUNDLE_NAME_FILE}").decode().strip()
    except (OSError, KeyError, zipfile.BadZipFile):
        return None


def _fmu_guid(path) -> str | None:
    """The guid attribute of an FMU's modelDescription.xml, or None."""
    try:
        with zipfile.ZipFile(path) as z:
            return ET.fromstring(z.read("modelDescription.xml")).get("guid")
    except (OSError, KeyError, zipfile.BadZipFile, ET.ParseError):
        return None


def is_current(name: str, path) -> bool:
    """Whether ``path`` is the FMU ``name`` built from the current sources: for the
    pythonfmu FMUs the bundle name (a digest of the package's sources), for the C
    Structure FMU the GUID (a digest of its C source and modelDescription)."""
    path = Path(path)
    if not path.is_file():
        return False
    if name == "Structure":
        return _fmu_guid(path) == build.structure_guid()
    return _fmu_bundle(path) == bundle_name()


def ensure_fmu(name: str, fmu_dir="dist") -> Path:
    """The path of ``<fmu_dir>/<name>.fmu``, built there (:func:`slosh_fmu.fmi.build.build_fmu`)
    if missing or built from other sources than the current ones (:func:`is_current`)."""
    d = Path(fmu_dir)
    path = d / f"{name}.fmu"
    if not is_current(name, path):
        try:
            build.build_fmu(name, d)
        except Exception as exc:  # the build's own failure, reported with its cause
            raise CouplingError(f"building {name}.fmu into {d} failed: "
                                f"{type(exc).__name__}: {exc}") from exc
    return path


def ensure_fmus(fmu_dir="dist", names=FMU_NAMES) -> tuple[Path, ...]:
    """Paths of the FMUs ``names`` (default SloshTank.fmu and RigidTank.fmu) in ``fmu_dir``,
    each built there if missing or stale (:func:`ensure_fmu`)."""
    return tuple(ensure_fmu(name, fmu_dir) for name in names)


def cosimulate_fmus(slosh_fmu, slosh_parameters: dict, rigid_fmu, rigid_parameters: dict, *,
                    duration: float, master="iqn-ils", step=0.005, extrapolation="constant",
                    force="mean", tol=1e-6, max_iter=30, progress=False, out_csv=None,
                    max_halvings=3, wall_limit=True, wall_span=None,
                    rigid_instance="rigid") -> CosimResult:
    """Run SloshTank.fmu (``slosh_fmu``, a path) with ``slosh_parameters`` on the FMU
    ``rigid_fmu`` (any FMU with the rigid tank's kinematic outputs and slosh-load inputs)
    with ``rigid_parameters``, under ``master`` for ``duration`` s; the other arguments are
    :class:`~slosh_fmu.cosim.masters.Master`'s and :meth:`Master.run`'s."""
    slosh = FMUComponent(slosh_fmu, "slosh", slosh_parameters)
    try:
        rigid = FMUComponent(rigid_fmu, rigid_instance, rigid_parameters)
    except BaseException:
        slosh.close()
        raise
    try:
        m = Master(slosh, rigid, step, master=master, extrapolation=extrapolation, force=force,
                   tol=tol, max_iter=max_iter, max_halvings=max_halvings, wall_limit=wall_limit,
                   wall_span=wall_span)
        return m.run(duration, progress=progress, out_csv=out_csv)
    finally:
        slosh.close()
        rigid.close()


def cosimulate(scene, *, master="iqn-ils", step=0.005, duration=None, fmu_dir="dist",
               extrapolation="constant", force="mean", tol=1e-6, max_iter=30,
               progress=False, out_csv=None, max_halvings=3, slosh_parameters=None,
               wall_limit=True, wall_span=None) -> CosimResult:
    """Run a coupled scene as a co-simulation of the two FMUs under ``master``; with
    ``out_csv`` the rows are appended to that file as they are computed (:meth:`Master.run`).
    ``slosh_parameters`` override the slosh FMU's parameters from the scene (for example
    ``{"fidelity": "linear"}``); ``wall_limit`` the tank-wall limit on H
    (:mod:`slosh_fmu.cosim.masters`)."""
    slosh_path, rigid_path = ensure_fmus(fmu_dir)
    p_slosh, p_rigid = fmu_parameters(scene)
    p_slosh.update(slosh_parameters or {})
    return cosimulate_fmus(slosh_path, p_slosh, rigid_path, p_rigid,
                           duration=scene.duration if duration is None else duration,
                           master=master, step=step, extrapolation=extrapolation, force=force,
                           tol=tol, max_iter=max_iter, progress=progress, out_csv=out_csv,
                           max_halvings=max_halvings, wall_limit=wall_limit,
                           wall_span=wall_span)
