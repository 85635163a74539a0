"""All hyperparameters of a training run, in one place and one file format (YAML).

Defaults follow the paper's Table 2 (gamma 0.99, batch 120, learning rate 0.001, 200
episodes, tau 0.01 read from the "Q network parameter" 0.99). A config file holds any
subset of the fields below; command-line flags and `--set key=value` override it. Every
value is checked, and a wrong one gets a one-line `ConfigError` naming the key and the fix.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import yaml

import sumo_env
from sumo_env.env import SHIELD_DEFAULTS, SHIELD_OFF, ZONE_ORDERS
from sumo_env.actions import ROUTE_ACTIONS
from agents.learners import action_type

ALGOS = ("ddqn", "dqn", "ddpg", "td3")
DISCRETE_ALGOS = ("ddqn", "dqn")


class ConfigError(ValueError):
    """A wrong training option; the message names it and says how to fix it."""


# the shield's true-or-false rules (training keys), and what each does
SHIELD_RULES = {"station_lanes": "keeps robots out of the stations' lane",
                "exit_first": "lets robots out of the stations first at the junctions",
                "station_entry": "makes the stations' entries zones",
                "lane_room": "grants a junction on room in the lane a robot enters",
                "keep_off_stations": "keeps robots' ways off the junctions of stations they are not bound for",
                "arrive_by_entry": "keeps robots bound for a pick-up off its exit junction"}


@dataclass
class TrainConfig:
    # what to train, where
    algo: str = "ddqn"
    layout: str = "paper"
    robots: int = 8
    robots_max: int = 0               # 0: every episode has `robots`; else training episodes draw their
                                      # fleet from robots..robots_max (log-uniform), validation keeps `robots`
    fleet_draw: str = "episodes"      # with robots_max: episodes (each fleet size, by ratio, in as many episodes)
                                      # or transitions (each in about as many transitions: fewer large fleets)
    random_floors: int = 0            # N > 0: training episodes also run on N floors drawn at random
                                      # (networks/random_floor.py) from seeds of their own; validation keeps `layout`
    random_floor_share: float = 0.5   # the share of training episodes on those floors (the rest on `layout`)
    episodes: int = 200
    seed: int = 0
    init_policy: str = ""             # start from this trained policy (.pt of the same learner) instead of random
                                      # weights: fine-tuning, e.g. an 8-robot policy on dense fleets or another floor
    # environment (see sumo_env.env.AGVFleetEnv)
    safety: str = "none"
    # the shield's rules (sumo_env.env.SHIELD_DEFAULTS); one not given is the shield's default under
    # safety=shield and off without it, and the config then holds what it became
    zone_order: str | None = None     # a junction's queue: arrival (first come, first served) or slack (least
                                      # slack to the deadline first; sumo_env/zones.py); the shield's: slack
    station_lanes: bool | None = None  # keep robots that do not dock at a station out of its lane
                                       # (sumo_env/station_lanes.py); the shield's: true
    exit_first: bool | None = None    # a robot just served at a station goes first at the junction at its
                                      # aisle's end (sumo_env/zones.py); the shield's: true
    station_entry: bool | None = None  # a robot docks only when it holds its station's entry, one robot at a
                                       # time, into a free bay (sumo_env/station_entry.py); the shield's: false
    lane_room: bool | None = None     # a junction is granted on room in the exit's lane the robot crosses
                                      # into, not in the whole aisle (sumo_env/zones.py); the shield's: true
    arrive_by_entry: bool | None = None    # robots bound for a pick-up keep off its exit junction (floor.Routes);
                                           # the shield's: false
    keep_off_stations: bool | None = None  # robots' ways keep off the junctions of the stations they are not
                                           # bound for (sumo_env/floor.py, Routes); the shield's: false
    reward: str = "shaped"
    obstacles: str = "fixed"
    allocator: str = "optimal"
    occupancy_patch: int = 0          # cells per side of the local occupancy grid; 0 = off
    route_actions: str = "compass"    # compass: the route action names the exit's way (N, E, S, W); ranked: its
                                      # rank by the way on to the target (0 the shortest; sumo_env/actions.py);
                                      # shortest: ranked's observation, but robots keep to their shortest ways;
                                      # balanced: ranked, but equally short ways least full first;
                                      # shortest-balanced: balanced's observation, robots keep to its rank 0
    junction_windows: bool = False    # two more observation features: when the junction ahead is clear of
                                      # robots from other aisles, and the slack to the next (observation.py)
    exit_traffic: bool = False        # eight more observation features: how full each aisle leaving the
                                      # coming junction is, and the share standing in it (observation.py)
    leg_ahead: bool = False           # one more observation feature: the way on from the current target to
                                      # the task's last station (K -> M while bound for K), which the
                                      # shaped reward's progress pays for (observation.py)
    lane_ahead: bool = False          # two more observation features: the nearest robot ahead on the
                                      # robot's own line of travel, its distance and closing speed (observation.py)
    exit_room: bool = False           # four more observation features: the free length at the start of the
                                      # lane each exit of the coming junction would take the robot into (observation.py)
    junction_tie: bool = False        # one more observation feature (needs junction_windows): on a tie at the
                                      # coming junction, whether the fixed convention lets this robot go first (observation.py)
    fleet_density: bool = False       # one more observation feature: the robots on the floor per 100 m of its
                                      # lanes, so that one Q can tell fleet sizes apart (observation.py)
    collision_penalty: float = -20.0  # the shaped reward's event for a collision (sumo_env/rewards.py)
    near_robot_weight: float = 1.0    # the shaped reward's weight on its near-robot penalty (0: off)
    lifelong: bool = False            # train and validate in shifts (one order after another, sumo_env's
                                      # lifelong=True) instead of one task per robot; validation then scores
                                      # deliveries an hour
    demand: str = "saturated"         # lifelong orders: saturated (one always waiting) or stream (a Poisson stream)
    shift: float = 1800.0             # s, the length of a lifelong episode
    eval_shift: float = 0.0           # s: validate one-task training in saturated shifts this long instead
                                      # (0: validate as trained); best_policy.pt then keeps the most deliveries
                                      # an hour, not a success that ties at 1.00 once every task is delivered
    # learner
    gamma: float = 0.99
    n_step: int = 3                   # n-step returns, as in Ape-X
    batch_size: int = 120
    lr: float = 0.001
    lr_decay: float = 1.0             # the learning rate falls linearly to lr x lr_decay by the run's last episode
                                      # (1: constant), so that late updates move the policy less
    optimizer: str = "rmsprop"        # rmsprop (the paper) or adam
    optimizer_eps: float = 0.01       # RMSprop's floor on the gradient scale (as in Mnih et al. 2015)
    tau: float = 0.01                 # soft target update per learner step
    target_update: str = "soft"       # soft, or hard (copy every `target_period` steps)
    target_period: int = 1000
    hidden: list = field(default_factory=lambda: [128, 128])
    encoder: str = "mlp"              # mlp, or conv (needs occupancy_patch > 0)
    q_head: str = "factored"          # factored (dueling over speed, lane, route) or joint
    grad_clip: float = 10.0
    huber_delta: float = 1.0
    compile: bool = False             # DQN family: the gradient as one torch.compile graph, ~1.6x the updates a
                                      # second on the CPU after some seconds of compiling (agents/learners/compiled.py)
    # replay
    replay: str = "prioritized"       # prioritized or uniform
    replay_capacity: int = 200_000
    replay_shards: int = 0            # 0: one per worker (Ray); ignored with workers 0
    alpha: float = 0.6
    beta_start: float = 0.4           # importance-sampling exponent, annealed to 1
    learning_starts: int = 2_000      # transitions stored before the first update
    updates_per_step: float = 0.5     # learner updates per environment step (all robots)
    # exploration
    exploration: str = "auto"         # auto: linear with one worker, apex with several
    explore_start: float = 1.0        # epsilon (DQN family) or action-noise std (DDPG/TD3)
    explore_final: float = 0.02
    explore_episodes: int = 20        # linear schedule length
    explore_repeat: float = 1.0       # DQN family: a random action is held for about this many steps on average
                                      # (temporally extended epsilon-greedy); 1 = plain epsilon-greedy
    explore_teacher: str = "random"   # DQN family, what epsilon takes: a random action, or the yielding
                                      # rule's on the same observation (agents/controllers/rules.py)
    teacher_margin: float = 0.0       # DQN family: weight of DQfD's large-margin loss towards the yielding
                                      # rule's action on every replayed state (agents/learners/dqn.py); 0: off
    apex_base: float = 0.4            # Ape-X: eps_i = base^(1 + 7 i / (N - 1))
    # DDPG / TD3
    actor_lr: float = 0.0003
    policy_delay: int = 2             # TD3
    target_noise: float = 0.2         # TD3 target policy smoothing
    noise_clip: float = 0.5
    # distribution
    workers: int = 0                  # 0: everything in this process, no Ray
    ray_address: str = ""
    sync_every: int = 200             # environment steps between weight pulls
    collect_steps: int = 100          # environment steps per worker call
    # operations
    eval_every: int = 20              # episodes between greedy evaluations (0: never)
    eval_episodes: int = 5
    eval_robots: int = 0              # robots of a validation episode (0: robots); a fleet that a policy
                                      # does not deliver whole, so that best_policy.pt tells episodes apart
    target_success: float = 0.0       # stop once a greedy evaluation reaches this success rate (0: never)
    checkpoint_every: int = 20        # episodes between checkpoints
    tensorboard: bool = False
    torch_threads: int = 1
    device: str = "auto"              # the learner's torch device: auto (a GPU if torch sees one), cpu or cuda

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


CHOICES = {
    "algo": ALGOS, "safety": ("none", "shield", "sumo"), "reward": ("paper", "shaped"),
    "obstacles": ("fixed", "random"), "allocator": ("optimal", "nearest"),
    "optimizer": ("rmsprop", "adam"), "target_update": ("soft", "hard"), "encoder": ("mlp", "conv"), "route_actions": ROUTE_ACTIONS, "zone_order": ZONE_ORDERS, "explore_teacher": ("random", "yielding"), "q_head": ("factored", "joint"),
    "demand": ("saturated", "stream"), "fleet_draw": ("episodes", "transitions"),
    "replay": ("prioritized", "uniform"), "exploration": ("auto", "linear", "apex"),
    "device": ("auto", "cpu", "cuda"),
}
# (low, high) inclusive bounds; None = unbounded
BOUNDS = {
    "robots": (1, None), "robots_max": (0, None), "random_floors": (0, 1000), "random_floor_share": (0.0, 1.0), "episodes": (1, None), "seed": (0, 2**31 - 1), "occupancy_patch": (0, 64),
    "gamma": (1e-6, 1.0), "n_step": (1, 100), "batch_size": (1, None), "lr": (1e-8, 1.0), "lr_decay": (1e-6, 1.0), "optimizer_eps": (1e-12, 1.0), "tau": (1e-6, 1.0),
    "target_period": (1, None), "grad_clip": (0.0, None), "huber_delta": (1e-6, None),
    "replay_capacity": (1, None), "replay_shards": (0, 256), "alpha": (0.0, 1.0), "beta_start": (0.0, 1.0),
    "learning_starts": (0, None), "updates_per_step": (0.0, 64.0), "explore_start": (0.0, 1.0),
    "explore_final": (0.0, 1.0), "explore_episodes": (1, None), "explore_repeat": (1.0, 100.0), "teacher_margin": (0.0, None), "apex_base": (1e-6, 1.0),
    "collision_penalty": (None, 0.0), "near_robot_weight": (0.0, None), "shift": (60.0, None), "eval_shift": (0.0, None),
    "actor_lr": (1e-8, 1.0), "policy_delay": (1, None), "target_noise": (0.0, 2.0), "noise_clip": (0.0, 2.0),
    "workers": (0, 256), "sync_every": (1, None), "collect_steps": (1, None), "eval_every": (0, None),
    "eval_episodes": (1, None), "eval_robots": (0, None), "target_success": (0.0, 1.0), "checkpoint_every": (1, None), "torch_threads": (1, 256),
}
FIELDS = {f.name: f for f in dataclasses.fields(TrainConfig)}


def _coerce(key: str, value, default):
    """`value` as the type of `default`; strings from the command line are parsed as YAML."""
    if isinstance(value, str) and not isinstance(default, str):
        try:
            value = yaml.safe_load(value)
        except yaml.YAMLError:
            raise ConfigError(f"{key}={value!r} is not a valid value; give a {type(default).__name__}") from None
    kind = type(default)
    if kind is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{key}={value!r} must be true or false")
        return value
    if kind is int:
        if isinstance(value, bool) or not (isinstance(value, int) or (isinstance(value, float) and value.is_integer())):
            raise ConfigError(f"{key}={value!r} must be a whole number")
        return int(value)
    if kind is float:
        if isinstance(value, str):   # YAML 1.1 reads 1e-8 (no dot) as text
            try:
                value = float(value)
            except ValueError:
                pass
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value != value:
            raise ConfigError(f"{key}={value!r} must be a number")
        return float(value)
    if kind is list:
        if (not isinstance(value, list) or not value
                or not all(isinstance(v, int) and not isinstance(v, bool) and 1 <= v <= 65536 for v in value)):
            raise ConfigError(f"{key}={value!r} must be a list of layer widths, e.g. [256, 256]")
        return list(value)
    if value is None:
        value = ""
    if not isinstance(value, str):
        raise ConfigError(f"{key}={value!r} must be text")
    return value


def _check(cfg: TrainConfig) -> TrainConfig:
    for key, allowed in CHOICES.items():
        if getattr(cfg, key) not in allowed:
            raise ConfigError(f"{key}={getattr(cfg, key)!r} is unknown; use one of {', '.join(allowed)}")
    for key, (low, high) in BOUNDS.items():
        v = getattr(cfg, key)
        if (low is not None and v < low) or (high is not None and v > high):
            span = (f"at least {low}" if high is None else f"at most {high}" if low is None
                    else f"between {low} and {high}")
            raise ConfigError(f"{key}={v!r} is out of range; use a value {span}")
    if cfg.junction_tie and not cfg.junction_windows:
        raise ConfigError("junction_tie=true reads the junction's windows (who still holds it for the robot): "
                          "set junction_windows=true too")
    if cfg.robots_max and cfg.robots_max < cfg.robots:
        raise ConfigError(f"robots_max={cfg.robots_max} is below robots={cfg.robots}; give the largest fleet "
                          "to train with, or 0 for a fixed fleet")
    if cfg.fleet_draw != "episodes" and not cfg.robots_max:
        raise ConfigError(f"fleet_draw={cfg.fleet_draw} says how training episodes draw their fleet from a range, "
                          "which robots_max=0 does not give; set robots_max or drop fleet_draw")
    if cfg.zone_order != "arrival" and cfg.safety != "shield":
        raise ConfigError(f"zone_order={cfg.zone_order} orders the queues of the shield's junctions, which "
                          f"safety={cfg.safety} has none; use safety=shield or zone_order=arrival")
    for key, what in SHIELD_RULES.items():
        if getattr(cfg, key) and cfg.safety != "shield":
            raise ConfigError(f"{key}=true {what} under the shield, which safety={cfg.safety} has not; "
                              f"use safety=shield or {key}=false")
    if cfg.reward == "paper" and cfg.near_robot_weight != 1.0:
        raise ConfigError(f"near_robot_weight={cfg.near_robot_weight} weighs a term of the shaped reward; "
                          "use reward=shaped or drop near_robot_weight")
    if cfg.eval_shift and cfg.eval_shift < 60:
        raise ConfigError(f"eval_shift={cfg.eval_shift} is too short for a shift; give at least 60 s, or 0 to "
                          "validate as trained")
    if cfg.eval_shift and cfg.lifelong:
        raise ConfigError(f"eval_shift={cfg.eval_shift} validates one-task training in shifts, but lifelong=true "
                          f"already validates in shifts of shift={cfg.shift} s; drop eval_shift")
    if cfg.eval_shift and cfg.target_success:
        raise ConfigError(f"target_success={cfg.target_success} is a one-task success rate, but eval_shift "
                          "validates deliveries an hour; drop target_success or eval_shift")
    if cfg.lifelong and cfg.target_success:
        raise ConfigError(f"target_success={cfg.target_success} is a one-task success rate, but lifelong=true "
                          "validates deliveries an hour; drop target_success or lifelong")
    if cfg.explore_repeat > 1 and cfg.algo not in DISCRETE_ALGOS:
        raise ConfigError(f"explore_repeat={cfg.explore_repeat} holds random discrete actions, but {cfg.algo} "
                          "explores with action noise; use explore_repeat=1 or algo ddqn/dqn")
    for key, taught in (("explore_teacher", cfg.explore_teacher != "random"), ("teacher_margin", cfg.teacher_margin > 0)):
        if not taught:
            continue
        needs = [f"{k}=true" for k in ("junction_windows", "lane_ahead", "exit_room") if not getattr(cfg, k)]
        if cfg.route_actions != "compass":
            needs.append("route_actions=compass")
        if key == "explore_teacher" and cfg.explore_repeat > 1:
            needs.append("explore_repeat=1")
        if key == "teacher_margin" and cfg.compile:
            needs.append("compile=false")
        if cfg.algo not in DISCRETE_ALGOS or needs:
            raise ConfigError(f"{key}={getattr(cfg, key)} uses the yielding rule's discrete actions on what it "
                              f"observes: it needs algo ddqn/dqn{' and ' + ', '.join(needs) if needs else ''}")
    if cfg.encoder == "conv" and cfg.occupancy_patch == 0:
        raise ConfigError("encoder='conv' needs the occupancy grid; set occupancy_patch to an odd size such as 9")
    if cfg.occupancy_patch and cfg.occupancy_patch % 2 == 0:
        raise ConfigError(f"occupancy_patch={cfg.occupancy_patch} must be odd so the robot sits in the middle cell")
    if cfg.device == "cuda" and not _cuda_available():
        raise ConfigError("device='cuda' but torch sees no GPU (the pinned torch is a CPU build); "
                          "use device=auto or cpu")
    if cfg.compile and cfg.algo not in DISCRETE_ALGOS:
        raise ConfigError(f"compile=true compiles the DQN family's update, not {cfg.algo}'s; "
                          "use compile=false or algo ddqn/dqn")
    if cfg.compile and _on_the_cpu(cfg) and not _cpp_compiler():
        raise ConfigError("compile=true needs a C++ compiler on the PATH for torch.compile on the CPU "
                          "(g++ or clang++, or CXX); install one or set compile=false")
    if cfg.algo in DISCRETE_ALGOS and cfg.explore_final > cfg.explore_start:
        raise ConfigError("explore_final is above explore_start; exploration should decrease")
    return cfg


def _on_the_cpu(cfg: TrainConfig) -> bool:
    from agents.learners.dqn import resolve_device
    return resolve_device(cfg.device).type == "cpu"


def _cpp_compiler():
    from agents.learners.compiled import cpp_compiler
    return cpp_compiler()


def _cuda_available() -> bool:
    import torch
    return torch.cuda.is_available()


def algo_defaults(algo: str) -> dict:
    """Per-algorithm defaults that differ from the DQN family's (the classic ones of each)."""
    if algo == "dqn":  # the plain DQN of Mnih et al.: uniform replay, periodic hard copy
        return {"replay": "uniform", "target_update": "hard"}
    if algo in ("ddpg", "td3"):  # Gaussian action noise instead of epsilon, Adam as usual
        return {"explore_start": 0.5, "explore_final": 0.1, "optimizer": "adam", "replay": "uniform"}
    return {}


