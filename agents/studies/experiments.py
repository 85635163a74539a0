"""The paper's experiments (section 4.2), run end to end (`python -m agents.experiments`).

Trains every learner the figures need (three training seeds each), evaluates the trained
policies, and gathers one raw per-episode CSV per experiment under reports/<experiment>/
(reports/quick/<experiment>/ with --quick); `analysis.report` then aggregates and draws
them. Every step writes its result atomically and is skipped when the result is already
on disk, so a killed run continues where it stopped when started again.

Experiments and what they run:
  fig7     Double-DQN trained with 1, 2, 4, 8 robots; greedy validation success every
           tenth of training (the runs' eval_episodes.csv)
  fig8     the same at 8 robots for Double-DQN, DQN, DDPG and TD3
  fig9     reward per robot step of every training episode, the four learners
  fig10    R^2 (eq. 19) of each learner's Q(s, a) against the discounted return collected
           from s, on greedy test episodes with 1, 2, 4 and 8 robots
  fig11    capacity: the 8-robot Double-DQN policies with 20, 40, 80, 160 robots (tracking
           controller beside them)
  fig12    generalisation: the same, with the obstacles placed at random per episode
  fig13_14 the map with K, M, Z and robots A-D, and their paths (Double-DQN and tracking)
  table3   4 robots, one task each: fleet completion and accumulated idle time, tracking
           against each learner; and (job "table3-bound") each of its test episodes'
           free-flow bound, the slowest robot's start -> K -> M at full speed plus both dwells
The policies evaluated are each run's best_policy.pt (selected on validation seeds; the
test seeds from 2,000,000,000 up never overlap them).
"""
from __future__ import annotations

import shutil
import time
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from agents.studies.jobs import EPISODE_VERSION, Job, run_all
from agents.training.seeds import TEST_SEED_BASE
from analysis.episodes import per_episode, write_csv_atomic

RECIPE = Path(__file__).parent.parent / "configs" / "experiments.yaml"
LEARNERS = ("ddqn", "dqn", "ddpg", "td3")
FIG7_ROBOTS = (1, 2, 4, 8)
CAPACITY_ROBOTS = (20, 40, 80, 160)
# test seeds, never used in training or validation; each experiment its own range
FIT_SEED_BASE = TEST_SEED_BASE
CAPACITY_SEED_BASE = TEST_SEED_BASE + 100_000
TABLE3_SEED_BASE = TEST_SEED_BASE + 200_000
# what --only can pick: the experiments made of evaluations (fig7-9 are the training runs themselves)
EVALUATED = ("fig10", "fig11", "fig12", "fig13_14", "table3", "table3-bound")
CONTROLLERS = LEARNERS + ("tracking",)   # what --controllers can pick


@dataclass(frozen=True)
class Size:
    """How big every experiment is: `full` fits in about 2 hours on 2 cores."""
    episodes: int            # training episodes per run
    eval_every: int          # validation points: episodes / eval_every
    eval_episodes: int       # validation episodes per point
    fit_episodes: int        # fig10 test episodes per run and robot count
    capacity_episodes: int   # fig11/12 test episodes per run and robot count
    table3_episodes: int     # table3 test episodes per run
    seeds: tuple = (0, 1, 2)


SIZES = {
    "full": Size(episodes=80, eval_every=8, eval_episodes=5, fit_episodes=5, capacity_episodes=4,
                 table3_episodes=20),
    "quick": Size(episodes=4, eval_every=2, eval_episodes=2, fit_episodes=1, capacity_episodes=1,
                  table3_episodes=2),
}


# ---------------------------------------------------------------------------- jobs
def run_folder(root: Path, algo: str, robots: int, seed: int) -> Path:
    return root / f"train-e{EPISODE_VERSION}" / f"{algo}-{robots}r-s{seed}"


def eval_folder(root: Path) -> Path:
    """Where the evaluations' per-episode CSVs are kept (by EPISODE_VERSION, as the trainings)."""
    return root / f"eval-e{EPISODE_VERSION}"


