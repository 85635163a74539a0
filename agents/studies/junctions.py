"""Why robots under SUMO's own right of way meet inside junctions: tracking (safety="sumo",
the shield before zone control, fixed obstacles) on network variants, with SUMO's own collision output classified.

Each setting is a network variant (networks.build.NetOptions: connections, turn rounds,
netconvert options, vType junction-model attributes), a step length, or extra SUMO options.
Every episode runs in its own process (libsumo: one simulation per process); the networks
are built once per setting into a temporary folder, never into networks/built/.

A SUMO collision is counted once per pair of vehicles (SUMO reports a pair again every
step the two still overlap), by its SUMO type (junction, collision = rear-end on a lane,
frontal, side...). A junction collision is further classed by the two links (connections)
the robots were on: "same approach" (both came in on the same aisle edge), "turn-round"
(one of them was turning round), "same exit" (both leave onto the same aisle), "crossing"
(two approaches whose paths cross), "off-link" (the victim was not on an internal lane).
"""
from __future__ import annotations

import os
import tempfile
import time
import xml.etree.ElementTree as ET
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
import multiprocessing

import numpy as np
import pandas as pd
import yaml

from networks.build import NetOptions, build_network, read_net
from networks.layout import load_layout

LAYOUTS = Path(__file__).resolve().parents[2] / "networks" / "layouts"
FIRST_SEED = 2_000_000_000


@dataclass(frozen=True)
class Setting:
    """One candidate: a network variant, a step length, extra SUMO options."""
    name: str
    options: NetOptions = NetOptions()
    step_length: float = 1.0
    sumo_args: tuple = ()
    note: str = ""


TODAY = NetOptions(connections="all", turnarounds="all", radius=0.5)  # the network as built today
SETTINGS = {s.name: s for s in [
    Setting("today", TODAY, note="today's network: every lane to every turn, same lane index, turn rounds everywhere"),
    Setting("step0.5", TODAY, step_length=0.5, note="half-second steps"),
    Setting("step0.25", TODAY, step_length=0.25, note="quarter-second steps"),
    Setting("no-turnround", replace(TODAY, turnarounds="none"), note="no turn rounds at any junction"),
    Setting("lanes", replace(TODAY, connections="lanes"),
            note="right lane: right + straight, left lane: left + straight + turn round"),
    Setting("timegap2", replace(TODAY, vtype=(("jmTimegapMinor", "2"),)), note="vType jmTimegapMinor 2 s (default 1)"),
    Setting("radius2", replace(TODAY, radius=2.0), note="junction corner radius 2 m (today 0.5 m)"),
    Setting("internal-detail", replace(TODAY, netconvert=(("--junctions.internal-link-detail", "20"),)),
            note="netconvert --junctions.internal-link-detail 20 (default 5)"),
]}


@dataclass(frozen=True)
class Floor:
    """A bundled layout, or a variant of it with `lanes` lanes per direction."""
    name: str
    base: str = "paper"
    lanes: int | None = None


FLOORS = {"paper": Floor("paper"), "paper-1lane": Floor("paper-1lane", lanes=1)}


def floor_file(floor: Floor, folder: Path) -> Path:
    """The layout file of a floor: a bundled one, or a YAML variant written into `folder`."""
    src = LAYOUTS / f"{floor.base}.yaml"
    if floor.lanes is None:
        return src
    data = yaml.safe_load(src.read_text())
    data["name"] = floor.name.replace("-", "_")
    data["description"] = f"{data.get('description', floor.base)}, {floor.lanes} lane(s) each way"
    data["aisles"]["lanes"] = floor.lanes
    path = folder / f"{floor.name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def net_folder(setting: Setting, folder: Path) -> Path:
    return folder / "nets" / setting.name


