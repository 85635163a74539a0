"""The performance figures of `make bench [QUICK=1]` (`python -m agents.bench`), in one
run so their ratios hold on a noisy machine.

1. environment overhead: env.step against a bare libsumo loop over the same robots
   (agents.studies.env_bench), at 4, 20, 160 robots on `paper` and 1000 on `large`;
2. scaling: env step time from 20 to 1000 robots on `large`, with the fitted exponent;
3. learner: Double-DQN updates per second at batch 120, every stage of an update and
   torch's own floor (agents.studies.learner_bench); prioritized replay add and sample
   rates with 10^5 and 10^6 transitions stored;
4. collection: transitions per second with --workers 0, 1 and 2, collecting only
   (updates_per_step 0) and training as usual with 8 robots, and training with 160;
5. time to learn: wall time until the 8-robot `paper` policy first reaches greedy success
   0.8 on the validation seeds (skipped with --quick);
6. memory: peak resident memory of a 1000-robot episode on `large`;
7. planner: the reservation planner's computing per simulated second in a saturated shift
   at 40 and 160 robots on `paper` (agents.studies.planner_bench).
Each figure is one row: its unit, the target, and the command that reproduces it.
"""
from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from agents.studies.jobs import Bar

ROWS: list[dict] = []


def record(section: str, figure: str, value: float, unit: str, target: str = "", command: str = "", **params):
    ROWS.append({"section": section, "figure": figure, "value": round(float(value), 4), "unit": unit,
                 "target": target, "parameters": json.dumps(params, sort_keys=True), "command": command})
    print(f"  {figure:<48} {value:>12.3f} {unit:<14} {target}", flush=True)


def in_subprocess(code: str) -> dict:
    """Run `code` in a fresh interpreter (one SUMO per process; a clean peak RSS) and
    return the JSON it prints last."""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


# ---------------------------------------------------------------------------- 1-2 environment
def measured(layout: str, robots: int, steps: int, safety: str = "shield", backend: str = "auto",
             repeats: int = 1) -> dict:
    """env_bench.measure in a fresh process, with that process's peak RSS."""
    return in_subprocess(f"import json, resource; from agents.studies.env_bench import measure; "
                         f"r = measure({layout!r}, {robots}, {steps}, safety={safety!r}, backend={backend!r}, "
                         f"repeats={repeats}); "
                         f"r['rss_mib'] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024; "
                         f"print(json.dumps(r))")


