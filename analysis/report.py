"""Rebuild every figure, aggregated table and reports/summary.md from the raw CSVs on disk,
without training or simulating: python -m analysis.report [--reports reports]

Reads reports/<experiment>/episodes.csv (written by agents.experiments), writes beside it
aggregated.csv (mean and 95% confidence interval over training seeds, one row per group and
metric) and the experiment's PNG, then reports/summary.md: our numbers beside the
paper's, with a sentence where they differ. Every number comes from the CSVs.
"""
from __future__ import annotations

import math
import os
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from analysis import figures
from analysis.episodes import replace_atomic, write_csv_atomic
from analysis.metrics import aggregate, r_squared_from_sums
from networks.cli import ArgumentParser

PAPER = {
    "fig7": "success rate above 80% overall, for groups of 1, 2, 4 and 8 robots",
    "fig8": "the proposed Double-DQN reaches the highest success rate at 8 robots",
    "fig9": "the proposed learner converges fastest, to an average reward of about 0.6",
    "fig10": "R^2 of the proposed learner above 0.9",
    "fig11": "success rate 0.80 at 20 robots and 0.78 at 40-160",
    "fig12": "success rate 0.80 at 20 robots and 0.78 at 40-160 with obstacles placed at random",
    "fig13_14": "the optimal paths of robots A and D drawn on the map",
    "table3": "tracking model 178 s completion / 98 s idle; proposed 56 s / 12 s",
    "compare": "not in the paper, which compares only with a tracking model; this compares with what a "
               "factory would deploy instead, a reservation-based fleet planner",
}
PAPER_CAPACITY = {20: 0.80, 40: 0.78, 80: 0.78, 160: 0.78}


def _long(frames: list[pd.DataFrame]) -> pd.DataFrame:
    return pd.concat([f for f in frames if len(f)], ignore_index=True)


def _agg(per_unit: pd.DataFrame, by: list[str], metrics: list[str]) -> pd.DataFrame:
    """Mean and CI over the rows of `per_unit` (one per training seed) for each metric."""
    out = []
    for m in metrics:
        a = aggregate(per_unit, by, m)
        a.insert(len(by), "metric", m)
        out.append(a)
    return _long(out)


def _units(df: pd.DataFrame) -> pd.DataFrame:
    """The unit of spread: the training seed for a learner; for the tracking controller,
    which is not trained, the episode."""
    df = df.copy()
    if "train_seed" not in df:
        df["train_seed"] = np.nan
    df["unit"] = np.where(df["train_seed"].notna(), "train_seed " + df["train_seed"].astype(str),
                          "episode " + df["seed"].astype(str))
    return df


def _value(agg, metric, **where):
    rows = agg[agg["metric"] == metric]
    for k, v in where.items():
        rows = rows[rows[k] == v]
    return float(rows["mean"].iloc[0]) if len(rows) else float("nan")


def _fmt(v, digits=2) -> str:
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{digits}f}"


def _ci(row, digits=2) -> str:
    return f"{_fmt(row['mean'], digits)} [{_fmt(row['ci_low'], digits)}, {_fmt(row['ci_high'], digits)}]"


def _pivot(agg: pd.DataFrame, metric: str, index: str, columns: str, digits=2) -> str:
    """A markdown table of "mean [low, high]" cells."""
    a = agg[agg["metric"] == metric].copy()
    a["cell"] = a.apply(lambda r: _ci(r, digits), axis=1)
    t = a.pivot(index=index, columns=columns, values="cell")
    t.index = [figures.label(i) for i in t.index]
    t.columns = [figures.label(c) for c in t.columns]
    return _markdown(t, index_name=index)


def _markdown(t: pd.DataFrame, index_name: str = "") -> str:
    head = "| " + " | ".join([index_name] + [str(c) for c in t.columns]) + " |"
    sep = "|" + "---|" * (len(t.columns) + 1)
    rows = ["| " + " | ".join([str(i)] + [str(v) if not pd.isna(v) else "-" for v in r]) + " |"
            for i, r in zip(t.index, t.to_numpy())]
    return "\n".join([head, sep] + rows)


