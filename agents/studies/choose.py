"""Choose one policy among training runs on spare validation shifts (`python -m agents.choose`).

Runs of one recipe differ by their training seed: under the shield the recipe's three seeds
end a few per cent apart in saturated shifts, and now and then one collapses at a fleet size
it never trained on. Which run to bundle is decided here, on validation seeds that no run
picked its own best policy on (SPARE_VALIDATION_SEED_BASE up), never on test seeds.

Every candidate's policy and the tracking controller run the same saturated shifts at each
fleet size; a candidate's score is its worst ratio to tracking over the fleet sizes (the
lifelong target asks for at least tracking's deliveries at every size), ties broken by the
mean ratio and then by the order the runs were given. Each shift is a job of its own
(agents.studies.jobs): written atomically, skipped when done, run `--jobs` at a time.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from agents.studies.jobs import EPISODE_VERSION, Job, file_digest, run_all
from agents.training.seeds import SPARE_VALIDATION_SEED_BASE
from analysis.episodes import write_csv_atomic

TRACKING = "tracking"


class NothingDelivered(ValueError):
    """The shifts were too short for any delivery: nothing to rank by."""


@dataclass(frozen=True)
class Candidate:
    name: str         # the run's folder name, as the table shows it
    policy: Path      # its best_policy.pt
    digest: str       # of the file, so that a rerun never mixes shifts of another policy in


def candidate(path: str) -> Candidate:
    """A run folder (its best_policy.pt) or a policy file."""
    p = Path(path)
    policy = p / "best_policy.pt" if p.is_dir() else p
    name = p.name if p.is_dir() else p.stem
    return Candidate(name, policy, file_digest(policy))


def env_options(robots: int, shift: float) -> dict:
    """Saturated shifts (an order always waits) of `shift` seconds with `robots` robots."""
    return {"robots": robots, "lifelong": True, "demand": "saturated", "shift": shift}


def shift_job(name, policy, robots, seed, shift, output) -> None:
    """One saturated shift of a policy, or of the tracking controller on the floor and under
    the safety setting of `policy` (name TRACKING): its deliveries an hour and more."""
    import torch

    from agents.training.evaluation import evaluate, evaluate_rule, load_policy
    from analysis.metrics import deliveries_per_hour
    torch.set_num_threads(1)
    learner, cfg, payload = load_policy(policy, **env_options(robots, shift))
    if name == TRACKING:
        records = evaluate_rule("tracking", cfg, [seed])
    else:
        records = evaluate(learner, cfg, [seed], payload["obs_size"])
    row = {"candidate": name, "robots": robots, "seed": seed,
           "deliveries_per_hour": deliveries_per_hour(records, shift),
           "collisions": int(records["collision"].sum()), "idle_time_s": float(records["idle_time"].mean()),
           "detours": float(records["detours"].mean())}
    write_csv_atomic(pd.DataFrame([row]), Path(output))


def plan(candidates: list[Candidate], robots: list[int], shifts: list[int], shift: float, root: Path) -> list[Job]:
    """A job per candidate (and tracking, on the first candidate's floor), fleet size and shift."""
    jobs = []
    entrants = [(TRACKING, candidates[0].policy, "tracking-" + candidates[0].digest)] + \
               [(c.name, c.policy, f"{c.name}-{c.digest}") for c in candidates]
    for n, count in zip(robots, shifts):
        for k in range(count):
            seed = SPARE_VALIDATION_SEED_BASE + k
            for name, policy, tag in entrants:
                out = root / f"shifts-e{EPISODE_VERSION}" / f"{tag}-{n}r-{shift:g}s-{seed}.csv"
                jobs.append(Job(f"choose {name} {n}r {seed}", "agents.studies.choose:shift_job", str(out),
                                (("name", name), ("policy", str(policy)), ("robots", n), ("seed", seed),
                                 ("shift", shift)), cost=float(n)))
    return jobs


def ranking(shifts: pd.DataFrame, order: list[str]) -> pd.DataFrame:
    """Per candidate and fleet size: mean deliveries an hour, tracking's on the same shifts and
    the ratio; then per candidate its score (the worst ratio) and rank (1 is chosen)."""
    mean = shifts.groupby(["candidate", "robots"], sort=False).agg(
        shifts=("seed", "size"), deliveries_per_hour=("deliveries_per_hour", "mean"),
        collisions=("collisions", "sum"), idle_time_s=("idle_time_s", "mean"), detours=("detours", "mean")).reset_index()
    tracking = mean[mean["candidate"] == TRACKING].set_index("robots")["deliveries_per_hour"]
    if (tracking <= 0).any():
        n = int(tracking.index[tracking <= 0][0])
        raise NothingDelivered(f"tracking delivered nothing in the shifts at {n} robots, so no ratio to it can rank "
                               "the runs; give a longer --shift")
    table = mean[mean["candidate"] != TRACKING].copy()
    table["tracking_per_hour"] = table["robots"].map(tracking)
    table["ratio"] = table["deliveries_per_hour"] / table["tracking_per_hour"]
    if (table["deliveries_per_hour"] <= 0).all():
        raise NothingDelivered("none of the runs delivered an order in these shifts, so nothing tells them apart; "
                               "train them longer, or give a longer --shift")
    per = table.groupby("candidate", sort=False)["ratio"].agg(score="min", mean_ratio="mean")
    per["given"] = [order.index(c) for c in per.index]
    per = per.sort_values(["score", "mean_ratio", "given"], ascending=[False, False, True])
    per["rank"] = range(1, len(per) + 1)
    table = table.merge(per[["score", "rank"]], left_on="candidate", right_index=True)
    return table.sort_values(["rank", "robots"]).reset_index(drop=True)


def run(candidates, robots, shifts, shift, root: Path, parallel: int):
    """Run the shifts that are not done yet; (failed jobs, ranking table or None)."""
    jobs = plan(candidates, robots, shifts, shift, root)
    failed = run_all(jobs, parallel, root / "logs", "choose")
    if failed:
        return failed, None
    rows = pd.concat([pd.read_csv(j.output) for j in jobs], ignore_index=True)
    return failed, ranking(rows, [c.name for c in candidates])