def plan(size: Size, root: Path, recipe: Path = RECIPE) -> tuple[list[Job], list[Job]]:
    """(training jobs, evaluation jobs) of every experiment, every run trained with `recipe`."""
    trains = {}
    for seed in size.seeds:
        for robots in FIG7_ROBOTS:
            trains[("ddqn", robots, seed)] = robots
        for algo in LEARNERS:
            trains[(algo, 8, seed)] = 8
    train_jobs = []
    for (algo, robots, seed), cost in trains.items():
        folder = run_folder(root, algo, robots, seed)
        train_jobs.append(Job(f"train {algo} {robots}r s{seed}", "agents.studies.experiments:train_job", str(folder / "done"),
                              (("algo", algo), ("robots", robots), ("seed", seed), ("folder", str(folder)),
                               ("size", size), ("recipe", str(recipe))), cost=2 + cost))
    evals = []
    ev = eval_folder(root)
    for seed in size.seeds:
        for algo in LEARNERS:
            policy = str(run_folder(root, algo, 8, seed) / "best_policy.pt")
            for robots in FIG7_ROBOTS:
                evals.append(Job(f"fig10 {algo} s{seed} {robots}r", "agents.studies.experiments:value_fit_job",
                                 str(ev / "fig10" / f"{algo}-s{seed}-{robots}r.csv"),
                                 (("policy", policy), ("robots", robots), ("episodes", size.fit_episodes),
                                  ("labels", (("algo", algo), ("train_seed", seed)))), cost=robots / 8))
            evals.append(Job(f"table3 {algo} s{seed}", "agents.studies.experiments:episodes_job", str(ev / "table3" / f"{algo}-s{seed}.csv"),
                             (("policy", policy), ("robots", 4), ("obstacles", "fixed"),
                              ("episodes", size.table3_episodes), ("seed_base", TABLE3_SEED_BASE),
                              ("labels", (("controller", algo), ("train_seed", seed)))), cost=0.5))
        policy = str(run_folder(root, "ddqn", 8, seed) / "best_policy.pt")
        for exp, obstacles in (("fig11", "fixed"), ("fig12", "random")):
            for robots in CAPACITY_ROBOTS:
                evals.append(Job(f"{exp} ddqn s{seed} {robots}r", "agents.studies.experiments:episodes_job",
                                 str(ev / exp / f"ddqn-s{seed}-{robots}r.csv"),
                                 (("policy", policy), ("robots", robots), ("obstacles", obstacles),
                                  ("episodes", size.capacity_episodes), ("seed_base", CAPACITY_SEED_BASE),
                                  ("labels", (("controller", "ddqn"), ("train_seed", seed)))), cost=robots / 40))
    policy0 = str(run_folder(root, "ddqn", 8, size.seeds[0]) / "best_policy.pt")
    # the tracking controller learns nothing: one set of episodes per setting, as many as
    # all the learner's seeds together, so both rows rest on the same number of episodes;
    # it runs on the recipe's floor and needs no training
    n = len(size.seeds)
    for exp, obstacles in (("fig11", "fixed"), ("fig12", "random")):
        for robots in CAPACITY_ROBOTS:
            evals.append(Job(f"{exp} tracking {robots}r", "agents.studies.experiments:tracking_job", str(ev / exp / f"tracking-{robots}r.csv"),
                             (("recipe", str(recipe)), ("robots", robots), ("obstacles", obstacles),
                              ("episodes", size.capacity_episodes * n), ("seed_base", CAPACITY_SEED_BASE),
                              ("labels", (("controller", "tracking"),))),
                             cost=robots / 40))
    evals.append(Job("table3 tracking", "agents.studies.experiments:tracking_job", str(ev / "table3" / "tracking.csv"),
                     (("recipe", str(recipe)), ("robots", 4), ("obstacles", "fixed"),
                      ("episodes", size.table3_episodes * n), ("seed_base", TABLE3_SEED_BASE),
                      ("labels", (("controller", "tracking"),))), cost=0.5))
    evals.append(Job("table3-bound free-flow", "agents.studies.experiments:free_flow_job",
                     str(ev / "table3-bound" / "free_flow.csv"),
                     (("robots", 4), ("obstacles", "fixed"), ("episodes", size.table3_episodes * n),
                      ("seed_base", TABLE3_SEED_BASE), ("recipe", str(recipe))), cost=0.1))
    # fig13_14: each controller's paths a job of its own, so tracking's can be drawn again alone
    evals.append(Job("fig13_14 ddqn paths", "agents.studies.experiments:paths_job", str(ev / "fig13_14" / "paths-ddqn.csv"),
                     (("policy", policy0), ("out", str(ev / "fig13_14")), ("labels", (("controller", "ddqn"),))),
                     cost=0.2))
    evals.append(Job("fig13_14 tracking paths", "agents.studies.experiments:tracking_paths_job",
                     str(ev / "fig13_14" / "paths-tracking.csv"),
                     (("recipe", str(recipe)), ("out", str(ev / "fig13_14")), ("labels", (("controller", "tracking"),))),
                     cost=0.2))
    return train_jobs, evals