# ---------------------------------------------------------------------- one episode
def episode(setting: Setting, layout_file: str, robots: int, seed: int, folder: str) -> dict:
    """One tracking episode under the shield on `setting`'s network; counts and classes."""
    import sumo_env
    import sumo_env.env as env_module
    import sumo_env.simulation as simulation
    from agents.controllers.episode import run_episode
    from agents.controllers.rules import TrackingController

    folder = Path(folder)
    env_module.build_network = partial(build_network, out_dir=net_folder(setting, folder), options=setting.options)
    if setting.sumo_args:
        plain = simulation.Simulation.args
        simulation.Simulation.args = lambda self, s: plain(self, s) + [str(a) for a in setting.sumo_args]
    out = folder / f"collisions-{os.getpid()}-{setting.name}-{robots}-{seed}.xml"
    env = sumo_env.parallel_env(layout=layout_file, num_robots=robots, seed=0, safety="sumo",
                                step_length=setting.step_length, collision_output=str(out))
    try:
        start = time.perf_counter()
        records = run_episode(env, TrackingController(), seed)
        wall = time.perf_counter() - start
        sim_time = env.time
    finally:
        env.close()
    row = {"setting": setting.name, "robots": robots, "seed": seed, "wall_s": wall, "sim_s": sim_time,
           "success": float(records["success"].mean()), "collided": int(records["collision"].sum()),
           "timed_out": int(records["timed_out"].sum())}
    row.update(classify(out, env.floor.built.net_file))
    out.unlink(missing_ok=True)
    return row


# ---------------------------------------------------------------------- collision classes
_LINKS: dict = {}


def links_of(net_file: Path) -> tuple[dict, dict]:
    """Internal lane id -> (from edge, to edge, from lane, dir) of the connection it belongs
    to, and junction id -> its internal lanes' shapes."""
    key = str(net_file)
    if key not in _LINKS:
        net = read_net(net_file, with_internal=True)
        link, shapes = {}, {}
        conns = list(ET.parse(net_file).getroot().iter("connection"))
        for c in conns:  # aisle -> aisle, via the first internal lane
            if not c.get("from").startswith(":") and c.get("via"):
                link[c.get("via")] = (c.get("from"), c.get("to"), int(c.get("fromLane")), c.get("dir"))
        for c in conns:  # internal -> aisle via the second part of a split internal lane
            src = f'{c.get("from")}_{c.get("fromLane")}'
            if c.get("from").startswith(":") and c.get("via") and src in link:
                link[c.get("via")] = link[src]
        for lane_id in link:
            node = lane_id[1:].rsplit("_", 2)[0]
            shapes.setdefault(node, []).append((lane_id, np.array(net.getLane(lane_id).getShape())))
        _LINKS[key] = link, shapes
    return _LINKS[key]


def _distance(point: np.ndarray, shape: np.ndarray) -> float:
    a, b = shape[:-1], shape[1:]
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", point - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-12), 0, 1)
    return float(np.min(np.hypot(*(a + t[:, None] * ab - point).T)))


def victim_lane(shapes: list, front: np.ndarray, back: np.ndarray, not_lane: str) -> str:
    """The internal lane of the junction nearest to the victim's front and back (within
    0.3 m), other than the collider's own lane unless nothing else fits."""
    best = sorted((_distance(front, s) + _distance(back, s), lane) for lane, s in shapes)
    near = [lane for d, lane in best if d < 0.3]
    return next((lane for lane in near if lane != not_lane), near[0] if near else "")


def _heading(edge: str) -> tuple[int, int]:
    a, b = (tuple(int(v) for v in n[1:].split("y")) for n in edge.split("-"))
    return b[0] - a[0], b[1] - a[1]


def pair_detail(a, b) -> str:
    """The two links as turn + lane index (r0 = right turn from lane 0) and how their
    approaches stand: opposite, adjacent (perpendicular) or the same."""
    if a is None or b is None:
        return "off-link"
    (ax, ay), (bx, by) = _heading(a[0]), _heading(b[0])
    rel = "same" if (ax, ay) == (bx, by) else "opposite" if (ax, ay) == (-bx, -by) else "adjacent"
    one, two = sorted([f"{a[3]}{a[2]}", f"{b[3]}{b[2]}"])
    return f"{one}/{two} {rel}"


def pair_class(a, b) -> str:
    if b is None:
        return "off-link"
    if "t" in (a[3], b[3]):
        return "turn-round"
    if a[0] == b[0]:
        return "same approach"
    if a[1] == b[1]:
        return "same exit"
    return "crossing"


CLASSES = ("same approach", "turn-round", "same exit", "crossing", "off-link")