# ---------------------------------------------------------------------------- experiments
def training_curve(raw: pd.DataFrame, series: str, folder: Path, title: str, exp: str) -> tuple[pd.DataFrame, str]:
    """fig7 / fig8: greedy validation success over training, mean over seeds with CI."""
    per_seed = raw.groupby([series, "episode", "train_seed"], as_index=False)[
        ["success_rate", "reward_per_step", "collisions"]].mean()
    agg = _agg(per_seed, [series, "episode"], ["success_rate", "reward_per_step", "collisions"])
    s = agg[agg["metric"] == "success_rate"]
    figures.lines_with_band(s, "episode", series, title, "training episodes", "success rate (validation, greedy)",
                            folder / f"{exp}.png", floor=0.8, floor_label="paper's floor (0.8)",
                            colours=figures.COLOURS if series == "algo" else None, ylim=(-0.05, 1.05))
    last = s[s["episode"] == s.groupby(series)["episode"].transform("max")]
    table = last.set_index(series)[["episode", "n", "mean", "ci_low", "ci_high"]]
    # the level over the last three points, and the best point: training is not monotone
    points = sorted(per_seed["episode"].unique())[-3:]
    tail = per_seed[per_seed["episode"].isin(points)].groupby([series, "train_seed"], as_index=False)["success_rate"].mean()
    tail = aggregate(tail, [series], "success_rate").set_index(series)
    best = s.loc[s.groupby(series)["mean"].idxmax()].set_index(series)
    labels = [figures.label(i) if series == "algo" else f"{i} robot{'s' if i != 1 else ''}" for i in table.index]
    lines = [f"Validation success (mean [95% CI] over {int(last['n'].max())} training seeds): at the end of "
             f"training ({int(last['episode'].max())} episodes), over the last three evaluations (episodes "
             f"{', '.join(str(int(p)) for p in points)}), and at the best evaluation:", "",
             _markdown(pd.DataFrame({"at the end": [_ci(r) for _, r in table.iterrows()],
                                     "last three": [_ci(tail.loc[i]) for i in table.index],
                                     "best (episode)": [f"{_fmt(best.loc[i, 'mean'])} ({int(best.loc[i, 'episode'])})"
                                                        for i in table.index]}, index=labels), series), ""]
    below = [str(i) for i in table.index if round(tail.loc[i, "mean"], 3) < 0.8]
    if series == "robots":
        lines.append("Over the last three evaluations all groups are above the paper's 0.8." if not below else
                     f"Below the paper's 0.8 over the last three evaluations: {', '.join(below)} "
                     f"robot{'' if below == ['1'] else 's'}; "
                     "training is not monotone (see the figure), so the policies evaluated elsewhere are each "
                     "run's best on the validation seeds.")
    else:
        top = tail["mean"].reindex(table.index).round(3)
        best = list(top[top == top.max()].index)
        names = " and ".join(figures.label(b) for b in best)
        lines.append(f"Highest over the last three evaluations: {names}"
                     + (" as in the paper." if best == ["ddqn"] else
                        f"; the paper has the proposed Double-DQN highest alone, here it ends at "
                        f"{_fmt(tail.loc['ddqn', 'mean']) if 'ddqn' in tail.index else '-'}."))
    return agg, "\n".join(lines)