# ---------------------------------------------------------------------------- job bodies
def train_job(algo: str, robots: int, seed: int, folder: str, size: Size, output: str, recipe: str = str(RECIPE)) -> None:
    """Train one run with `recipe`, or continue it from its checkpoint; `output` (its `done` file) marks it complete."""
    from agents.training.config import make_config, read_config_file
    from agents.training.trainer import train
    folder = Path(folder)
    given = {"algo": algo, "robots": robots, "seed": seed, "episodes": size.episodes,
             "eval_every": size.eval_every, "eval_episodes": size.eval_episodes, "checkpoint_every": size.eval_every}
    resume = (folder / "checkpoint.pt").is_file()
    if not resume and folder.exists():
        shutil.rmtree(folder)  # stopped before its first checkpoint: nothing to continue from
    code = train(make_config(read_config_file(recipe), given), folder, resume=resume, given=frozenset(given),
                 quiet=True)
    if code != 0:
        raise RuntimeError(f"training {folder} exited with {code}")
    Path(output).write_text("trained\n")


def _policy(policy: str, robots: int, obstacles: str | None = None):
    import torch

    from agents.training.evaluation import load_policy
    torch.set_num_threads(1)
    return load_policy(policy, robots=robots, obstacles=obstacles)


def episodes_job(policy: str, robots: int, obstacles: str, episodes: int, seed_base: int, labels: tuple,
                 output: str) -> None:
    """Greedy test episodes of a trained policy: one row per episode."""
    from agents.training.evaluation import evaluate
    learner, cfg, payload = _policy(policy, robots, obstacles)
    records = evaluate(learner, cfg, list(range(seed_base, seed_base + episodes)), payload["obs_size"])
    _write_episodes(records, cfg, labels, output)


def tracking_job(recipe: str, robots: int, obstacles: str, episodes: int, seed_base: int, labels: tuple,
                 output: str) -> None:
    """Test episodes of the tracking controller under the shield, on the floor and with the
    rewards of `recipe` (those the learners beside it train with): one row per episode."""
    from agents.training.config import make_config, read_config_file
    from agents.training.evaluation import evaluate_rule
    cfg = make_config(read_config_file(recipe), {"robots": robots, "obstacles": obstacles})
    _write_episodes(evaluate_rule("tracking", cfg, list(range(seed_base, seed_base + episodes))), cfg, labels, output)


def _write_episodes(records: pd.DataFrame, cfg, labels: tuple, output: str) -> None:
    table = per_episode(records, ["seed"])
    table.insert(1, "obstacles", cfg.obstacles)
    for k, (key, value) in enumerate(labels):
        table.insert(k, key, value)
    write_csv_atomic(table, Path(output))


def free_flow_job(robots: int, obstacles: str, episodes: int, seed_base: int, output: str,
                  recipe: str = str(RECIPE)) -> None:
    """Table 3's bound, per test episode: no fleet can finish before its slowest robot could
    alone (its start -> K -> M at full speed plus both dwells, as the environment reckons the
    deadlines from). It depends on the seed only, not on the controller, so it is read at
    reset in the recipe's environment, which every table3 episode shares."""
    from agents.training.config import make_config, make_env, read_config_file
    env = make_env(make_config(read_config_file(recipe), {"robots": robots, "obstacles": obstacles}))
    try:
        rows = []
        for seed in range(seed_base, seed_base + episodes):
            env.reset(seed=seed)
            rows.append({"seed": seed, "robots": robots, "free_flow_bound": float(env.free_times().max())})
    finally:
        env.close()
    write_csv_atomic(pd.DataFrame(rows), Path(output))


def value_fit_job(policy: str, robots: int, episodes: int, labels: tuple, output: str) -> None:
    """Fig. 10's data: per test episode, the sums from which R^2 of Q(s, a) against the
    discounted return collected from s is pooled (see agents.studies.value_fit)."""
    from agents.studies.value_fit import fit_statistics
    from agents.training.config import make_env
    learner, cfg, _ = _policy(policy, robots)
    env = make_env(cfg)
    try:
        seeds = range(FIT_SEED_BASE, FIT_SEED_BASE + episodes)
        table = pd.DataFrame([{"robots": robots, "seed": s, **fit_statistics(env, learner, s, cfg.gamma)}
                              for s in seeds])
    finally:
        env.close()
    for k, (key, value) in enumerate(labels):
        table.insert(k, key, value)
    write_csv_atomic(table, Path(output))


