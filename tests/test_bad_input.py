"""The catalogue of bad input: everything a user can type wrong, through the real command
lines. Each one must end in exit status 2 with one line on stderr, "error: <problem>; <fix>",
no traceback, and no output file or folder left behind."""
import importlib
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


def write_networks(tmp: Path):
    """Network-backed layouts with each thing that can be wrong with one: a floor from
    netconvert's plain XML (two-way aisles a-b-c-d and a one-way spur), and variants."""
    from networks.build import sumo_binary

    def net(name, nodes, edges):
        (tmp / f"{name}.nod.xml").write_text("<nodes>" + "".join(
            f'<node id="{n}" x="{x}" y="{y}" type="priority"/>' for n, (x, y) in nodes.items()) + "</nodes>")
        (tmp / f"{name}.edg.xml").write_text("<edges>" + "".join(
            f'<edge id="{f}{t}" from="{f}" to="{t}" {attrs}/>' for f, t, attrs in edges) + "</edges>")
        subprocess.run([sumo_binary("netconvert"), "-n", str(tmp / f"{name}.nod.xml"), "-e",
                        str(tmp / f"{name}.edg.xml"), "-o", str(tmp / f"{name}.net.xml"), "--no-warnings",
                        "--default.speed", "1"], check=True, capture_output=True)

    square = {"a": (0, 0), "b": (30, 0), "c": (30, 30), "d": (0, 30)}
    two_way = [(f, t, "") for u, w in ("ab", "bc", "cd", "da") for f, t in ((u, w), (w, u))]
    net("floor", square, two_way + [("a", "c", 'disallow="custom1"')])
    net("pieces", {**square, "x": (100, 0), "y": (130, 0)}, two_way + [("a", "c", ""), ("x", "y", ""), ("y", "x", "")])
    net("oneway", {**square, "s": (-30, 0)}, two_way + [("a", "s", "")])   # s: nobody gets out
    star = {"o": (0, 0), **{f"p{k}": (30 * __import__("math").cos(k * 1.2566), 30 * __import__("math").sin(
        k * 1.2566)) for k in range(5)}}
    net("star", star, [(f, t, "") for k in range(5) for f, t in (("o", f"p{k}"), (f"p{k}", "o"))])
    base = {"network": "floor.net.xml", "pickups": {"K1": "ab"}, "dropoffs": {"M1": "cd"},
            "robots": {"A": "bc"}, "stations": {"length": 6.0}}
    layouts = {
        "net-unknown-edge": {**base, "pickups": {"K1": "zz"}},
        "net-closed-edge": {**base, "dropoffs": {"M1": "ac"}},
        "net-long-station": {**base, "stations": {"length": 40.0}},
        "net-pieces": {**base, "network": "pieces.net.xml"},
        "net-unreachable": {**base, "network": "oneway.net.xml", "pickups": {"K1": "as"}},
        "net-cut": {**base, "obstacles": {"Z1": "da", "Z2": "bc"}, "robots": {"A": "ba"}},
        "net-not-a-network": {**base, "network": "text.pt"},
        "net-too-many-exits": {**base, "network": "star.net.xml", "pickups": {"K1": "op0"},
                               "dropoffs": {"M1": "op1"}, "robots": {"A": "op2"}},
    }
    for name, data in layouts.items():
        (tmp / f"{name}.yaml").write_text(yaml.safe_dump(data, sort_keys=False))