def fig9(raw: pd.DataFrame, folder: Path) -> tuple[pd.DataFrame, str]:
    """Average reward per robot step of the training episodes, in 10 windows of training."""
    total = int(raw["episode"].max())
    window = max(1, math.ceil(total / 10))
    raw = raw.assign(window_end=np.minimum(np.ceil(raw["episode"] / window) * window, total).astype(int))
    per_seed = raw.groupby(["algo", "window_end", "train_seed"], as_index=False)[
        ["reward_per_step", "success_rate"]].mean()
    agg = _agg(per_seed, ["algo", "window_end"], ["reward_per_step", "success_rate"])
    r = agg[agg["metric"] == "reward_per_step"]
    figures.lines_with_band(r, "window_end", "algo", "Fig. 9: average reward per robot step during training",
                            f"training episodes (mean over windows of {window})",
                            "reward per robot step (shaped reward)", folder / "fig9.png", colours=figures.COLOURS)
    final = r[r["window_end"] == total].set_index("algo")
    # convergence: the first window whose mean is within 10% of the run's final level
    conv = {}
    for algo, g in r.groupby("algo"):
        g = g.sort_values("window_end")
        end = g["mean"].iloc[-1]
        spread = max(g["mean"].max() - g["mean"].min(), 1e-9)
        conv[algo] = int(g.loc[(g["mean"] - end).abs() <= 0.1 * spread, "window_end"].iloc[0])
    t = pd.DataFrame({"reward per step, last window": [_ci(final.loc[a]) for a in final.index],
                      "episodes to within 10% of it": [conv[a] for a in final.index]},
                     index=[figures.label(a) for a in final.index])
    fastest = " and ".join(figures.label(a) for a in sorted(conv) if conv[a] == min(conv.values()))
    text = "\n".join([
        f"Reward per robot step in the last window of training (episodes {total - window + 1}-{total}):", "",
        _markdown(t, "learner"), "",
        f"Fastest to settle: {fastest}. The paper's 0.6 is on its own reward scale; ours is the "
        "shaped reward (progress in full-speed steps, +10 pick-up, +20 delivery, -20 failure, -0.1 per step), "
        "so only the ordering and the shape compare."])
    return agg, text


def fig10(raw: pd.DataFrame, folder: Path) -> tuple[pd.DataFrame, str]:
    """R^2 (eq. 19) of Q(s, a) against the discounted return collected, pooled per run."""
    per_seed = (raw.groupby(["algo", "robots", "train_seed"])
                .apply(lambda g: pd.Series({
                    "r_squared": r_squared_from_sums(g["points"], g["sum_y"], g["sum_y2"], g["sum_sq_error"]),
                    "bias": (g["sum_y_hat"].sum() - g["sum_y"].sum()) / max(g["points"].sum(), 1)}),
                       include_groups=False)
                .reset_index())
    agg = _agg(per_seed, ["algo", "robots"], ["r_squared", "bias"])
    r = agg[agg["metric"] == "r_squared"]
    figures.grouped_bars(r, "robots", "algo", "Fig. 10: R^2 of Q(s, a) against the discounted return collected",
                         "robots in the test episodes", "R^2 (eq. 19)", folder / "fig10.png",
                         reference={None: 0.9}, reference_label="paper: proposed > 0.9")
    d = r[r["algo"] == "ddqn"]
    text = "\n".join([
        "R^2 per learner (rows) and robot count (columns); the policies were trained with 8 robots:", "",
        _pivot(agg, "r_squared", "algo", "robots"), "",
        "Mean bias Q - Y (positive: overestimates):", "", _pivot(agg, "bias", "algo", "robots", 1), "",
        "Definition: one point per robot step of greedy test episodes, Y = the discounted return "
        "(gamma 0.99) the robot collected until its task ended, Y_hat = the learner's Q(s, a) "
        "(DDPG/TD3: the first critic); robots cut off by the time limit are left out (agents/value_fit.py).",
        "",
        (f"Double-DQN's R^2 is {_fmt(d['mean'].min())}"
         + (f" to {_fmt(d['mean'].max())}" if d["mean"].nunique() > 1 else "") + ", "
         + ("above the paper's 0.9." if d["mean"].min() > 0.9 else
            "below the paper's 0.9" + (": below 0, its Q values predict the return worse than the mean return "
                                       "would, " if d["mean"].max() < 0 else "; ")
            + f"they are off by {_fmt(_value(agg, 'bias', algo='ddqn', robots=int(d['robots'].max())), 1)} on "
              "average (the bias table). What moves it is the Huber loss's delta (the recipe's `huber_delta`): with "
              "rewards of +10, +20 and -20 a delta of 1 makes most TD errors a push of constant size, and Q lags the "
              "returns; what a larger delta leaves is mostly the near-robot penalties and collisions no observation "
              "foresees (README, \"Huber delta 10\")."))])
    return agg, text