def classify(collision_file: Path, net_file: Path) -> dict:
    """Distinct colliding pairs by SUMO type, junction ones by the class of their links."""
    counts: dict = {}
    if not collision_file.exists():
        return counts
    link, shapes = links_of(net_file)
    seen = set()
    for c in ET.parse(collision_file).getroot().iter("collision"):
        pair = frozenset((c.get("collider"), c.get("victim")))
        if pair in seen:
            continue
        seen.add(pair)
        kind = c.get("type")
        counts[kind] = counts.get(kind, 0) + 1
        if kind != "junction" or not c.get("victimFront"):
            continue
        lane = c.get("lane")
        node = lane[1:].rsplit("_", 2)[0]
        pts = [np.array([float(v) for v in c.get(k).split(",")]) for k in ("victimFront", "victimBack")]
        other = victim_lane(shapes.get(node, []), *pts, not_lane=lane)
        cls = pair_class(link.get(lane), link.get(other) if other else None)
        counts[cls] = counts.get(cls, 0) + 1
        detail = pair_detail(link.get(lane), link.get(other) if other else None)
        counts["pairs"] = (counts.get("pairs", "") + ";" if counts.get("pairs") else "") + detail
        if float(c.get("victimSpeed", 1)) < 0.05:
            counts["victim stopped"] = counts.get("victim stopped", 0) + 1
    return counts


# ---------------------------------------------------------------------- the study
def jobs(settings, robots, seeds, one_lane_robots, one_lane_seeds):
    for s in settings:
        for n in robots:
            for k in range(seeds):
                yield s, "paper", n, FIRST_SEED + k
        for n in one_lane_robots:
            for k in range(one_lane_seeds):
                yield s, "paper-1lane", n, FIRST_SEED + k


def run(settings: list[str], robots=(20, 40, 80, 160), seeds: int = 3, one_lane_robots=(24,),
        one_lane_seeds: int = 3, workers: int = 2, progress=print) -> pd.DataFrame:
    """Every episode of the study; one row each."""
    unknown = [s for s in settings if s not in SETTINGS]
    if unknown:
        raise KeyError(f"unknown setting(s) {unknown}; choose from {list(SETTINGS)}")
    rows = []
    with tempfile.TemporaryDirectory(prefix="junctions-") as tmp:
        tmp = Path(tmp)
        files = {name: str(floor_file(f, tmp)) for name, f in FLOORS.items()}
        todo = list(jobs([SETTINGS[s] for s in settings], robots, seeds, one_lane_robots, one_lane_seeds))
        for s in {j[0] for j in todo}:  # build each variant once, before the pool
            for f in {j[1] for j in todo}:
                build_network(load_layout(files[f]), out_dir=net_folder(s, tmp), options=s.options)
        todo.sort(key=lambda j: -j[2] / j[0].step_length)  # longest first
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
            futures = [(j, pool.submit(episode, j[0], files[j[1]], j[2], j[3], str(tmp))) for j in todo]
            for (s, f, n, seed), fut in futures:
                row = fut.result()
                row["floor"] = f
                rows.append(row)
                if progress:
                    progress(f"  {s.name:>22} {f:>12} {n:4d} robots seed {seed}: collided {row['collided']}, "
                             f"junction {row.get('junction', 0)}, success {row['success']:.2f}, {row['wall_s']:.1f} s")
    return pd.DataFrame(rows).fillna(0)


def table(episodes: pd.DataFrame) -> pd.DataFrame:
    """Means per episode for each setting, floor and fleet size."""
    kinds = [k for k in ("junction", "collision", "frontal", "side", "swap") if k in episodes]
    kinds += [k for k in episodes.columns if k not in kinds and k not in CLASSES and k not in (
        "setting", "robots", "seed", "wall_s", "sim_s", "success", "collided", "timed_out", "floor", "victim stopped", "pairs")]
    cls = [k for k in (*CLASSES, "victim stopped") if k in episodes]
    cols = ["collided", *kinds, *cls, "success", "timed_out", "wall_s"]
    g = episodes.groupby(["setting", "floor", "robots"], sort=False)
    out = g[cols].mean()
    out.insert(0, "episodes", g.size())
    order = {s: i for i, s in enumerate(SETTINGS)}
    out = out.reset_index().sort_values(["floor", "robots", "setting"], key=lambda c: c.map(order) if c.name == "setting" else c)
    return out.rename(columns={"collision": "rear-end", "collided": "robots collided"})


def pair_counts(episodes: pd.DataFrame) -> pd.DataFrame:
    """Junction collisions per setting and floor by the pair of links (pair_detail)."""
    rows = [(r.setting, r.floor, p) for r in episodes.itertuples()
            for p in (str(r.pairs).split(";") if "pairs" in episodes and r.pairs not in (0, "0", "") else [])]
    if not rows:
        return pd.DataFrame(columns=["setting", "floor", "pair", "count"])
    df = pd.DataFrame(rows, columns=["setting", "floor", "pair"])
    return df.value_counts().rename("count").reset_index()
