"""Matplotlib figures of the experiments, drawn from aggregated tables alone.

Every plot shows the mean over training seeds with its 95% confidence interval (a shaded
band or error bars) and, where the paper states a number, that number as a black marker.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from analysis.episodes import replace_atomic  # noqa: E402

NAMES = {"ddqn": "Double-DQN (proposed)", "dqn": "DQN", "ddpg": "DDPG", "td3": "TD3", "tracking": "tracking",
         "tracking-balanced": "balanced tracking",
         "planner": "reservation planner", "ddqn-shield": "Double-DQN under the shield"}
COLOURS = {"ddqn": "tab:blue", "dqn": "tab:orange", "ddpg": "tab:green", "td3": "tab:red", "tracking": "0.35",
           "tracking-balanced": "tab:brown",
           "planner": "tab:purple", "ddqn-shield": "tab:cyan"}


def label(name) -> str:
    return NAMES.get(str(name), str(name))


def save(fig, path: Path) -> None:
    """Write the PNG atomically (temporary file, then rename) and close the figure."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".png")
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=110, bbox_inches="tight", metadata={"Software": None})
        replace_atomic(tmp, path)
    finally:
        plt.close(fig)
        Path(tmp).unlink(missing_ok=True)


def lines_with_band(agg: pd.DataFrame, x: str, series: str, title: str, xlabel: str, ylabel: str,
                    path: Path, floor: float | None = None, floor_label: str = "", colours=None, ylim=None):
    """One line per value of `series` over `x`, with its confidence band (drawn within
    `ylim`, e.g. 0..1 for a rate; the CSV keeps the interval as computed)."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for k, (name, g) in enumerate(agg.groupby(series, sort=True)):
        g = g.sort_values(x)
        c = (colours or {}).get(str(name), plt.cm.viridis(k / max(agg[series].nunique() - 1, 1)))
        ax.plot(g[x], g["mean"], marker="o", ms=3, color=c, label=f"{label(name)}" if series != "robots"
                else f"{name} robot{'s' if name != 1 else ''}")
        ax.fill_between(g[x], g["ci_low"], g["ci_high"], color=c, alpha=0.18, lw=0)
    if floor is not None:
        ax.axhline(floor, color="k", ls=":", lw=1, label=floor_label)
    if ylim is not None:
        ax.set_ylim(*ylim)
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, path)


def grouped_bars(agg: pd.DataFrame, group: str, series: str, title: str, xlabel: str, ylabel: str, path: Path,
                 reference: dict | None = None, reference_label: str = "paper", ylim=None):
    """Bars of `series` side by side within each `group`, with confidence error bars;
    `reference` maps a group (or None for all) to the paper's value."""
    groups = sorted(agg[group].unique(), key=lambda v: (str(type(v)), v))
    names = list(dict.fromkeys(agg[series]))
    width = 0.8 / max(len(names), 1)
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    xs = np.arange(len(groups))
    for k, name in enumerate(names):
        g = agg[agg[series] == name].set_index(group).reindex(groups)
        err = np.vstack([g["mean"] - g["ci_low"], g["ci_high"] - g["mean"]])
        ax.bar(xs + (k - (len(names) - 1) / 2) * width, g["mean"], width, yerr=np.nan_to_num(err), capsize=3,
               color=COLOURS.get(str(name)), label=label(name))
    if reference:
        for i, gval in enumerate(groups):
            ref = reference.get(gval, reference.get(None))
            if ref is not None:
                ax.plot([i - 0.42, i + 0.42], [ref, ref], color="k", lw=1.5,
                        label=reference_label if i == 0 else None)
    if ylim is not None:
        ax.set_ylim(*ylim)
    ax.set_xticks(xs, [str(g) for g in groups])
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, path)


def panels(aggs: list[tuple[pd.DataFrame, str, str]], x: str, series: str, title: str, path: Path):
    """Side-by-side bar panels, one per (aggregated table, panel title, y label), each
    with `series` bars per value of `x` and confidence error bars."""
    fig, axes = plt.subplots(1, len(aggs), figsize=(5.2 * len(aggs), 4.2))
    for ax, (agg, panel, ylabel) in zip(np.atleast_1d(axes), aggs):
        groups = sorted(agg[x].unique())
        names = list(dict.fromkeys(agg[series]))
        width = 0.8 / max(len(names), 1)
        xs = np.arange(len(groups))
        for k, name in enumerate(names):
            g = agg[agg[series] == name].set_index(x).reindex(groups)
            err = np.vstack([g["mean"] - g["ci_low"], g["ci_high"] - g["mean"]])
            ax.bar(xs + (k - (len(names) - 1) / 2) * width, g["mean"], width, yerr=np.nan_to_num(err),
                   capsize=3, color=COLOURS.get(str(name)), label=label(name))
        ax.set_xticks(xs, [str(v) for v in groups])
        ax.set_title(panel, fontsize=10)
        ax.set_xlabel(x)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3, axis="y")
    np.atleast_1d(axes)[0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    save(fig, path)


def draw_map(ax, floor: pd.DataFrame):
    """The floor from map.csv: aisles grey, K green, M purple, Z red crosses."""
    for r in floor[floor["kind"] == "aisle"].itertuples():
        ax.plot([r.x0, r.x1], [r.y0, r.y1], color="0.85", lw=2.5, zorder=1)
    style = {"pickup": ("s", "tab:green"), "dropoff": ("s", "tab:purple"), "obstacle": ("X", "tab:red")}
    for kind, (marker, colour) in style.items():
        for r in floor[floor["kind"] == kind].itertuples():
            ax.scatter([r.x0], [r.y0], marker=marker, s=100, color=colour, zorder=3)
            ax.annotate(r.name, (r.x0, r.y0), xytext=(4, 4), textcoords="offset points", fontsize=8, color=colour)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def draw_paths(ax, paths: pd.DataFrame, robots):
    colours = dict(zip(sorted(paths["robot"].unique()), plt.cm.tab10.colors))
    for robot in robots:
        p = paths[paths["robot"] == robot].sort_values("t")
        if p.empty:
            continue
        c = colours[robot]
        start = p[p["phase"] == "start"]
        moving = p[p["phase"] != "start"]
        loaded = moving["phase"].isin(["to_dropoff", "unloading"]).to_numpy()
        ax.plot(moving["x"][~loaded], moving["y"][~loaded], color=c, lw=1.8, label=f"{robot} to pick-up", zorder=2)
        ax.plot(moving["x"][loaded], moving["y"][loaded], color=c, lw=1.8, ls="--", label=f"{robot} to drop-off",
                zorder=2)
        if len(start):
            ax.scatter(start["x"], start["y"], s=80, color=c, edgecolor="k", zorder=5)
            ax.annotate(robot, (start["x"].iloc[0], start["y"].iloc[0]), xytext=(-12, 6),
                        textcoords="offset points", fontsize=10, weight="bold")