def capacity(raw: pd.DataFrame, folder: Path, exp: str, title: str) -> tuple[pd.DataFrame, str]:
    """fig11 / fig12: success rate by fleet size, learner (spread over seeds) and tracking
    (spread over episodes)."""
    raw = _units(raw)
    metrics = ["success_rate", "collisions", "completion_time", "idle_time"]
    per_unit = raw.groupby(["controller", "robots", "unit"], as_index=False)[metrics].mean()
    agg = _agg(per_unit, ["controller", "robots"], metrics)
    s = agg[agg["metric"] == "success_rate"]
    figures.grouped_bars(s, "robots", "controller", title, "robots", "success rate (test episodes)",
                         folder / f"{exp}.png", reference=PAPER_CAPACITY, reference_label="paper (proposed)",
                         ylim=(0, 1.05))
    d = s[s["controller"] == "ddqn"].set_index("robots")["mean"]
    gaps = [f"{n}: {_fmt(d.get(n, float('nan')))} vs {PAPER_CAPACITY[n]:.2f}" for n in PAPER_CAPACITY]
    text = "\n".join([
        "Success rate by fleet size (the Double-DQN policies were trained with 8 robots; spread over "
        "training seeds for the learner, over episodes for the tracking controller):", "",
        _pivot(agg, "success_rate", "controller", "robots"), "",
        "Collisions per episode:", "", _pivot(agg, "collisions", "controller", "robots", 1), "",
        "Double-DQN against the paper (robots: ours vs paper): " + "; ".join(gaps) + "."
        + ("" if (d.reindex(list(PAPER_CAPACITY)).round(3) >= pd.Series(PAPER_CAPACITY)).all() else
           " Where ours is lower, the policy meets fleets far denser than the 8 robots it was trained with, "
           "and without SUMO's safety it collides more as the aisles fill.")])
    return agg, text


def table3(raw: pd.DataFrame, folder: Path) -> tuple[pd.DataFrame, str]:
    raw = _units(raw)
    metrics = ["fleet_completion_time", "accumulated_idle_time", "success_rate", "collisions"]
    bound_file = folder / "free_flow.csv"
    if bound_file.exists():   # per episode: fleet completion over its free-flow bound (the seed's)
        bound = pd.read_csv(bound_file).drop_duplicates("seed").set_index("seed")["free_flow_bound"]
        raw["free_flow_bound"] = raw["seed"].map(bound)
        raw["completion_over_bound"] = raw["fleet_completion_time"] / raw["free_flow_bound"]
        metrics += ["free_flow_bound", "completion_over_bound"]
    per_unit = raw.groupby(["controller", "unit"], as_index=False)[metrics].mean()
    agg = _agg(per_unit, ["controller"], metrics)
    agg.insert(1, "robots", int(raw["robots"].max()))
    write_csv_atomic(agg, folder / "table3.csv")
    c = agg[agg["metric"] == "fleet_completion_time"].assign(panel="fleet completion time (s)")
    i = agg[agg["metric"] == "accumulated_idle_time"].assign(panel="accumulated idle time (s)")
    both = pd.concat([c, i]).rename(columns={"panel": "quantity"})
    figures.grouped_bars(both, "quantity", "controller", "Table 3: 4 robots, one task each",
                         "", "seconds (test episodes)", folder / "table3.png")
    rows = {}
    for ctrl, g in agg.groupby("controller", sort=False):
        m = g.set_index("metric")
        rows[figures.label(ctrl)] = {"fleet completion (s)": _ci(m.loc["fleet_completion_time"], 1),
                                     "accumulated idle (s)": _ci(m.loc["accumulated_idle_time"], 1),
                                     "success rate": _ci(m.loc["success_rate"])}
        if "completion_over_bound" in m.index:
            rows[figures.label(ctrl)]["fleet completion / free-flow bound"] = _ci(m.loc["completion_over_bound"])
    t = pd.DataFrame(rows).T
    t.loc["paper: tracking"] = ["178", "98", "-"] + ["-"] * (t.shape[1] - 3)
    t.loc["paper: proposed"] = ["56", "12", "-"] + ["-"] * (t.shape[1] - 3)
    dq = _value(agg, "fleet_completion_time", controller="ddqn")
    tr = _value(agg, "fleet_completion_time", controller="tracking")
    di = _value(agg, "accumulated_idle_time", controller="ddqn")
    ti = _value(agg, "accumulated_idle_time", controller="tracking")
    text = "\n".join([
        "Fleet completion time (the last delivery, in episodes where all 4 delivered) and idle time summed "
        "over the 4 robots:", "", _markdown(t, "controller"), "",
        f"The paper's proposed fleet finishes in {56 / 178:.2f} of the tracking model's time and idles "
        f"{12 / 98:.2f} of it; ours: {_fmt(dq / tr)} and {_fmt(di / ti) if ti > 0 else '-'}. "
        "Our tracking controller drives its shortest route at full speed under SUMO's own car-following, "
        "so it wastes far less than the paper's (which is not specified further); the gap to beat is small."])
    if "completion_over_bound" in raw:
        ratio = raw.dropna(subset=["completion_over_bound"])
        spans = "; ".join(f"{figures.label(c)} {g['completion_over_bound'].min():.3f} to "
                          f"{g['completion_over_bound'].max():.3f}" for c, g in ratio.groupby("controller"))
        text += ("\n\nThe free-flow bound of an episode (`table3/free_flow.csv`, mean "
                 f"{raw['free_flow_bound'].mean():.1f} s) is the slowest robot's start -> K -> M at full speed plus "
                 "both dwells: no fleet can finish sooner. Fleet completion over it, in the episodes where all 4 "
                 f"delivered, ranges {spans} (the table gives the mean and 95% interval over training seeds, "
                 "and over episodes for tracking). The target is at most 1.05 x.")
    return agg, text


