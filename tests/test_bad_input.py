"""The catalogue of bad input: everything a user can type wrong, through the real command
lines. Each one must end in exit status 2 with one line on stderr, "error: <problem>; <fix>",
no traceback, and no output file or folder left behind."""
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
import torch

from agents.training import checkpoint
from agents.learners import make_learner
from agents.training.config import make_config
from networks.layout import LAYOUT_DIR

REPO = Path(__file__).resolve().parents[1]
PRETRAINED = REPO / "agents" / "pretrained" / "ddqn-paper.pt"


def tiny(**changes) -> str:
    data = yaml.safe_load((LAYOUT_DIR / "tiny.yaml").read_text())
    data.update(changes)
    return yaml.safe_dump(data, sort_keys=False)


def cut_in_two() -> str:
    """Obstacles on the three aisles around K1's: the pick-up is cut off (robot B moves
    off one of them)."""
    cut = [[[0, 2], [1, 2]], [[1, 1], [1, 2]], [[2, 1], [2, 2]]]
    robots = {"A": [[0, 0], [0, 1]], "B": [[0, 1], [0, 2]]}
    return tiny(obstacles={f"Z{i + 1}": a for i, a in enumerate(cut)}, robots=robots)


def write_foreign_checkpoint(path: Path):
    """A valid checkpoint of a policy for 10 observation values, not the environment's."""
    cfg = make_config({"layout": "tiny", "robots": 1})
    checkpoint.save(path, cfg=cfg.to_dict(), obs_size=10, learner_state=make_learner(cfg, 10).policy_state(),
                    progress={}, policy_only=True)


FILES = {
    "broken.yaml": "grid: [1,\n",
    "list.yaml": "- lr: 0.1\n",
    "unknown-key.yaml": "lr: 0.001\nlearning_rat: 3\n",
    "wrong-type.yaml": "lr: fast\n",
    "layout-broken.yaml": "name: broken\ngrid: {columns: 3\n",
    "layout-unknown-key.yaml": tiny(gird={"columns": 3}),
    "layout-wrong-type.yaml": tiny(grid={"columns": "three", "rows": 3}),
    "layout-negative.yaml": tiny(grid={"columns": -3, "rows": 3}),
    "layout-cut.yaml": cut_in_two(),
    "layout-unreachable.yaml": tiny(pickups={"K1": [[5, 5], [6, 5]]}),
    "not-utf8.yaml": b"name: \xff\xfe\n",
    "truncated.pt": PRETRAINED.read_bytes()[:400],
    "text.pt": "not a checkpoint\n",
    "garbage.csv": "\x00\x01,\x02\n",
}