def write_other_action_layout_checkpoint(path: Path):
    """A valid policy of the right size, trained (it says) on another layout of actions."""
    import torch
    write_foreign_checkpoint(path)
    payload = torch.load(path, weights_only=False)
    cfg = make_config({"layout": "tiny", "robots": 1})
    from sumo_env import parallel_env
    env = parallel_env(layout="tiny", num_robots=1)
    size = env.observation_space("A")["observation"].shape[0]
    env.close()
    checkpoint.save(path, cfg=cfg.to_dict(), obs_size=size, learner_state=make_learner(cfg, size).policy_state(),
                    progress={}, policy_only=True)
    payload = torch.load(path, weights_only=False)
    payload["action_layout"] = "speed4-lane3-route6:by-turning-angle"
    torch.save(payload, path)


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
    ("random-floors-too-few-places", ["agents.train", "--layout", "paper", "--episodes", "1", "--set",
                                      "random_floors=2", "--set", "robots_max=600", "--out", "{out}"], "lower robots_max or robots", "{out}"),
    ("evaluate-random-floors-too-many-robots", ["agents.evaluate", "--checkpoint", str(PRETRAINED), "--floors",
                                                "random", "--robots", "900", "--episodes", "1", "--out", "{tmp}/e.csv"],
     "builds and holds the fleet; use fewer robots", "{tmp}/e.csv"),
    ("eval-robots-more-than-the-floor-holds", ["agents.train", "--layout", "tiny", "--set", "eval_robots=5000",
                                               "--out", "{out}"], "start places", "{out}"),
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
    # network-backed layouts
    ("network-unknown-edge", ["networks.build", "{tmp}/net-unknown-edge.yaml"], "no edge 'zz' in the network", None),
    ("network-edge-closed-to-robots", ["networks.build", "{tmp}/net-closed-edge.yaml"],
     "closed to the robots' vehicle class", None),
    ("network-station-longer-than-its-edge", ["networks.build", "{tmp}/net-long-station.yaml"],
     "is longer than edge", None),
    ("network-floor-in-pieces", ["networks.build", "{tmp}/net-pieces.yaml"], "are not joined to the rest", None),
    ("network-station-nobody-can-reach", ["networks.build", "{tmp}/net-unreachable.yaml"],
     "pickups.K1: edge 'as': robots there can never reach", None),
    ("network-obstacles-cut-a-station-off", ["agents.train", "--layout", "{tmp}/net-cut.yaml", "--out", "{out}"],
     "obstacles cut every path", "{out}"),
    ("network-file-not-a-network", ["networks.build", "{tmp}/net-not-a-network.yaml"], "is not a SUMO network",
     None),
    ("network-junction-with-too-many-exits", ["networks.build", "{tmp}/net-too-many-exits.yaml"],
     "has 5 exits but the route action has 4 slots", None),
    ("eject-a-network-backed-layout", ["networks.eject", "{tmp}/net-unknown-edge.yaml", "--out", "{out}"],
     "no edge 'zz'", "{out}"),
    ("eject-over-an-existing-layout", ["networks.eject", "tiny", "--out", "{tmp}", "--name", "net-pieces"],
     "exists already", None),
    # runs and checkpoints
    ("resume-without-out", ["agents.train", "--resume"], "--resume needs --out", None),
    ("resume-nothing-there", ["agents.train", "--resume", "--out", "{out}"], "does not exist", "{out}/checkpoint.pt"),
    ("checkpoint-missing", ["agents.evaluate", "--checkpoint", "{tmp}/none.pt", "--out", "{tmp}/e.csv"],
     "does not exist", "{tmp}/e.csv"),
    ("checkpoint-truncated", ["agents.evaluate", "--checkpoint", "{tmp}/truncated.pt", "--out", "{tmp}/e.csv"],
     "truncated or corrupt", "{tmp}/e.csv"),
    ("checkpoint-not-a-checkpoint", ["agents.evaluate", "--checkpoint", "{tmp}/text.pt", "--out", "{tmp}/e.csv"],
     "truncated or corrupt", "{tmp}/e.csv"),
    ("checkpoint-other-action-layout", ["agents.evaluate", "--checkpoint", "{tmp}/other-actions.pt", "--out",
                                        "{tmp}/e.csv"], "trained on actions laid out as", "{tmp}/e.csv"),
    ("checkpoint-other-observation-size", ["agents.evaluate", "--checkpoint", "{tmp}/foreign.pt", "--out",
                                           "{tmp}/e.csv"], "observation values", "{tmp}/e.csv"),
    ("evaluate-zero-episodes", ["agents.evaluate", "--checkpoint", str(PRETRAINED), "--episodes", "0", "--out",
                                "{tmp}/e.csv"], "--episodes 0", "{tmp}/e.csv"),
    ("evaluate-robots-zero", ["agents.evaluate", "--checkpoint", str(PRETRAINED), "--robots", "0", "--out",
                              "{tmp}/e.csv"], "robots=0", "{tmp}/e.csv"),
    ("evaluate-out-is-a-folder", ["agents.evaluate", "--checkpoint", str(PRETRAINED), "--episodes", "1", "--out",
                                  "{tmp}"], "is a folder; give a file name", None),
    ("choose-run-missing", ["agents.choose", "--runs", "{tmp}/none", "--out", "{out}/chosen.pt"], "does not exist",
     "{out}"),
    ("demo-truncated-checkpoint", ["agents.demo", "--checkpoint", "{tmp}/truncated.pt", "--out", "{out}"],
     "truncated or corrupt", "{out}"),
    # experiments and reports
    ("experiments-zero-jobs", ["agents.experiments", "--jobs", "0", "--runs", "{out}"], "--jobs 0", "{out}"),
    ("experiments-recipe-missing", ["agents.experiments", "--recipe", "{tmp}/none.yaml", "--runs", "{out}"],
     "--recipe: config file", "{out}"),
    ("experiments-recipe-unknown-key", ["agents.experiments", "--recipe", "{tmp}/unknown-key.yaml", "--runs", "{out}"],
     "learning_rat", "{out}"),
    ("compare-zero-jobs", ["agents.compare", "--jobs", "0", "--runs", "{out}", "--reports", "{out}"], "--jobs 0",
     "{out}"),
    ("compare-truncated-checkpoint", ["agents.compare", "--quick", "--checkpoint", "{tmp}/truncated.pt", "--runs",
                                      "{out}", "--reports", "{out}"], "truncated or corrupt", "{out}"),
    ("compare-unknown-layout", ["agents.compare", "--layout", "nowhere", "--runs", "{out}", "--reports", "{out}"],
     "--layout nowhere", "{out}"),
    ("compare-fleet-beyond-the-layout", ["agents.compare", "--layout", "tiny", "--robots", "4", "500", "--runs",
                                         "{out}", "--reports", "{out}"], "pass --robots with smaller fleets", "{out}"),
    ("compare-zero-robots", ["agents.compare", "--robots", "0", "--runs", "{out}", "--reports", "{out}"],
     "--robots 0", "{out}"),
    ("planner-bench-zero-robots", ["agents.studies.planner_bench", "--robots", "0"], "--robots 0", None),
    ("planner-bench-unknown-layout", ["agents.studies.planner_bench", "--layout", "nowhere"], "--layout nowhere",
     None),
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
    write_other_action_layout_checkpoint(tmp / "other-actions.pt")
    write_networks(tmp)
    (tmp / "corrupt" / "fig9").mkdir(parents=True)
    (tmp / "corrupt" / "fig9" / "episodes.csv").write_text("algo,reward\nddqn,1\n")
    return tmp