PATHS_ROBOTS, PATHS_SEED = 4, 0   # fig13_14: robots A-D, seed 0 of the demo


def paths_job(policy: str, out: str, labels: tuple, output: str) -> None:
    """Fig. 13-14's Double-DQN half: the floor (aisles, K, M, Z) and the paths of robots A-D,
    seed 0 of the demo, driven by the policy."""
    from agents.controllers.policy import PolicyController
    learner, cfg, _ = _policy(policy, PATHS_ROBOTS)
    _write_paths(PolicyController(learner, cfg.algo, cfg.safety), cfg, {}, Path(out), dict(labels)["controller"],
                 Path(output))


def tracking_paths_job(recipe: str, out: str, labels: tuple, output: str) -> None:
    """Fig. 13-14's tracking half: the same floor, robots and seed, driven by the tracking
    controller under the shield, on the floor of `recipe` (the one the learners train on);
    needs no trained policy."""
    from agents.controllers.rules import TrackingController
    from agents.training.config import make_config, read_config_file
    from agents.training.evaluation import RULE_ENV_OPTIONS
    cfg = make_config(read_config_file(recipe), {"robots": PATHS_ROBOTS})
    _write_paths(TrackingController(), cfg, RULE_ENV_OPTIONS, Path(out), dict(labels)["controller"], Path(output))


def _write_paths(controller, cfg, env_options: dict, out: Path, name: str, output: Path) -> None:
    """One controller's episode with paths: its paths (`output`), its robot records
    (episodes-<name>.csv) and the floor (map.csv) in `out`."""
    from agents.training.evaluation import episode_with_paths
    rec, paths, starts, floor, obstacles = episode_with_paths(controller, cfg, cfg.layout, PATHS_ROBOTS, PATHS_SEED,
                                                              **env_options)
    rows = []
    for robot, path in paths.items():
        sx, sy = starts[robot]
        rows.append({"controller": rec["controller"].iloc[0], "robot": robot, "t": 0.0, "x": sx, "y": sy,
                     "phase": "start"})
        rows += [{"controller": rec["controller"].iloc[0], "robot": robot, "t": t, "x": x, "y": y, "phase": ph}
                 for t, x, y, ph in path]
    write_csv_atomic(floor_table(floor, obstacles), out / "map.csv")
    write_csv_atomic(rec, out / f"episodes-{name}.csv")
    write_csv_atomic(pd.DataFrame(rows), output)


def floor_table(floor, obstacles) -> pd.DataFrame:
    """The floor as rows a figure can be drawn from without SUMO: aisle segments, stations
    and obstacles with their coordinates in metres."""
    lay = floor.layout
    rows = [{"kind": "aisle", "name": "", "x0": a[0] * lay.spacing, "y0": a[1] * lay.spacing,
             "x1": b[0] * lay.spacing, "y1": b[1] * lay.spacing} for a, b in lay.aisles()]
    for name, s in floor.stations.items():
        rows.append({"kind": s.kind, "name": name, "x0": float(s.xy[0]), "y0": float(s.xy[1]),
                     "x1": float(s.xy[0]), "y1": float(s.xy[1])})
    for name, (a, b) in obstacles.items():
        x, y = (a[0] + b[0]) / 2 * lay.spacing, (a[1] + b[1]) / 2 * lay.spacing
        rows.append({"kind": "obstacle", "name": name, "x0": x, "y0": y, "x1": x, "y1": y})
    return pd.DataFrame(rows)


# ---------------------------------------------------------------------------- gathering
def _concat(files) -> pd.DataFrame:
    frames = [pd.read_csv(f) for f in sorted(files)]
    frames = [f for f in frames if len(f)]
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