def fig13_14(folder: Path) -> tuple[pd.DataFrame, str]:
    floor = pd.read_csv(folder / "map.csv")
    paths = pd.read_csv(folder / "paths.csv")
    episodes = pd.read_csv(folder / "episodes.csv")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 7))
    figures.draw_map(ax, floor)
    starts = paths[(paths["phase"] == "start") & (paths["controller"] == paths["controller"].iloc[0])]
    for r in starts.itertuples():
        ax.scatter([r.x], [r.y], s=80, color="tab:blue", edgecolor="k", zorder=5)
        ax.annotate(r.robot, (r.x, r.y), xytext=(-12, 6), textcoords="offset points", fontsize=10, weight="bold")
    ax.set_title("Fig. 13: the floor, pick-up K, drop-off M, obstacles Z, robots A-D")
    fig.tight_layout()
    figures.save(fig, folder / "fig13.png")
    controllers = list(dict.fromkeys(paths["controller"]))
    fig, axes = plt.subplots(1, len(controllers), figsize=(7 * len(controllers), 7))
    for ax, ctrl in zip(np.atleast_1d(axes), controllers):
        figures.draw_map(ax, floor)
        figures.draw_paths(ax, paths[paths["controller"] == ctrl], ["A", "D"])
        ax.set_title(f"{figures.label(ctrl)}: paths of A and D")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), fontsize=8, ncol=4)
    fig.suptitle("Fig. 14: driven paths of robots A and D (same episode, seed 0)", y=1.03)
    fig.tight_layout()
    figures.save(fig, folder / "fig14.png")
    moving = paths[paths["phase"] != "start"].sort_values(["controller", "robot", "t"])
    steps = moving.groupby(["controller", "robot"])[["x", "y"]].diff()
    moving = moving.assign(step=np.hypot(steps["x"], steps["y"]).fillna(0.0))
    length = moving.groupby(["controller", "robot"], as_index=False)["step"].sum().rename(
        columns={"step": "path_length_m"})
    agg = length.merge(episodes[["controller", "robot", "outcome", "completion_time", "idle_time"]],
                       on=["controller", "robot"], how="left")
    ad = agg[agg["robot"].isin(["A", "D"])].copy()
    ad["controller"] = ad["controller"].map(figures.label)
    t = ad.set_index(["controller", "robot"])[["outcome", "path_length_m", "completion_time", "idle_time"]]
    t.index = [f"{c}, {r}" for c, r in t.index]
    t = t.map(lambda v: _fmt(v, 1) if isinstance(v, float) else v)
    text = "\n".join(["Robots A and D in the demo episode (seed 0), both controllers:", "",
                      _markdown(t, "controller, robot"), "",
                      "The paper draws the optimal paths; ours are the paths the controllers actually drove."])
    return agg, text