def test_the_catalogue_is_large():
    assert len(CASES) >= 25 and len({c[0] for c in CASES}) == len(CASES)


def run_in_process(argv) -> int:
    """The command's own main(), as `python -m` would call it, without an interpreter
    start-up per case (about 4 s each, mostly importing torch)."""
    main = importlib.import_module(argv[0]).main
    try:
        return main(argv[1:])
    except SystemExit as exc:  # argparse's refusals
        return exc.code


def check_refusal(code, stderr, words, absent):
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert code == 2, stderr
    assert "Traceback" not in stderr, stderr
    assert len(lines) == 1 and lines[0].startswith("error: "), stderr
    assert words in lines[0], lines[0]
    if absent:
        assert not Path(absent).exists(), f"{absent} was left behind"


@pytest.mark.parametrize("name, command, words, absent", CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_one_line_exit_2_and_leaves_nothing(inputs, tmp_path, capfd, name, command, words, absent):
    fill = {"tmp": str(inputs), "out": str(tmp_path / "out")}
    argv = [part.format(**fill) for part in command]
    code = run_in_process(argv)
    check_refusal(code, capfd.readouterr().err, words, absent and absent.format(**fill))


FIRST_OF_EACH_COMMAND = list({c[1][0]: c for c in reversed(CASES)}.values())


@pytest.mark.parametrize("name, command, words, absent", FIRST_OF_EACH_COMMAND,
                         ids=[c[0] for c in FIRST_OF_EACH_COMMAND])
def test_each_command_refuses_in_one_line_from_the_shell(inputs, tmp_path, name, command, words, absent):
    """The real `python -m` command once per module: exit status, stderr and all."""
    fill = {"tmp": str(inputs), "out": str(tmp_path / "out")}
    argv = [part.format(**fill) for part in command]
    proc = subprocess.run([sys.executable, "-m", *argv], cwd=REPO, capture_output=True, text=True, timeout=120)
    check_refusal(proc.returncode, proc.stderr, words, absent and absent.format(**fill))
