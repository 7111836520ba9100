"""Writing a run's files: the CSV and the plots that go with it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import plots
from .scene.derive import liquid_mass
from .theory.references import coupled_references, surface_line, sway_reference


def report_prescribed(scene, result, out: Path) -> list[Path]:
    """timeseries.csv, elevation and force histories against linear theory, snapshots."""
    out = Path(out)
    files = [out / "timeseries.csv"]
    result.to_csv(files[0])
    motion = result.extra["motion"]
    t = result.table["time"]
    ref = sway_reference(scene, motion, t, result.liquid_mass, probe_x=[scene.probe_x])
    refs = {}
    if ref is not None:
        refs = {"eta_left": [(t, ref.eta_left, "linear theory")],
                "eta_right": [(t, ref.eta_right, "linear theory")],
                "eta_probe": [(t, ref.eta_probe[:, 0], "linear theory")],
                "slosh_Fx": [(t, ref.force_x, "linear theory")]}
    labels = {"eta_left": "eta left wall (m)", "eta_right": "eta right wall (m)",
              "eta_probe": f"eta at x = {scene.probe_x:g} m (m)", "slosh_Fx": "slosh Fx (N/m)",
              "slosh_Fy": "slosh Fy (N/m)"}
    files.append(plots.plot_histories(result.table, out / "elevation.png",
                                      columns=("eta_left", "eta_right", "eta_probe"),
                                      reference=refs, ylabels=labels, title=scene.name))
    files.append(plots.plot_histories(result.table, out / "force.png", columns=("slosh_Fx", "slosh_Fy"),
                                      reference=refs, ylabels=labels, title=scene.name))
    if result.snapshots:
        def linear_surface(time):
            return surface_line(scene, motion, time, result.liquid_mass)
        reference = linear_surface if ref is not None else None
        files.append(plots.plot_snapshots(result.snapshots, scene.tank.length, scene.tank.height,
                                          out / "snapshots.png", reference=reference,
                                          fill_depth=scene.liquid.fill_depth, title=scene.name))
        files.append(plots.plot_surface_zoom(result.snapshots, out / "surface.png",
                                             fill_depth=scene.liquid.fill_depth, reference=reference,
                                             title=scene.name))
    return files


def with_columns(table, columns: dict):
    """A copy of a structured array with extra float columns appended."""
    names = table.dtype.names + tuple(c for c in columns if c not in table.dtype.names)
    out = np.zeros(len(table), dtype=[(n, "f8") for n in names])
    for n in table.dtype.names:
        out[n] = table[n]
    for n, v in columns.items():
        out[n] = v
    return out


def report_coupled(scene, result, out: Path) -> list[Path]:
    """timeseries.csv with x_rigid, vx_rigid, x_linear, vx_linear; displacement and
    velocity against both comparison models and the part sloshing adds; snapshots."""
    out = Path(out)
    t = result.table["time"]
    refs = coupled_references(scene, t, result.liquid_mass)
    table = with_columns(result.table, refs)
    result.table = table
    files = [out / "timeseries.csv"]
    result.to_csv(files[0])
    series = {"x": [(t, refs["x_rigid"], "fully filled (rigid liquid)"), (t, refs["x_linear"], "linear mechanical model")],
              "vx": [(t, refs["vx_rigid"], "fully filled (rigid liquid)"), (t, refs["vx_linear"], "linear mechanical model")]}
    labels = {"x": "tank x (m)", "vx": "tank vx (m/s)", "slosh_Fx": "slosh Fx (N/m)"}
    files.append(plots.plot_histories(table, out / "tank_motion.png", columns=("x", "vx"), reference=series,
                                      ylabels=labels, title=scene.name))
    diff = with_columns(table, {"dx_slosh": table["x"] - refs["x_rigid"],
                                "dvx_slosh": table["vx"] - refs["vx_rigid"]})
    lin = {"dx_slosh": [(t, refs["x_linear"] - refs["x_rigid"], "linear mechanical model")],
           "dvx_slosh": [(t, refs["vx_linear"] - refs["vx_rigid"], "linear mechanical model")]}
    files.append(plots.plot_histories(diff, out / "sloshing_part.png", columns=("dx_slosh", "dvx_slosh"),
                                      reference=lin, ylabels={"dx_slosh": "x - x_rigid (m)",
                                                              "dvx_slosh": "vx - vx_rigid (m/s)"},
                                      title=f"{scene.name}: what sloshing adds"))
    files.append(plots.plot_histories(table, out / "force.png", columns=("slosh_Fx", "eta_left"),
                                      ylabels=labels, title=scene.name))
    if result.snapshots:
        files.append(plots.plot_snapshots(result.snapshots, scene.tank.length, scene.tank.height,
                                          out / "snapshots.png", fill_depth=scene.liquid.fill_depth,
                                          title=scene.name))
    return files


def report_cosim(scene, result, out: Path, title: str) -> list[Path]:
    """timeseries.csv of a co-simulation with the comparison models' x and vx;
    tank_motion.png (the tank against the fully filled and the linear mechanical models)
    and coupling.png (the exchanged load and the sweeps per step)."""
    out = Path(out)
    t = result.table["time"]
    refs = coupled_references(scene, t, liquid_mass(scene))
    result.table = with_columns(result.table, refs)
    files = [out / "timeseries.csv"]
    result.to_csv(files[0])
    series = {"x": [(t, refs["x_rigid"], "fully filled"), (t, refs["x_linear"], "linear mechanical model")],
              "vx": [(t, refs["vx_rigid"], "fully filled"), (t, refs["vx_linear"], "linear mechanical model")]}
    labels = {"x": "tank x (m)", "vx": "tank vx (m/s)",
              "slosh_Fx_mean": "exchanged slosh Fx (N/m)", "iterations": "sweeps per step (-)"}
    files.append(plots.plot_histories(result.table, out / "tank_motion.png", columns=("x", "vx"),
                                      reference=series, ylabels=labels, title=title))
    files.append(plots.plot_histories(result.table, out / "coupling.png",
                                      columns=("slosh_Fx_mean", "iterations"), ylabels=labels,
                                      title=title))
    return files