def read_config_file(path) -> dict:
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"config file {path} does not exist; check the path")
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ConfigError(f"config file {path} is not valid YAML ({first}); fix the syntax") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"config file {path} must be a mapping of key: value lines")
    return data


def make_config(file_values: dict | None = None, overrides: dict | None = None) -> TrainConfig:
    """Defaults, then the algorithm's own defaults, then the file, then the overrides."""
    merged: dict = {}
    for source in (file_values or {}, overrides or {}):
        for key, value in source.items():
            if key not in FIELDS:
                close = [k for k in FIELDS if k.startswith(str(key)[:3])]
                hint = f"; did you mean {close[0]}?" if close else "; see agents/training/config.py for the keys"
                raise ConfigError(f"unknown config key {key!r}{hint}")
            merged[key] = value
    algo = merged.get("algo", TrainConfig.algo)
    if algo not in ALGOS:
        raise ConfigError(f"algo={algo!r} is unknown; use one of {', '.join(ALGOS)}")
    values = {**algo_defaults(algo), **merged}
    cfg = TrainConfig()
    for key, value in values.items():
        if key in SHIELD_DEFAULTS and value is None:
            continue   # the shield's default, as when not given
        setattr(cfg, key, _coerce(key, value, _default(key)))
    return _check(_resolve_shield_rules(cfg))