# (id, command after `python -m`, words the one line must contain, what must not exist after)
CASES = [
    # training options
    ("algo-unknown", ["agents.train", "--algo", "ppo", "--out", "{out}"], "invalid choice: 'ppo'", "{out}"),
    ("robots-zero", ["agents.train", "--robots", "0", "--out", "{out}"], "robots=0 is out of range", "{out}"),
    ("robots-negative", ["agents.train", "--robots", "-4", "--out", "{out}"], "robots=-4", "{out}"),
    ("robots-not-a-number", ["agents.train", "--robots", "many", "--out", "{out}"], "invalid int value", "{out}"),
    ("robots-more-than-the-floor-holds", ["agents.train", "--layout", "tiny", "--robots", "5000", "--out", "{out}"],
     "start places", "{out}"),
    ("episodes-zero", ["agents.train", "--episodes", "0", "--out", "{out}"], "episodes=0", "{out}"),
    ("workers-negative", ["agents.train", "--workers", "-1", "--out", "{out}"], "workers=-1", "{out}"),
    ("set-without-equals", ["agents.train", "--set", "lr", "--out", "{out}"], "KEY=VALUE", "{out}"),
    ("set-unknown-key", ["agents.train", "--set", "gama=0.9", "--out", "{out}"], "unknown config key 'gama'", "{out}"),
    ("set-wrong-type", ["agents.train", "--set", "batch_size=many", "--out", "{out}"], "whole number", "{out}"),
    ("set-unknown-choice", ["agents.train", "--set", "replay=huge", "--out", "{out}"], "replay='huge'", "{out}"),
    ("set-impossible-combination", ["agents.train", "--set", "encoder=conv", "--out", "{out}"],
     "needs the occupancy grid", "{out}"),
    ("ray-address-unreachable", ["agents.train", "--layout", "tiny", "--workers", "2", "--ray-address", "127.0.0.1:1",
                                 "--out", "{out}"], "could not join the Ray cluster at 127.0.0.1:1", "{out}"),
    ("ray-address-not-an-address", ["agents.train", "--layout", "tiny", "--workers", "2", "--ray-address",
                                    "no-such-host.invalid:6379", "--out", "{out}"], "could not join the Ray cluster",
     "{out}"),
    ("ray-address-not-host-port", ["agents.train", "--layout", "tiny", "--workers", "2", "--ray-address", "127.0.0.1",
                                   "--out", "{out}"], "(not HOST:PORT)", "{out}"),
    ("ray-address-without-workers", ["agents.train", "--layout", "tiny", "--ray-address", "127.0.0.1:1", "--out",
                                     "{out}"], "add --workers N", "{out}"),
    ("gamma-above-one", ["agents.train", "--set", "gamma=1.5", "--out", "{out}"], "gamma=1.5", "{out}"),
    *([("device-cuda-without-gpu", ["agents.train", "--set", "device=cuda", "--out", "{out}"], "torch sees no GPU",
        "{out}")] if not torch.cuda.is_available() else []),
    # config files
    ("config-missing", ["agents.train", "--config", "{tmp}/nowhere.yaml", "--out", "{out}"], "does not exist", "{out}"),
    ("config-malformed", ["agents.train", "--config", "{tmp}/broken.yaml", "--out", "{out}"], "not valid YAML", "{out}"),
    ("config-not-a-mapping", ["agents.train", "--config", "{tmp}/list.yaml", "--out", "{out}"], "mapping", "{out}"),
    ("config-unknown-key", ["agents.train", "--config", "{tmp}/unknown-key.yaml", "--out", "{out}"],
     "learning_rat", "{out}"),
    ("config-wrong-type", ["agents.train", "--config", "{tmp}/wrong-type.yaml", "--out", "{out}"],
     "lr='fast' must be a number", "{out}"),
    # layouts
    ("layout-missing", ["agents.train", "--layout", "{tmp}/nowhere.yaml", "--out", "{out}"], "nowhere.yaml", "{out}"),
    ("layout-unknown-name", ["agents.train", "--layout", "warehouse9", "--out", "{out}"], "warehouse9", "{out}"),
    ("layout-malformed-yaml", ["agents.train", "--layout", "{tmp}/layout-broken.yaml", "--out", "{out}"],
     "not valid YAML", "{out}"),
    ("layout-not-utf8", ["agents.train", "--layout", "{tmp}/not-utf8.yaml", "--out", "{out}"], "UTF-8", "{out}"),
    ("layout-unknown-key", ["agents.train", "--layout", "{tmp}/layout-unknown-key.yaml", "--out", "{out}"],
     "gird", "{out}"),
    ("layout-wrong-type", ["agents.train", "--layout", "{tmp}/layout-wrong-type.yaml", "--out", "{out}"],
     "grid.columns", "{out}"),
    ("layout-negative-count", ["agents.train", "--layout", "{tmp}/layout-negative.yaml", "--out", "{out}"],
     "grid.columns", "{out}"),
    ("layout-obstacles-cut-the-floor", ["agents.train", "--layout", "{tmp}/layout-cut.yaml", "--out", "{out}"],
     "obstacles cut every path", "{out}"),
    ("layout-target-unreachable", ["networks.build", "{tmp}/layout-unreachable.yaml"], "pickups.K1", None),
    # runs and checkpoints
    ("resume-without-out", ["agents.train", "--resume"], "--resume needs --out", None),
    ("resume-nothing-there", ["agents.train", "--resume", "--out", "{out}"], "does not exist", "{out}/checkpoint.pt"),
    ("checkpoint-missing", ["agents.evaluate", "--checkpoint", "{tmp}/none.pt", "--out", "{tmp}/e.csv"],
     "does not exist", "{tmp}/e.csv"),
    ("checkpoint-truncated", ["agents.evaluate", "--checkpoint", "{tmp}/truncated.pt", "--out", "{tmp}/e.csv"],
     "truncated or corrupt", "{tmp}/e.csv"),
    ("checkpoint-not-a-checkpoint", ["agents.evaluate", "--checkpoint", "{tmp}/text.pt", "--out", "{tmp}/e.csv"],
     "truncated or corrupt", "{tmp}/e.csv"),
    ("checkpoint-other-observation-size", ["agents.evaluate", "--checkpoint", "{tmp}/foreign.pt", "--out",
                                           "{tmp}/e.csv"], "observation values", "{tmp}/e.csv"),
    ("evaluate-zero-episodes", ["agents.evaluate", "--checkpoint", str(PRETRAINED), "--episodes", "0", "--out",
                                "{tmp}/e.csv"], "--episodes 0", "{tmp}/e.csv"),
    ("evaluate-robots-zero", ["agents.evaluate", "--checkpoint", str(PRETRAINED), "--robots", "0", "--out",
                              "{tmp}/e.csv"], "robots=0", "{tmp}/e.csv"),
    ("demo-truncated-checkpoint", ["agents.demo", "--checkpoint", "{tmp}/truncated.pt", "--out", "{out}"],
     "truncated or corrupt", "{out}"),
    # experiments and reports
    ("experiments-zero-jobs", ["agents.experiments", "--jobs", "0", "--runs", "{out}"], "--jobs 0", "{out}"),
    ("compare-zero-jobs", ["agents.compare", "--jobs", "0", "--runs", "{out}", "--reports", "{out}"], "--jobs 0",
     "{out}"),
    ("compare-truncated-checkpoint", ["agents.compare", "--quick", "--checkpoint", "{tmp}/truncated.pt", "--runs",
                                      "{out}", "--reports", "{out}"], "truncated or corrupt", "{out}"),
    ("report-missing-folder", ["analysis.report", "--reports", "{tmp}/none"], "does not exist", "{tmp}/none"),
    ("report-corrupt-csv", ["analysis.report", "--reports", "{tmp}/corrupt"], "not what agents.experiments writes",
     "{tmp}/corrupt/summary.md"),
]


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("bad-input")
    for name, text in FILES.items():
        (tmp / name).write_bytes(text if isinstance(text, bytes) else text.encode())
    write_foreign_checkpoint(tmp / "foreign.pt")
    (tmp / "corrupt" / "fig9").mkdir(parents=True)
    (tmp / "corrupt" / "fig9" / "episodes.csv").write_text("algo,reward\nddqn,1\n")
    return tmp


def test_the_catalogue_is_large():
    assert len(CASES) >= 25 and len({c[0] for c in CASES}) == len(CASES)


@pytest.mark.parametrize("name, command, words, absent", CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_one_line_exit_2_and_leaves_nothing(inputs, tmp_path, name, command, words, absent):
    fill = {"tmp": str(inputs), "out": str(tmp_path / "out")}
    argv = [part.format(**fill) for part in command]
    proc = subprocess.run([sys.executable, "-m", *argv], cwd=REPO, capture_output=True, text=True, timeout=120)
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr, proc.stderr
    assert len(lines) == 1 and lines[0].startswith("error: "), proc.stderr
    assert words in lines[0], lines[0]
    if absent:
        assert not Path(absent.format(**fill)).exists(), f"{absent} was left behind"
