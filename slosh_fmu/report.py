"""Writing a run's files: the CSV and the plots that go with it."""

from __future__ import annotations

from pathlib import Path

from . import plots
from .references import surface_line, sway_reference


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
        reference = None
        if ref is not None:
            def reference(time):
                return surface_line(scene, motion, time, result.liquid_mass)
        files.append(plots.plot_snapshots(result.snapshots, scene.tank.length, scene.tank.height,
                                          out / "snapshots.png", reference=reference,
                                          fill_depth=scene.liquid.fill_depth, title=scene.name))
        files.append(plots.plot_surface_zoom(result.snapshots, out / "surface.png",
                                             fill_depth=scene.liquid.fill_depth, reference=reference,
                                             title=scene.name))
    return files