def _default(key: str):
    """The default of `key`, whose type a given value is coerced to (a shield rule's: the shield's)."""
    if key in SHIELD_DEFAULTS:
        return SHIELD_DEFAULTS[key]
    f = FIELDS[key]
    return f.default if f.default is not dataclasses.MISSING else f.default_factory()


def _resolve_shield_rules(cfg: TrainConfig) -> TrainConfig:
    """The shield's rules not given: its defaults under the shield, off without it."""
    rules = SHIELD_DEFAULTS if cfg.safety == "shield" else SHIELD_OFF
    for key, value in rules.items():
        if getattr(cfg, key) is None:
            setattr(cfg, key, value)
    return cfg


def parse_sets(items) -> dict:
    """`--set KEY=VALUE` flags as a dict of overrides (values still strings, parsed later)."""
    overrides = {}
    for item in items:
        if "=" not in item:
            raise ConfigError(f"--set {item!r} needs the form KEY=VALUE, e.g. --set lr=0.0005")
        key, value = item.split("=", 1)
        overrides[key.strip()] = value
    return overrides


def save_config(cfg: TrainConfig, path):
    Path(path).write_text(yaml.safe_dump(cfg.to_dict(), sort_keys=False), encoding="utf-8")


def validation_options(cfg) -> dict:
    """The environment options validation adds to training's: with eval_shift, saturated
    shifts of that length (one order always waiting); with eval_robots, that fleet."""
    options = dict(lifelong=True, demand="saturated", max_time=cfg.eval_shift) if cfg.eval_shift else {}
    if cfg.eval_robots:
        options["num_robots"] = cfg.eval_robots
    return options