def gather(size: Size, root: Path, reports: Path, controllers=None) -> list[str]:
    """Copy what the figures need from the runs into reports/<experiment>/episodes.csv
    (and the map and paths of fig13_14); returns the experiments gathered. With
    `controllers`, only their rows of fig10-12, fig13_14 and table3 are replaced: the other
    controllers' rows already in reports stay as they are (a rerun of tracking alone after
    a change to the shield keeps the learners' rows without training them again)."""
    def runs(algos, robots_list):
        for seed in size.seeds:
            for algo in algos:
                for robots in robots_list:
                    folder = run_folder(root, algo, robots, seed)
                    if (folder / "done").exists():
                        yield algo, robots, seed, folder

    def labelled(name, algos, robots_list):
        frames = []
        for algo, robots, seed, folder in runs(algos, robots_list):
            f = pd.read_csv(folder / name)
            f.insert(0, "algo", algo)
            f.insert(1, "train_seed", seed)
            if "robots" not in f:
                f.insert(2, "robots", robots)
            frames.append(f)
        return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()

    tables = {
        "fig7": labelled("eval_episodes.csv", ["ddqn"], FIG7_ROBOTS),
        "fig8": labelled("eval_episodes.csv", LEARNERS, [8]),
        "fig9": labelled("metrics.csv", LEARNERS, [8]),
    }
    for exp in ("fig10", "fig11", "fig12", "table3"):
        tables[exp] = _concat((eval_folder(root) / exp).glob("*.csv"))
        if controllers and len(tables[exp]):
            tables[exp] = _replace_rows(tables[exp], reports / exp / "episodes.csv", controllers)
    if controllers:   # the learners' training curves are not these controllers' rows
        tables = {exp: t for exp, t in tables.items() if exp not in ("fig7", "fig8", "fig9")}
    gathered = []
    for exp, table in tables.items():
        if len(table):
            write_csv_atomic(table, reports / exp / "episodes.csv")
            gathered.append(exp)
    bound = eval_folder(root) / "table3-bound" / "free_flow.csv"
    if bound.exists():
        write_csv_atomic(pd.read_csv(bound), reports / "table3" / "free_flow.csv")
        gathered.append("table3-bound")
    src, dst = eval_folder(root) / "fig13_14", reports / "fig13_14"
    paths = _concat(src.glob("paths-*.csv"))
    if len(paths):
        records = _concat(src.glob("episodes-*.csv"))
        if controllers:
            paths = _replace_rows(paths, dst / "paths.csv", controllers)
            records = _replace_rows(records, dst / "episodes.csv", controllers)
        write_csv_atomic(paths, dst / "paths.csv")
        write_csv_atomic(records, dst / "episodes.csv")
        write_csv_atomic(pd.read_csv(src / "map.csv"), dst / "map.csv")
        gathered.append("fig13_14")
    return gathered


def _replace_rows(table: pd.DataFrame, report: Path, controllers) -> pd.DataFrame:
    """`table`'s rows of `controllers`, after the rows of the others in the `report` on disk."""
    who = "algo" if "algo" in table else "controller"
    table = table[table[who].isin(controllers)]
    if not report.exists():
        return table
    kept = pd.read_csv(report)
    return pd.concat([kept[~kept[who].isin(controllers)], table], ignore_index=True)


def job_controller(job: Job) -> str | None:
    """The controller (or learner) an evaluation job runs, None for one of no controller's."""
    labels = dict(dict(job.args).get("labels", ()))
    return labels.get("controller", labels.get("algo"))


def run(size: Size, root: Path, reports: Path, parallel: int, only=None, recipe: Path = RECIPE,
        controllers=None) -> list[str]:
    """Train (with `recipe`), evaluate, gather and draw every experiment (or those of `only`, by
    the first word of their jobs' names, and of `controllers`, with the training they need);
    the names of the jobs that failed."""
    train_jobs, eval_jobs = plan(size, root, recipe)
    if only:
        eval_jobs = [j for j in eval_jobs if j.name.split()[0] in only]
    if controllers:
        eval_jobs = [j for j in eval_jobs if job_controller(j) in controllers]
    if only or controllers:
        needed = {str(Path(v).parent) for j in eval_jobs for k, v in j.args if k == "policy"}
        train_jobs = [j for j in train_jobs if dict(j.args)["folder"] in needed]
    started = time.perf_counter()
    print(f"{'quick' if size is SIZES['quick'] else 'full'} experiments: {len(train_jobs)} training runs of "
          f"{size.episodes} episodes and {len(eval_jobs)} evaluation jobs, {parallel} at a time; runs in {root}, "
          f"logs in {root / 'logs'}", flush=True)
    failed = run_all(train_jobs, parallel, root / "logs", "train")
    failed += run_all([j for j in eval_jobs if all(Path(v).exists() for k, v in j.args if k == "policy")],
                      parallel, root / "logs", "evaluate")
    gathered = gather(size, root, reports, controllers)
    print(f"gathered {', '.join(gathered) or 'nothing'} into {reports}/ in {time.perf_counter() - started:.0f} s")
    from analysis.report import build
    built = build(reports)
    print(f"rebuilt {', '.join(built)} and {reports / 'summary.md'}" if built else
          f"no report built: {reports} holds no experiment's episodes.csv yet (table3-bound alone makes none: "
          "Table 3's bound is shown beside table3/episodes.csv, which `make experiments` writes)")
    return failed