ONE_TASK = ["success_rate", "collisions", "stranded", "idle_time", "fleet_completion_time"]
LIFELONG = ["throughput_per_h", "task_time", "queue_time", "idle_time", "collisions", "stranded"]


SHIFTS = (("lifelong", "demand-limited lifelong"), ("saturated", "saturated lifelong"))


def compare(raw: pd.DataFrame, folder: Path) -> tuple[pd.DataFrame, str]:
    """Issue 7 and 16: tracking, the reservation planner and Double-DQN by fleet size, one
    task per robot, a demand-limited shift and a saturated one (an order always waiting: the
    floor's capacity); spread over episodes (none of them is retrained here)."""
    layout = str(raw["layout"].iloc[0]) if "layout" in raw and len(raw) else "paper"
    one = raw[raw["mode"] == "one-task"]
    aggs = []
    if len(one):
        a = _agg(one, ["controller", "robots"], ONE_TASK)
        a.insert(0, "mode", "one-task")
        aggs.append(a)
    for mode, _ in SHIFTS:
        part = raw[raw["mode"] == mode]
        if len(part):
            a = _agg(part, ["controller", "robots"], LIFELONG)
            a.insert(0, "mode", mode)
            aggs.append(a)
    agg = _long(aggs)
    pick = lambda mode, metric: agg[(agg["mode"] == mode) & (agg["metric"] == metric)]
    shown = [(pick("one-task", "success_rate"), "one task per robot: success rate", "success rate"),
             (pick("saturated", "throughput_per_h"), "saturated: deliveries per hour (capacity)", "throughput (1/h)"),
             (pick("lifelong", "throughput_per_h"), "demand-limited: deliveries per hour", "throughput (1/h)"),
             (pick("one-task", "idle_time"), "one task per robot: idle time", "idle time per robot (s)")]
    figures.panels([p for p in shown if len(p[0])], "robots", "controller",
                   f"{_names(raw['controller'])} on {layout}", folder / "compare.png")
    counts = "; ".join(_counts(raw[raw["mode"] == m], label) for m, label in (("one-task", "one-task"),) + SHIFTS)
    lines = [f"Each cell is the mean [95% interval] over the episodes of a setting ({counts}).", ""]
    rows = [("One task per robot: success rate", "one-task", "success_rate", 2),
            ("One task per robot: collisions per episode", "one-task", "collisions", 1),
            ("One task per robot: robots the watchdog flagged (standing 60 s or more)", "one-task", "stranded", 1),
            ("One task per robot: idle time per robot (s)", "one-task", "idle_time", 1),
            ("One task per robot: fleet completion time (s, episodes where all delivered)", "one-task",
             "fleet_completion_time", 0)]
    for mode, label in (("saturated", "Saturated (an order always waits)"),
                        ("lifelong", "Demand-limited (6 orders per robot an hour)")):
        rows += [(f"{label}: throughput (deliveries per hour)", mode, "throughput_per_h", 1),
                 (f"{label}: queue time (s an order waits for a robot)", mode, "queue_time", 0),
                 (f"{label}: task time (s, assignment to delivery)", mode, "task_time", 0),
                 (f"{label}: collisions per shift", mode, "collisions", 1),
                 (f"{label}: stranded robots per shift", mode, "stranded", 1),
                 (f"{label}: idle time per robot (s)", mode, "idle_time", 1)]
    for title, mode, metric, digits in rows:
        if mode == "saturated" and metric == "queue_time":
            continue  # an order is handed out the moment it arrives: always 0
        part = agg[(agg["mode"] == mode)]
        if len(part[part["metric"] == metric]):
            lines += [f"{title}:", "", _pivot(part, metric, "controller", "robots", digits), ""]
    lines.append(_compare_sentence(agg))
    return agg, "\n".join(lines)