def validates_shifts(cfg) -> bool:
    """Whether validation runs shifts and so scores deliveries an hour, not one-task success."""
    return cfg.lifelong or cfg.eval_shift > 0


def validation_shift(cfg) -> float:
    """The length in seconds of a validation shift (that of training's with lifelong=true)."""
    return cfg.eval_shift or cfg.shift


def make_env(cfg, **overrides):
    """The environment a config trains in; `overrides` are environment options on top."""
    options = dict(layout=cfg.layout, num_robots=cfg.robots, safety=cfg.safety, reward=cfg.reward,
                   zone_order=cfg.zone_order, station_lanes=cfg.station_lanes, exit_first=cfg.exit_first,
                   station_entry=cfg.station_entry, lane_room=cfg.lane_room,
                   keep_off_stations=cfg.keep_off_stations, arrive_by_entry=cfg.arrive_by_entry,
                   obstacles=cfg.obstacles, allocator=cfg.allocator,
                   action_type=action_type(cfg.algo), occupancy_patch=cfg.occupancy_patch,
                   route_actions=cfg.route_actions, junction_windows=cfg.junction_windows,
                   exit_traffic=cfg.exit_traffic, leg_ahead=cfg.leg_ahead, lane_ahead=cfg.lane_ahead,
                   exit_room=cfg.exit_room, junction_tie=cfg.junction_tie, fleet_density=cfg.fleet_density,
                   collision_penalty=cfg.collision_penalty, near_robot_weight=cfg.near_robot_weight)
    if cfg.lifelong:
        options.update(lifelong=True, demand=cfg.demand, max_time=cfg.shift)
    if overrides.get("safety", cfg.safety) != cfg.safety:
        # a controller run under another safety than the config's (tracking beside a policy trained
        # without the shield, say) keeps that safety's own rules: the shield's defaults, or none
        options.update(dict.fromkeys(SHIELD_DEFAULTS))
    options.update(overrides)
    return sumo_env.parallel_env(**options)