def environment(quick: bool) -> dict:
    """Parts 1 and 2; returns the 1000-robot measurement (its memory is reused by --quick)."""
    steps = 40 if quick else 200
    cases = [("paper", 4), ("paper", 20), ("paper", 160), ("large", 1000)]
    print("1. environment overhead: env.step / bare libsumo loop")
    big = {}
    for layout, robots in cases:
        n = max(10, steps // 4) if robots >= 1000 else steps
        # on `paper` the median of 5 alternating env/bare pairs in one process (the machine is noisy)
        repeats = 1 if robots >= 1000 else 5
        r = measured(layout, robots, n, repeats=repeats)
        if robots >= 1000:
            big = r
        if (layout, robots) == ("paper", 160):
            paper160 = r
        cmd = f"python -m agents.bench --layout {layout} --robots {robots} --steps {n} --repeats {repeats}"
        target = {20: "<= 3.0", 160: "<= 1.5", 1000: "<= 2.0"}.get(robots, "")
        record("overhead", f"{layout} {robots} robots: env step", r["env_step_ms"], "ms", "", cmd,
               layout=layout, robots=robots, steps=r["steps"], repeats=repeats)
        record("overhead", f"{layout} {robots} robots: bare libsumo step", r["bare_step_ms"], "ms", "", cmd,
               layout=layout, robots=robots, steps=r["steps"], repeats=repeats)
        record("overhead", f"{layout} {robots} robots: ratio", r["overhead"], "x", target, cmd,
               layout=layout, robots=robots, steps=r["steps"], repeats=repeats, ratios=r["ratios"])
    # what the shield's zone control costs: the same 160-robot episode under "none". There
    # robots that collide leave the floor, so the fair figure is the cost per acting robot;
    # shield and none alternate, and the median of the pairs' ratios is the figure.
    pairs = [(measured("paper", 160, steps, safety="shield"), measured("paper", 160, steps, safety="none"))
             for _ in range(3 if quick else 5)]
    shield, none = pairs[-1]
    cmd = f"python -m agents.bench --robots 160 --steps {steps} --safety none"
    record("overhead", "paper 160 robots: env step, safety none", none["env_step_ms"], "ms", "", cmd,
           layout="paper", robots=160, steps=none["steps"], safety="none", mean_robots=round(none["mean_robots"], 1))
    record("overhead", "paper 160 robots: shield step / none step", shield["env_step_ms"] / none["env_step_ms"], "x", "",
           cmd, layout="paper", robots=160, steps=none["steps"], mean_robots_shield=round(shield["mean_robots"], 1),
           mean_robots_none=round(none["mean_robots"], 1))
    per_robot = [s["us_per_robot_step"] / n["us_per_robot_step"] for s, n in pairs]
    record("overhead", "paper 160 robots: shield / none, per acting robot", float(np.median(per_robot)), "x",
           "<= 1.15", cmd, layout="paper", robots=160, steps=none["steps"], pairs=len(pairs),
           ratios=[round(r, 3) for r in per_robot])
    # a second environment in one process runs through TraCI: what its step costs
    traci = measured("paper", 160, steps, backend="traci")
    cmd = f"python -m agents.bench --robots 160 --steps {steps} --backend traci"
    record("overhead", "paper 160 robots: env step through TraCI", traci["env_step_ms"], "ms", "", cmd,
           layout="paper", robots=160, steps=traci["steps"], backend="traci")
    record("overhead", "paper 160 robots: TraCI step / libsumo step", traci["env_step_ms"] / paper160["env_step_ms"], "x", "",
           cmd, layout="paper", robots=160, steps=traci["steps"])
    print("2. scaling on large")
    counts = [20, 80, 320, 1000] if quick else [20, 40, 80, 160, 320, 640, 1000]
    times = []
    for robots in counts:
        n = 10 if quick else 40
        r = big if quick and robots == 1000 else measured("large", robots, n)  # --quick: reuse part 1's
        times.append(r["env_step_ms"])
        record("scaling", f"large {robots} robots: env step", r["env_step_ms"], "ms", "",
               f"python -m agents.bench --layout large --robots {robots} --steps {n}", layout="large",
               robots=robots, steps=r["steps"])
    from agents.studies.env_bench import scaling_exponent
    record("scaling", f"exponent b of step ~ robots^b ({counts[0]}-{counts[-1]})", scaling_exponent(counts, times),
           "", "<= 1.1", "python -m agents.bench", robots=counts)
    return big


# ---------------------------------------------------------------------------- 3 learner and replay
def learner(quick: bool):
    from agents.learners import action_spec
    from agents.learners.replay import make_replay
    from agents.studies import learner_bench
    from sumo_env import OBS_SIZE
    print("3. learner and replay")
    # every stage of an update, timed round-robin (median of the repeats): see learner_bench
    r = learner_bench.profile(n=100 if quick else 300, repeats=5 if quick else 9)
    cmd = "python -m agents.bench --only learner"
    record("learner", "Double-DQN updates per second, batch 120", 1000 / r["learner update"], "updates/s",
           ">= 1000", cmd, batch=120, threads=1)
    step = "training step (sample, update, priorities)"
    record("learner", "training steps per second with prioritized replay, batch 120", 1000 / r[step], "updates/s",
           "", cmd, batch=120, threads=1, stored=50_000)
    if "learner update, compile: true" in r:  # the gradient as one compiled graph (agents/learners/compiled.py)
        record("learner", "Double-DQN updates per second, batch 120, compile: true",
               1000 / r["learner update, compile: true"], "updates/s", ">= 1000", cmd, batch=120, threads=1)
        record("learner", "training steps per second with prioritized replay, batch 120, compile: true",
               1000 / r["training step, compile: true"], "updates/s", "", cmd, batch=120, threads=1, stored=50_000)
    for name, ms in r.items():
        record("learner", f"profile: {name}", ms, "ms", "", "python -m agents.studies.learner_bench", batch=120)
    floor = learner_bench.floor_ms(r)
    record("learner", "torch's floor (network passes, optimizer): updates/s at most", 1000 / floor, "updates/s", "",
           "python -m agents.studies.learner_bench", batch=120, floor_ms=round(floor, 4))
    record("learner", "our share of an update (update - torch's floor)", r["learner update"] - floor, "ms", "",
           "python -m agents.studies.learner_bench", batch=120)
    spec = action_spec("ddqn")
    batch = learner_bench.synthetic(120, spec["mask_size"])
    rng = np.random.default_rng(0)
    sizes = [10**5] if quick else [10**5, 10**6]
    for size in sizes:
        replay = make_replay(True, size, OBS_SIZE, spec["mask_size"], spec["action_shape"], spec["action_dtype"],
                             seed=0)
        chunk = {k: np.repeat(v[:100], 10, axis=0) for k, v in batch.items()}
        t = time.perf_counter()
        while len(replay) < size:
            replay.add(chunk)
        add_rate = size / (time.perf_counter() - t)
        record("replay", f"prioritized add, filling to {size:.0e}", add_rate, "transitions/s", "",
               "python -m agents.bench", capacity=size, chunk=1000)
        n = 200 if quick else 1000
        t = time.perf_counter()
        for _ in range(n):
            s = replay.sample(120, 0.4)
            replay.update_priorities(s["index"], rng.random(120))
        rate = n / (time.perf_counter() - t)
        record("replay", f"prioritized sample+update at {size:.0e}", rate, "batches/s",
               "not the bottleneck (> updates/s)", "python -m agents.bench", capacity=size, batch=120)


# ---------------------------------------------------------------------------- 4 collection
def collection(quick: bool):
    from agents.studies.throughput import measure as throughput
    print("4. collection (paper, 8 robots)")
    episodes = 4 if quick else 8
    for learning, ups in (("collect only", 0.0), ("training", None)):
        extra = [] if ups is None else ["--set", f"updates_per_step={ups}"]
        table = throughput([0, 1, 2], episodes, 1, 8, "paper", "ddqn", {} if ups is None else {"updates_per_step": ups})
        for row in table.itertuples():
            record("collection", f"{learning}, workers {row.workers}", row.transitions_per_s, "transitions/s", "",
                   f"python -m agents.throughput --workers 0 1 2 --episodes {episodes} --warmup 1 "
                   + " ".join(extra), workers=row.workers, episodes=episodes, updates_per_step=ups)
        one = table.set_index("workers")["transitions_per_s"]
        record("collection", f"{learning}: 2 workers / 1 worker", one[2] / one[1], "x",
               ">= 1.6" if ups == 0.0 else "", "python -m agents.throughput --workers 1 2")
    # at scale: 160-robot episodes, the learner training as usual beside the collection
    robots, episodes = 160, 3
    print(f"4. collection ({robots} robots, training)")
    table = throughput([0, 1, 2], episodes, 1, robots, "paper", "ddqn", {})
    cmd = f"python -m agents.throughput --workers 0 1 2 --robots {robots} --episodes {episodes} --warmup 1"
    rate = table.set_index("workers")["transitions_per_s"]
    targets = {0: "", 1: "> workers 0", 2: "> workers 1"}
    for row in table.itertuples():
        record("collection", f"training, {robots} robots, workers {row.workers}", row.transitions_per_s,
               "transitions/s", targets[row.workers], cmd, workers=row.workers, robots=robots, episodes=episodes,
               updates=row.updates)
    record("collection", f"training, {robots} robots: 2 workers / 1 worker", rate[2] / rate[1], "x", "> 1", cmd,
           robots=robots, episodes=episodes)


# ---------------------------------------------------------------------------- 5 time to learn
def time_to_learn():
    from agents.training.config import make_config, read_config_file
    from agents.training.trainer import train
    print("5. time to learn (paper, 8 robots, greedy validation success 0.8)")
    recipe = Path(__file__).parent.parent / "configs" / "experiments.yaml"
    overrides = {"robots": 8, "episodes": 80, "eval_every": 4, "eval_episodes": 5, "target_success": 0.8}
    with tempfile.TemporaryDirectory(prefix="bench-learn-") as tmp:
        out = Path(tmp) / "run"
        train(make_config(read_config_file(recipe), overrides), out, quiet=True)
        evals = pd.read_csv(out / "eval.csv")
    hit = evals[evals["success_rate"] >= 0.8]
    cmd = ("python -m agents.train --config agents/configs/experiments.yaml --robots 8 --episodes 80 --quiet "
           "--set eval_every=4 --set eval_episodes=5 --set target_success=0.8")
    if len(hit):
        record("learning", "wall time to greedy success 0.8", hit["wall_time"].iloc[0], "s", "",
               cmd, episode=int(hit["episode"].iloc[0]))
    else:
        record("learning", "wall time to greedy success 0.8 (not reached in 80 episodes)", float("nan"), "s",
               "", cmd)


# ---------------------------------------------------------------------------- 6 memory
def memory(quick: bool, big: dict | None = None):
    print("6. memory")
    if quick and big:  # the 1000-robot process of part 1
        record("memory", f"peak RSS, 1000 robots on large, {big['steps']} steps", big["rss_mib"], "MiB", "< 2048",
               "python -m agents.bench --quick", robots=1000, steps=big["steps"])
        return
    steps = 200
    r = in_subprocess(
        "import json, resource; import sumo_env; from agents.studies.env_bench import time_env\n"
        f"env = sumo_env.parallel_env(layout='large', num_robots=1000, seed=0)\n"
        f"time_env(env, {steps}, 0); env.close()\n"
        "print(json.dumps({'rss': resource.getrusage(resource.RUSAGE_SELF).ru_maxrss}))")
    record("memory", f"peak RSS, 1000 robots on large, {steps} steps", r["rss"] / 1024, "MiB", "< 2048",
           "python -m agents.bench", robots=1000, steps=steps)


# ---------------------------------------------------------------------------- 7 planner
def planner(quick: bool):
    print("7. reservation planner (paper, saturated shift)")
    shift = 600.0 if quick else 1800.0   # the first orders take some 250 s: shorter shifts hand out few
    # --quick leaves out 160 robots: that shift alone takes longer than the rest of the bench
    sizes = ((40, "<= 0.05"),) if quick else ((40, "<= 0.05"), (160, "<= 0.2"))
    for robots, target in sizes:
        r = in_subprocess(f"import json; from agents.studies.planner_bench import measure; "
                          f"print(json.dumps(measure('paper', {robots}, {shift})))")
        cmd = f"python -m agents.bench --only planner{' --quick' if quick else ''}"
        record("planner", f"paper {robots} robots: planning per simulated second", r["planning_s_per_sim_s"],
               "s/s", target, cmd, robots=robots, shift_s=shift, plannings=r["plannings"],
               whole_fleet=r["whole_fleet_plannings"], robots_planned=r["robots_planned"],
               searches_skipped=r["searches_skipped"],
               throughput_per_h=r["throughput_per_h"], collisions=r["collisions"], stranded=r["stranded"],
               stranded_in_gridlock=r["stranded_in_gridlock"], longest_gridlock_s=r["longest_gridlock_s"])


PARTS = ("environment", "learner", "collection", "learning", "memory", "planner")
# the order they run in: part 1's 1000-robot process is kept for --quick's memory row
ORDER = ("environment", "learner", "memory", "collection", "learning", "planner")


def run(parts, quick: bool) -> pd.DataFrame:
    """The figures of `parts`, one row each; a bar on stderr counts the parts done and the
    time left (the figures are printed above it as they come)."""
    ROWS.clear()
    todo = [part for part in ORDER if part in parts]
    big = None
    bar = Bar(total=len(todo), desc="bench", smoothing=0, postfix=f"now: {todo[0]}" if todo else "",
              bar_format="{desc} {n}/{total} parts done |{bar}| {elapsed} elapsed, {remaining} left{postfix}")
    with bar, bar.printing_above():
        for k, part in enumerate(todo):
            if part == "environment":
                big = environment(quick)
            elif part == "learner":
                learner(quick)
            elif part == "memory":
                memory(quick, big)
            elif part == "collection":
                collection(quick)
            elif part == "learning":
                time_to_learn()
            elif part == "planner":
                planner(quick)
            bar.set_postfix_str(f"now: {todo[k + 1]}" if k + 1 < len(todo) else "", refresh=False)
            bar.update(1)
    table = pd.DataFrame(ROWS)
    table.insert(0, "quick", quick)
    return table