def _names(controllers: pd.Series) -> str:
    """'a, b and c': the controllers of a comparison, in the legend's order (figures.NAMES)."""
    known = list(figures.NAMES)
    present = sorted(set(map(str, controllers)), key=lambda c: (known.index(c) if c in known else len(known), c))
    names = [figures.label(c) for c in present]
    return ", ".join(names[:-1]) + " and " + names[-1] if len(names) > 1 else "".join(names)


def _counts(part: pd.DataFrame, mode: str) -> str:
    if not len(part):
        return f"{mode}: not run"
    n = part.groupby(["controller", "robots"])["seed"].nunique().min()
    shift = f" of {part['shift_s'].iloc[0]:.0f} s" if "shift_s" in part and part["shift_s"].notna().any() else ""
    return f"{mode}: {n} episode{'s' if n != 1 else ''}{shift} per setting"


def _compare_sentence(agg: pd.DataFrame) -> str:
    """Which controller came out ahead, where, read off the table."""
    out = []
    for mode, metric, what in (("one-task", "success_rate", "success rate"),
                               ("saturated", "throughput_per_h", "throughput"),
                               ("lifelong", "throughput_per_h", "throughput")):
        part = agg[(agg["mode"] == mode) & (agg["metric"] == metric)]
        for robots, g in part.groupby("robots"):
            top = g["mean"].max()
            best = " and ".join(figures.label(c) for c in g.loc[(g["mean"] - top).abs() < 1e-9, "controller"])
            out.append(f"{robots} robots {mode}: highest {what} {best} ({_fmt(top)})")
    return ("Highest mean by setting: " + "; ".join(out) + ".") if out else ""


EXPERIMENTS = [
    ("fig7", "Fig. 7: success rate against training, 1-8 robots"),
    ("fig8", "Fig. 8: success rate at 8 robots, four learners"),
    ("fig9", "Fig. 9: average reward during training"),
    ("fig10", "Fig. 10: R^2 of the value fit"),
    ("fig11", "Fig. 11: capacity, 20-160 robots"),
    ("fig12", "Fig. 12: generalisation, obstacles placed at random"),
    ("fig13_14", "Fig. 13-14: the map and the paths of A and D"),
    ("table3", "Table 3: completion and idle time, 4 robots"),
    ("compare", "Comparison: tracking, reservation planner and Double-DQN, one-task and lifelong"),
]


def build_one(exp: str, folder: Path) -> str:
    if exp == "fig13_14":
        agg, text = fig13_14(folder)
    else:
        raw = pd.read_csv(folder / "episodes.csv")
        if exp == "fig7":
            agg, text = training_curve(raw, "robots", folder, "Fig. 7: Double-DQN success rate against training",
                                       exp)
        elif exp == "fig8":
            agg, text = training_curve(raw, "algo", folder, "Fig. 8: success rate at 8 robots against training",
                                       exp)
        elif exp == "fig9":
            agg, text = fig9(raw, folder)
        elif exp == "fig10":
            agg, text = fig10(raw, folder)
        elif exp in ("fig11", "fig12"):
            agg, text = capacity(raw, folder, exp, "Fig. 11: success rate by fleet size, fixed obstacles"
                                 if exp == "fig11" else "Fig. 12: success rate by fleet size, obstacles at random")
        elif exp == "compare" or exp.startswith("compare-"):
            agg, text = compare(raw, folder)
        else:
            agg, text = table3(raw, folder)
    write_csv_atomic(agg, folder / "aggregated.csv")
    return text


