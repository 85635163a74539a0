"""Matplotlib drawings of the floor: aisles, stations K and M, obstacles Z, robots and paths."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PHASE_COLOURS = {"to_pickup": "tab:blue", "loading": "tab:cyan", "to_dropoff": "tab:orange",
                 "unloading": "gold", "done": "grey", "waiting": "tab:pink"}


def draw_floor(ax, floor, obstacles):
    """Aisles as grey lines, K green squares, M purple squares, Z red crosses."""
    lay = floor.layout
    for a, b in lay.aisles():
        ax.plot([a[0] * lay.spacing, b[0] * lay.spacing], [a[1] * lay.spacing, b[1] * lay.spacing],
                color="0.85", lw=2.5, zorder=1)
    if not lay.is_grid:  # any network: every lane as SUMO shapes it, one-way ones marked
        for eid, shapes in floor.lane_shapes.items():
            for shape in shapes:
                ax.plot(shape[:, 0], shape[:, 1], color="0.85", lw=2.5, zorder=1, solid_capstyle="butt")
            i = floor.index[eid]
            if not floor.reverse[i]:
                mid, ahead = floor.lane_point(i, 0, floor.length[i] / 2), floor.lane_point(i, 0, floor.length[i] / 2 + 1)
                ax.annotate("", ahead, mid, arrowprops=dict(arrowstyle="-|>", color="0.55", lw=1.2), zorder=2)
    for name, s in floor.stations.items():
        colour = "tab:green" if s.kind == "pickup" else "tab:purple"
        ax.scatter(*s.xy, marker="s", s=90, color=colour, zorder=3)
        ax.annotate(name, s.xy, xytext=(4, 4), textcoords="offset points", fontsize=8, color=colour)
    for name, aisle in obstacles.items():
        xy = tuple(floor.marker_xy(aisle))
        ax.scatter(*xy, marker="X", s=110, color="tab:red", zorder=3)
        ax.annotate(name, xy, xytext=(4, -10), textcoords="offset points", fontsize=8, color="tab:red")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def draw_frame(floor, obstacles, x, y, phases, title=""):
    """One RGB frame (H, W, 3) uint8 of robots on the floor, coloured by task phase."""
    fig, ax = plt.subplots(figsize=(6, 6), dpi=80)
    draw_floor(ax, floor, obstacles)
    ax.scatter(x, y, s=25, c=[PHASE_COLOURS.get(p, "k") for p in phases], zorder=4)
    ax.set_title(title)
    fig.canvas.draw()
    frame = np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
    plt.close(fig)
    return frame


def draw_path_lines(ax, paths: dict, starts: dict):
    """Each robot's driven path on `ax`: the leg to K solid, the leg to M dashed."""
    colours = plt.cm.tab10(np.linspace(0, 1, 10))
    for k, (robot, path) in enumerate(paths.items()):
        if not path:
            continue
        c = colours[k % 10]
        t, px, py, phase = zip(*path)
        px, py = np.array(px), np.array(py)
        loaded = np.array([p in ("to_dropoff", "unloading") for p in phase])
        first = ~loaded
        ax.plot(px[first], py[first], color=c, lw=1.6, label=f"{robot} to pick-up", zorder=2)
        if loaded.any():
            ax.plot(px[loaded], py[loaded], color=c, lw=1.6, ls="--", label=f"{robot} to drop-off", zorder=2)
        sx, sy = starts[robot]
        ax.scatter([sx], [sy], marker="o", s=70, color=c, edgecolor="k", zorder=5)
        ax.annotate(robot, (sx, sy), xytext=(-12, 6), textcoords="offset points", fontsize=10, weight="bold")


def draw_paths(floor, obstacles, paths: dict, starts: dict, out_file, title=""):
    """The floor with each robot's driven path, saved to `out_file`."""
    fig, ax = plt.subplots(figsize=(8, 8), dpi=110)
    draw_floor(ax, floor, obstacles)
    draw_path_lines(ax, paths, starts)
    ax.set_title(title)
    if len(paths) <= 10:  # a legend for a whole fleet would hide the floor
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1), fontsize=8)
    fig.tight_layout()
    fig.savefig(out_file)
    plt.close(fig)
