"""Behaviour that a refactor must not change: the same seeds give byte-identical episodes.

tests/golden/ holds episodes recorded at commit 08443e2 (before the restructure of issue
13): tracking under the shield, the reservation planner and the bundled Double-DQN policy,
8 and 20 robots on `paper`, one task each and a 300-s lifelong shift. For each, the robot
records and the task records as CSV, and a digest of every observation, mask, reward,
termination and truncation on the way. A change that is meant to change behaviour
rewrites them, on purpose and in its own commit. So far: the route-offset fix changed the
observation of robots crossing a junction, and with it every digest but no record; zone
control (issue 14) changed the shield, and with it the tracking episodes (the planner and
the Double-DQN run with safety "none" and are still those of 08443e2); the gridlock watch
added two columns to the tracking robot records and changed nothing else; the planner's
fixes of issues 16 and 18 (a rear in the junction it crossed, late robots planned again)
changed its 20-robot episodes and nothing else; the planner's 2-m cells (issue 16)
changed its episodes, 8 and 20 robots, and nothing else, and its station queues as long as
the robots that stand in file up to the stop (issue 16) changed its 20-robot episodes;
releasing a junction as soon as the holder's rear has left it (no 0.2-m margin; issue 14)
changed the tracking episodes and nothing else; a robot standing early at a junction
planned again, so that it may go before a robot still on its way (issue 16), changed the
planner's 20-robot one-task episode and nothing else; a robot done at a station planned
before the through traffic due at its exit junction (issue 16) changed the planner's
20-robot episodes, one-task and lifelong, and nothing else; the detour counts added two
columns to every robot record and changed nothing else; every robot at speed factor 1
(SUMO's speedDev had drawn each a factor from 0.8 to 1.2) and junction crossings counted
over all their internal lanes (a left turn's second lane had been left out of every
distance, deadline and route cost) changed every episode; the shield's rules by default
(least slack first, station lanes, exit first; sumo_env.env.SHIELD_DEFAULTS) changed the
tracking episodes and nothing else (with the rules off they are still those before it);
room counted on the lane a robot enters (lane_room, another of the defaults) changed the
tracking episodes and nothing else (with it off they are still those before it); the
bundled policy retrained by the two-stage recipe (DAgger, then Double-DQN; issue 15)
changed the Double-DQN episodes and nothing else (tracking and the planner now run in the
default observation rather than the bundled policy's, and their records and digests stayed
as they were; the studies key a policy's episodes by its file's digest), and again with
random floors in its DAgger stage (the Double-DQN episodes only). A change of the
simulation also bumps
agents.studies.jobs.EPISODE_VERSION, so that the studies run their episodes again. To
rewrite them:

    .venv/bin/python tests/test_golden.py tests/golden
"""
import hashlib
import json
import sys
from pathlib import Path

import pandas as pd
import pytest

GOLDEN = Path(__file__).parent / "golden"
BUNDLED = Path(__file__).parent.parent / "agents" / "pretrained" / "ddqn-paper.pt"
CASES = [(c, m, r) for m in ("one-task", "lifelong") for c in ("tracking", "planner", "ddqn") for r in (8, 20)]
SEED = 2_000_900_000  # a test seed of its own
SHIFT = 300.0


def episode(controller: str, mode: str, robots: int):
    """(robot records, task records, digest of the step stream) of one golden episode."""
    import torch

    from agents.controllers.planner import ReservationPlanner
    from agents.controllers.policy import PolicyController
    from agents.controllers.rules import TrackingController
    from agents.training.config import make_config, make_env
    from agents.training.evaluation import load_policy
    torch.set_num_threads(1)
    options = dict(lifelong=True, max_time=SHIFT) if mode == "lifelong" else {}
    if controller == "ddqn":
        learner, cfg, _ = load_policy(str(BUNDLED), robots=robots, layout="paper", obstacles="fixed")
        env = make_env(cfg, **options)
        ctl = PolicyController(learner, "ddqn", cfg.safety)
    else:   # the default observation, whatever the bundled policy was trained to see
        cfg = make_config({"layout": "paper", "robots": robots, "obstacles": "fixed"})
        env = make_env(cfg, safety="shield" if controller == "tracking" else "none", action_type="discrete",
                       occupancy_patch=0, **options)
        ctl = TrackingController() if controller == "tracking" else ReservationPlanner(env)
    digest = hashlib.sha256()
    try:
        obs, _ = env.reset(seed=SEED)
        while env.agents:
            for a in sorted(obs):
                digest.update(a.encode())
                digest.update(obs[a]["observation"].tobytes())
                digest.update(obs[a]["action_mask"].tobytes())
            obs, rew, term, trunc, _ = env.step(ctl.act(obs))
            digest.update(json.dumps([sorted(rew.items()), sorted(term.items()), sorted(trunc.items())]).encode())
            obs = {a: obs[a] for a in env.agents}
        robots_df = pd.DataFrame(env.episode_records())
        tasks = pd.DataFrame(env.task_records())
    finally:
        env.close()
    return robots_df, tasks, digest.hexdigest()


def name(controller, mode, robots) -> str:
    return f"{controller}-{mode}-{robots}r"


@pytest.mark.parametrize("controller,mode,robots", CASES, ids=[name(*c) for c in CASES])
def test_episode_is_byte_identical_to_the_golden_one(controller, mode, robots, tmp_path):
    robots_df, tasks, digest = episode(controller, mode, robots)
    key = name(controller, mode, robots)
    robots_df.to_csv(tmp_path / "robots.csv", index=False)
    tasks.to_csv(tmp_path / "tasks.csv", index=False)
    assert (tmp_path / "robots.csv").read_bytes() == (GOLDEN / f"{key}-robots.csv").read_bytes()
    assert (tmp_path / "tasks.csv").read_bytes() == (GOLDEN / f"{key}-tasks.csv").read_bytes()
    assert digest == json.loads((GOLDEN / "digests.json").read_text())[key]


if __name__ == "__main__":
    out = Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    digests = {}
    for case in CASES:
        rec, tasks, digests[name(*case)] = episode(*case)
        rec.to_csv(out / f"{name(*case)}-robots.csv", index=False)
        tasks.to_csv(out / f"{name(*case)}-tasks.csv", index=False)
    (out / "digests.json").write_text(json.dumps(digests, indent=1, sort_keys=True) + "\n")
