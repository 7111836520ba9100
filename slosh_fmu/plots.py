"""Figures of a run (matplotlib, Agg backend): time histories against references,
free-surface snapshots. Each function writes one PNG and returns its path."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _save(fig, path) -> Path:
    path = Path(path)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_histories(table, path, *, columns, reference=None, ylabels=None, title=""):
    """One panel per column of ``table`` against time, with ``reference[column]`` (a dict
    of (t, values, label) tuples) drawn dashed where given."""
    fig, axes = plt.subplots(len(columns), 1, figsize=(8, 2.4 * len(columns)), sharex=True, squeeze=False)
    for ax, col in zip(axes[:, 0], columns):
        ax.plot(table["time"], table[col], lw=1.2, label=f"SPH {col}")
        for ref in (reference or {}).get(col, []):
            t, v, label = ref
            ax.plot(t, v, "--", lw=1.2, label=label)
        ax.set_ylabel((ylabels or {}).get(col, col))
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    axes[-1, 0].set_xlabel("time (s)")
    if title:
        axes[0, 0].set_title(title)
    return _save(fig, path)


def plot_snapshots(snapshots, length, height, path, *, reference=None, fill_depth=None, title=""):
    """Particles coloured by speed and the SPH free surface at each snapshot time;
    ``reference(t) -> (x, y)`` draws the linear-theory surface dashed."""
    n = max(len(snapshots), 1)
    fig, axes = plt.subplots(n, 1, figsize=(8, 3.0 * n), squeeze=False)
    for ax, snap in zip(axes[:, 0], snapshots):
        sc = ax.scatter(snap.x, snap.y, c=snap.speed, s=4, cmap="viridis")
        ax.plot(snap.surface_x, snap.surface_y, "r-", lw=1.0, label="SPH surface (c = 1/2)")
        if reference is not None:
            rx, ry = reference(snap.time)
            ax.plot(rx, ry, "k--", lw=1.0, label="linear theory")
        ax.set_xlim(0, length)
        top = height if fill_depth is None else min(height, 2.0 * fill_depth)
        ax.set_ylim(0, top)
        ax.set_aspect("equal")
        ax.set_title(f"{title} t = {snap.time:.2f} s")
        fig.colorbar(sc, ax=ax, label="|v_r| (m/s)")
        ax.legend(loc="upper right", fontsize=7)
    return _save(fig, path)


def plot_surface_zoom(snapshots, path, *, fill_depth, reference=None, title=""):
    """The free-surface lines alone, elevation magnified, against linear theory."""
    fig, ax = plt.subplots(figsize=(8, 3.5))
    for snap in snapshots:
        (line,) = ax.plot(snap.surface_x, np.asarray(snap.surface_y) - fill_depth, lw=1.2,
                          label=f"SPH t = {snap.time:.2f} s")
        if reference is not None:
            rx, ry = reference(snap.time)
            ax.plot(rx, np.asarray(ry) - fill_depth, "--", color=line.get_color(), lw=1.0,
                    label=f"linear t = {snap.time:.2f} s")
    ax.set_xlabel("x from the left wall (m)")
    ax.set_ylabel("surface elevation (m)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title(title)
    return _save(fig, path)


def plot_compare(rows, path, *, title=""):
    """Error against monolithic versus H and versus wall time, one line per master."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    masters = sorted({r["master"] for r in rows if r["master"] != "monolithic"})
    for m in masters:
        rs = sorted((r for r in rows if r["master"] == m), key=lambda r: r["step"])
        h = [r["step"] for r in rs]
        e = [max(r["vx"], 1e-16) for r in rs]
        a1.loglog(h, e, "o-", label=m)
        a2.loglog([r["wall_time"] for r in rs], e, "o-", label=m)
    a1.set_xlabel("communication step H (s)")
    a2.set_xlabel("wall time (s)")
    for a in (a1, a2):
        a.set_ylabel("max |v - v_monolithic| (m/s)")
        a.grid(alpha=0.3, which="both")
        a.legend(fontsize=8)
    a1.set_title(title)
    return _save(fig, path)