def describe(reports: Path) -> str:
    """What the runs were, read off the CSVs: seeds, episodes, evaluation sizes."""
    parts = []
    f8 = reports / "fig8" / "episodes.csv"
    if f8.exists():
        d = pd.read_csv(f8)
        parts.append(f"{d['train_seed'].nunique()} training seeds per learner, {int(d['episode'].max())} "
                     f"training episodes per run, {d.groupby(['algo', 'train_seed', 'episode'])['seed'].nunique().max()} "
                     f"validation episodes at each of {d['episode'].nunique()} points")
    f11 = reports / "fig11" / "episodes.csv"
    if f11.exists():
        d = pd.read_csv(f11)
        n = d[d["controller"] == "ddqn"].groupby(["train_seed", "robots"])["seed"].nunique().max()
        parts.append(f"{n} test episode{'s' if n != 1 else ''} per seed and fleet size in fig11/fig12")
    return "; ".join(parts)


def build(reports) -> list[str]:
    """Rebuild every experiment found under `reports`, then reports/summary.md."""
    reports = Path(reports)
    sections, built = [], []
    # comparisons on other floors than paper (make compare LAYOUT=...), each in compare-<layout>/
    others = [(f.name, f"Comparison on {f.name.removeprefix('compare-')}: "
                       + _names(pd.read_csv(f / "episodes.csv", usecols=["controller"])["controller"]))
              for f in sorted(reports.glob("compare-*")) if (f / "episodes.csv").exists()]
    for exp, title in EXPERIMENTS + others:
        folder = reports / exp
        needed = folder / ("paths.csv" if exp == "fig13_14" else "episodes.csv")
        if not needed.exists():
            maker = "make compare" if exp == "compare" else "make experiments"
            sections.append(f"## {title}\n\nNot run yet: `{maker}` writes {needed}.\n")
            continue
        if exp == "compare":   # named by the controllers it holds
            title = f"Comparison: {_names(pd.read_csv(needed, usecols=['controller'])['controller'])}, one-task and lifelong"
        text = build_one(exp, folder)
        pngs = sorted(p.name for p in folder.glob("*.png"))
        images = "\n".join(f"![{exp}]({exp}/{p})" for p in pngs)
        sections.append(f"## {title}\n\n{images}\n\n**Paper:** {PAPER[exp.split('-')[0]]}.\n\n{text}\n\n"
                        f"Data: [`{exp}/episodes.csv`]({exp}/episodes.csv) (raw), "
                        f"[`{exp}/aggregated.csv`]({exp}/aggregated.csv) (mean, 95% CI).\n")
        built.append(exp)
    if not built:
        return built
    header = ("# Experiments: our results beside the paper's\n\n"
              "Produced by `make experiments` (training and evaluation) and `make report` (this file, the "
              "aggregated CSVs and the figures, rebuilt from the raw CSVs alone). Every number below is computed "
              "from the CSVs in this folder; none is typed by hand. Intervals are 95% Student-t confidence "
              "intervals of the mean over training seeds (for the untrained tracking controller: over "
              "episodes).\n\n"
              + (f"Size of these runs: {describe(reports)}.\n\n" if describe(reports) else ""))
    _write_text(reports / "summary.md", header + "\n".join(sections))
    return built


def _write_text(path: Path, text: str):
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    with os.fdopen(fd, "w") as f:
        f.write(text)
    replace_atomic(tmp, path)


def main(argv=None) -> int:
    p = ArgumentParser(prog="python -m analysis.report", description=__doc__.split("\n")[0])
    p.add_argument("--reports", default="reports", help="folder holding the experiments' CSVs")
    args = p.parse_args(argv)
    reports = Path(args.reports)
    if not reports.is_dir():
        print(f"error: {reports} does not exist; run `make experiments` (or QUICK=1) first", file=sys.stderr)
        return 2
    try:
        built = build(reports)
    except (KeyError, ValueError, pd.errors.ParserError) as exc:
        print(f"error: a CSV under {reports} is not what agents.experiments writes ({exc}); "
              "rerun `make experiments` to rewrite it", file=sys.stderr)
        return 2
    if not built:
        print(f"error: no experiment CSVs under {reports}; run `make experiments` (or QUICK=1) first",
              file=sys.stderr)
        return 2
    print(f"rebuilt {', '.join(built)} and {reports / 'summary.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
