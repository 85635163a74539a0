"""Factory floor layouts: a small YAML format a person writes by hand, validated strictly.

A layout is a grid of aisle junctions (nodes) named by column and row, ``[c, r]`` with
``[0, 0]`` at the bottom left. Everything on the floor stands on an *aisle*, written as the
two neighbouring nodes it joins, ``[[c1, r1], [c2, r2]]``. For pick-up stations, drop-off
stations and robot start places the order matters: the station stands beside the rightmost
lane of the aisle as travelled from the first node to the second. See README.md for the
whole format and `layouts/paper.yaml` for an example.

A layout may instead name a SUMO network (``network: plant.net.xml``, drawn in netedit or
made by netconvert or netgenerate) and place everything on its edges by id; see
`networks/netlayout.py`.

Every problem found raises :class:`LayoutError` with one line that names the field, the
problem and the fix; nothing is built from an invalid layout.
"""
from __future__ import annotations

import hashlib
import math
from collections import deque
from dataclasses import dataclass, field, replace
from pathlib import Path

import yaml

LAYOUT_DIR = Path(__file__).resolve().parent / "layouts"

Node = tuple[int, int]
Aisle = tuple[Node, Node]  # directed where it matters: from-node, to-node


class LayoutError(ValueError):
    """A layout that cannot be built; the message is one line naming field, problem and fix."""

    def __init__(self, message: str = ""):
        # Keep the one-line promise even when a quoted name or path holds a line break.
        super().__init__("\\n".join(str(message).splitlines()))


@dataclass(frozen=True)
class RobotSpec:
    length: float = 1.0       # m
    width: float = 0.8        # m
    min_gap: float = 1.0      # m, the safe distance d_s kept by the shield
    max_speed: float = 1.0    # m/s (SPEC eq. 6: 0.2 to 1 m/s when moving)
    accel: float = 0.5        # m/s^2
    decel: float = 1.0        # m/s^2


@dataclass(frozen=True)
class Zone:
    name: str
    corner_a: Node
    corner_b: Node
    speed: float              # m/s limit on every aisle inside the rectangle

    def contains(self, node: Node) -> bool:
        (c0, r0), (c1, r1) = self.corner_a, self.corner_b
        return min(c0, c1) <= node[0] <= max(c0, c1) and min(r0, r1) <= node[1] <= max(r0, r1)


@dataclass(frozen=True)
class Spot:
    """A place on a network-backed layout: a SUMO edge id and, optionally, where along it
    (m from the edge's start; the centre of a station, the front of a robot, an obstacle)."""
    edge: str
    pos: float | None = None


@dataclass(frozen=True)
class EdgeZone:
    """A slow zone of a network-backed layout: the edges it covers and their speed limit."""
    name: str
    edges: tuple[str, ...]
    speed: float


@dataclass(frozen=True)
class Layout:
    name: str
    columns: int
    rows: int
    spacing: float
    lanes: int
    lane_width: float
    speed: float
    removed: tuple[Aisle, ...]
    pickups: dict[str, Aisle]
    dropoffs: dict[str, Aisle]
    obstacles: dict[str, Aisle]
    robots: dict[str, Aisle]
    extra_start_spacing: float | None
    station_length: float
    load_time: float
    unload_time: float
    robot: RobotSpec
    zones: tuple[Zone, ...] = ()
    no_turnarounds: tuple[Aisle, ...] = ()  # directed aisles at whose end robots may not turn round (sorted)
    description: str = ""
    source: str = ""                      # file the layout came from
    digest: str = field(default="", compare=False)  # hash of the file(s), for build caching
    network: str = ""                     # network-backed: the SUMO network file (absolute)

    @property
    def is_grid(self) -> bool:
        return not self.network

    def edge_of(self, feature) -> str:
        """SUMO edge id of a feature: a directed grid aisle or a network Spot."""
        return feature.edge if isinstance(feature, Spot) else edge_id(feature)

    @staticmethod
    def pos_of(feature) -> float | None:
        """Where along its edge a feature stands, if the layout says; None: mid-edge."""
        return feature.pos if isinstance(feature, Spot) else None

    def aisles(self) -> list[Aisle]:
        """Every aisle of the grid that exists (each once, lower node first); none on a
        network-backed layout (its Floor lists the edges)."""
        if not self.is_grid:
            return []
        removed = {_undirected(a) for a in self.removed}
        out = []
        for r in range(self.rows):
            for c in range(self.columns):
                for nb in ((c + 1, r), (c, r + 1)):
                    if nb[0] < self.columns and nb[1] < self.rows:
                        a = ((c, r), nb)
                        if a not in removed:
                            out.append(a)
        return out

    def blocked(self) -> set[Aisle]:
        """Aisles an obstacle blocks, undirected."""
        return {_undirected(a) for a in self.obstacles.values()}


def node_id(node: Node) -> str:
    return f"x{node[0]}y{node[1]}"


def edge_id(aisle: Aisle) -> str:
    """SUMO edge id of a directed aisle."""
    return f"{node_id(aisle[0])}-{node_id(aisle[1])}"


def _undirected(a: Aisle) -> Aisle:
    return (min(a), max(a))


# ---------------------------------------------------------------- loading and validation

_TOP_KEYS = {
    "name", "description", "grid", "aisles", "pickups", "dropoffs", "obstacles", "robots",
    "extra_starts", "stations", "robot", "zones",
}
_REQUIRED = ("grid", "pickups", "dropoffs", "robots")
TURNAROUND_SETS = ("all", "stations")   # aisles.no_turnarounds by name instead of a list


def resolve_layout_path(layout: str | Path) -> Path:
    """A bundled layout name ("paper") or a path to a YAML file."""
    p = Path(layout)
    if p.suffix in (".yaml", ".yml"):
        if not p.is_file():
            raise LayoutError(f"layout file {p} does not exist; give a path to a .yaml layout "
                              f"or a bundled name ({', '.join(bundled_layouts())})")
        return p
    bundled = LAYOUT_DIR / f"{layout}.yaml"
    if not bundled.is_file():
        raise LayoutError(f"no bundled layout named {str(layout)!r}; use one of "
                          f"{', '.join(bundled_layouts())} or a path to a .yaml file")
    return bundled


def bundled_layouts() -> list[str]:
    return sorted(p.stem for p in LAYOUT_DIR.glob("*.yaml"))


def load_layout(layout: str | Path) -> Layout:
    """Read and validate a layout file (or bundled name); raise LayoutError on any problem."""
    path = resolve_layout_path(layout)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise LayoutError(f"{path}: not UTF-8 text (bad byte at offset {exc.start}); "
                          f"save the file as UTF-8") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or "cannot be parsed"
        raise LayoutError(f"{path}: not valid YAML{where} ({problem}); fix the syntax there") from None
    lay = parse_layout(data, source=str(path))
    extra = Path(lay.network).read_bytes() if lay.network else b""
    return _with_digest(lay, text, extra)


def _with_digest(lay: Layout, text: str, extra: bytes = b"") -> Layout:
    """The build cache key: the layout text and, network-backed, the network's bytes, so a
    network saved from netedit is rebuilt on the next run."""
    return replace(lay, digest=hashlib.sha256(text.encode() + extra).hexdigest()[:16])


def parse_layout(data, source: str = "<layout>") -> Layout:
    """Validate a layout already read into Python objects."""
    v = _Validator(source)
    if not isinstance(data, dict):
        v.fail("(top level)", f"must be a mapping of keys such as {', '.join(_REQUIRED)}, "
               f"not {type(data).__name__}")
    if "network" in data:
        from networks.netlayout import parse_network_layout
        return parse_network_layout(data, source, v)
    v.keys("(top level)", data, _TOP_KEYS, required=_REQUIRED)

    grid = v.mapping("grid", data["grid"], {"columns", "rows", "spacing"}, required=("columns", "rows"))
    columns = v.integer("grid.columns", grid["columns"], minimum=2, maximum=200)
    rows = v.integer("grid.rows", grid["rows"], minimum=2, maximum=200)
    spacing = v.number("grid.spacing", grid.get("spacing", 28.0), minimum=5.0)
    v.columns, v.rows = columns, rows

    aisles = v.mapping("aisles", data.get("aisles", {}), {"lanes", "lane_width", "speed", "removed", "no_turnarounds"})
    lanes = v.integer("aisles.lanes", aisles.get("lanes", 2), minimum=1, maximum=4)
    lane_width = v.number("aisles.lane_width", aisles.get("lane_width", 1.0), minimum=0.5, maximum=5.0)
    speed = v.number("aisles.speed", aisles.get("speed", 1.0), minimum=0.2, maximum=5.0)
    removed = tuple(v.aisle(f"aisles.removed[{i}]", a)
                    for i, a in enumerate(v.sequence("aisles.removed", aisles.get("removed", []))))
    no_turnarounds = aisles.get("no_turnarounds", [])
    if no_turnarounds not in TURNAROUND_SETS and not isinstance(no_turnarounds, list):
        v.fail("aisles.no_turnarounds", f"is {no_turnarounds!r}; write \"all\", \"stations\" or a list of "
               "junctions [c, r] and aisles [[c1, r1], [c2, r2]]")
    if no_turnarounds not in TURNAROUND_SETS:
        no_turnarounds = tuple(v.aisle(f"aisles.no_turnarounds[{i}]", x) if isinstance(x, list) and x
                               and isinstance(x[0], list) else v.node(f"aisles.no_turnarounds[{i}]", x)
                               for i, x in enumerate(no_turnarounds))

    pickups = v.named_aisles("pickups", data["pickups"], minimum=1)
    dropoffs = v.named_aisles("dropoffs", data["dropoffs"], minimum=1)
    obstacles = v.named_aisles("obstacles", data.get("obstacles") or {}, minimum=0)
    robots = v.named_aisles("robots", data["robots"], minimum=1)

    extra_spacing, (station_length, load_time, unload_time), robot = common_parts(data, v)

    zones = []
    for zname, z in v.mapping("zones", data.get("zones", {}) or {}, None).items():
        z = v.mapping(f"zones.{zname}", z, {"from", "to", "speed"}, required=("from", "to", "speed"))
        zones.append(Zone(str(zname), v.node(f"zones.{zname}.from", z["from"]),
                          v.node(f"zones.{zname}.to", z["to"]),
                          v.number(f"zones.{zname}.speed", z["speed"], minimum=0.2, maximum=5.0)))

    name, description = name_parts(data, source, v)

    lay = Layout(
        name=name, columns=columns, rows=rows, spacing=spacing, lanes=lanes,
        lane_width=lane_width, speed=speed, removed=removed, pickups=pickups,
        dropoffs=dropoffs, obstacles=obstacles, robots=robots,
        extra_start_spacing=extra_spacing, station_length=station_length,
        load_time=load_time, unload_time=unload_time, robot=robot, zones=tuple(zones),
        description=description, source=source,
    )
    lay = replace(lay, no_turnarounds=_no_turnarounds(lay, no_turnarounds, v))
    _check_geometry(lay, v)
    return lay


def _no_turnarounds(lay: Layout, given, v: "_Validator") -> tuple[Aisle, ...]:
    """aisles.no_turnarounds as the directed aisles at whose end a robot may not turn round:
    a junction [c, r] stands for every aisle into it, an aisle [[c1, r1], [c2, r2]] for
    itself (no turning round at [c2, r2] after driving it), "all" for every aisle into a
    junction with two aisles or more and "stations" for every station's aisle (no turning
    round at its end, on the way out). A dead end (a junction of one aisle, where a robot
    can only turn round) listed by name is refused, and so is an aisle that does not exist."""
    near = _neighbours(set(lay.aisles()))
    if given == "all":
        return tuple(sorted((m, n) for n, around in near.items() if len(around) > 1 for m in around))
    if given == "stations":
        stations = (*lay.pickups.values(), *lay.dropoffs.values())
        return tuple(sorted({a for a in stations if len(near.get(a[1], ())) > 1}))
    out = set()
    for i, x in enumerate(given):
        where, at = f"aisles.no_turnarounds[{i}]", x[1] if isinstance(x[0], tuple) else x
        if isinstance(x[0], tuple) and x[0] not in near.get(at, ()):
            v.fail(where, f"aisle {_fmt(x)} is listed in aisles.removed; name an existing aisle")
        if len(near.get(at, ())) < 2:
            v.fail(where, f"junction {list(at)} is a dead end (at most one aisle): robots there can only turn "
                   "round; remove it from the list")
        out |= {x} if isinstance(x[0], tuple) else {(m, at) for m in near[at]}
    return tuple(sorted(out))


def common_parts(data: dict, v: "_Validator"):
    """What grid and network-backed layouts share: extra start spacing, the stations'
    (length, load time, unload time) and the robot."""
    extra = data.get("extra_starts")
    extra_spacing = None
    if extra is not None:
        extra = v.mapping("extra_starts", extra, {"spacing"}, required=("spacing",))
        extra_spacing = v.number("extra_starts.spacing", extra["spacing"], minimum=2.0)

    st = v.mapping("stations", data.get("stations", {}), {"length", "load_time", "unload_time"})
    station_length = v.number("stations.length", st.get("length", 8.0), minimum=1.0)
    load_time = v.number("stations.load_time", st.get("load_time", 10.0), minimum=0.0)
    unload_time = v.number("stations.unload_time", st.get("unload_time", 10.0), minimum=0.0)

    rb = v.mapping("robot", data.get("robot", {}), set(RobotSpec.__dataclass_fields__))
    robot = RobotSpec(**{k: v.number(f"robot.{k}", val, minimum=0.01) for k, val in rb.items()})
    if robot.max_speed < 0.2:
        v.fail("robot.max_speed", "must be at least 0.2 m/s (the slowest moving speed, SPEC eq. 6)")
    return extra_spacing, (station_length, load_time, unload_time), robot


def name_parts(data: dict, source: str, v: "_Validator") -> tuple[str, str]:
    name = data.get("name", Path(source).stem)
    if not isinstance(name, str) or not name.replace("_", "").replace("-", "").isalnum():
        v.fail("name", f"{name!r} must be letters, digits, '-' or '_' (it names the built files)")
    description = data.get("description", "")
    if not isinstance(description, str):
        v.fail("description", "must be text")
    return name, description


def _check_geometry(lay: Layout, v: "_Validator") -> None:
    """Features on existing aisles, not on top of each other, and everything reachable."""
    existing = set(lay.aisles())
    usable = existing - lay.blocked()
    room = lay.spacing - lay.lanes * 2 * lay.lane_width  # rough aisle length left by junctions
    if lay.station_length > room - 2:
        v.fail("stations.length", f"{lay.station_length} m does not fit on an aisle of about "
               f"{room:.1f} m between junctions; use a shorter station or a larger grid.spacing")

    kinds = (("obstacles", lay.obstacles), ("pickups", lay.pickups),
             ("dropoffs", lay.dropoffs), ("robots", lay.robots))
    # An obstacle takes its whole aisle; any other feature takes one direction (one edge).
    obstacle_at: dict[Aisle, str] = {}   # undirected aisle -> obstacle
    seen: dict[Aisle, str] = {}          # directed aisle -> station or robot start
    for kind, named in kinds:
        for name, a in named.items():
            where = f"{kind}.{name}"
            u = _undirected(a)
            if u not in existing:
                v.fail(where, f"aisle {_fmt(a)} is listed in aisles.removed; put it on an existing aisle")
            if kind == "obstacles":
                other = obstacle_at.get(u)
                obstacle_at[u] = where
            else:
                other = obstacle_at.get(u) or seen.get(a)
                seen[a] = where
            if other is not None:
                v.fail(where, f"aisle {_fmt(a)} is already taken by {other}; "
                       f"features may not stand on top of each other, move one")

    # Reachability over aisles; every aisle can be driven both ways and robots may turn
    # round at any junction, so this is connectivity of the undirected grid graph (where
    # aisles.no_turnarounds forbids turning round, _check_directed_reach follows the turns).
    def reach(start: Node, aisles: set[Aisle]) -> set[Node]:
        adj = _neighbours(aisles)
        seen_n, todo = {start}, deque([start])
        while todo:
            n = todo.popleft()
            for m in adj.get(n, ()):
                if m not in seen_n:
                    seen_n.add(m)
                    todo.append(m)
        return seen_n

    def check(src_kind: str, src: dict[str, Aisle], dst_kind: str, dst: dict[str, Aisle]) -> None:
        for sname, sa in src.items():
            with_obs = reach(sa[1], usable) | {sa[1]}
            without = reach(sa[1], existing) | {sa[1]}
            for dname, da in dst.items():
                if da[0] in with_obs:
                    continue
                if da[0] in without:
                    v.fail("obstacles", f"the obstacles cut every path from {src_kind}.{sname} "
                           f"to {dst_kind}.{dname}; move or remove an obstacle")
                v.fail(f"{dst_kind}.{dname}", f"is unreachable from {src_kind}.{sname} "
                       f"(aisles.removed cuts the floor); restore an aisle or move it")

    check("robots", lay.robots, "pickups", lay.pickups)
    check("pickups", lay.pickups, "dropoffs", lay.dropoffs)
    if lay.no_turnarounds:
        _check_directed_reach(lay, existing, usable, v)


def _neighbours(aisles: set[Aisle]) -> dict[Node, list[Node]]:
    """Each junction's neighbours over `aisles` (undirected)."""
    adj: dict[Node, list[Node]] = {}
    for a, b in aisles:
        adj.setdefault(a, []).append(b)
        adj.setdefault(b, []).append(a)
    return adj


def _directed_reach(start: Aisle, aisles: set[Aisle], no_turn: set[Aisle]) -> set[Aisle]:
    """The directed aisles a robot on `start` can drive onto over `aisles` (undirected),
    turning round at the end of no aisle of `no_turn`."""
    adj = _neighbours(aisles)
    seen, todo = {start}, deque([start])
    while todo:
        a, b = todo.popleft()
        for c in adj.get(b, ()):
            if (b, c) not in seen and not (c == a and (a, b) in no_turn):
                seen.add((b, c))
                todo.append((b, c))
    return seen


def _check_directed_reach(lay: Layout, existing: set[Aisle], usable: set[Aisle], v: "_Validator") -> None:
    """With aisles.no_turnarounds a connected floor may still hold ways a robot can drive
    into and never leave: every aisle, both ways, must reach every other (robots may start
    on any of them), and with the obstacles every pick-up must be reachable from every
    robot and drop-off, and every drop-off from every pick-up."""
    no_turn = set(lay.no_turnarounds)
    every = {d for a, b in existing for d in ((a, b), (b, a))}
    first = min(every)
    out = _directed_reach(first, existing, no_turn)
    # the turns allowed are the same driven backwards, so aisle d reaches `first` exactly
    # when the reverse of `first` reaches the reverse of d
    back = {(b, a) for a, b in _directed_reach((first[1], first[0]), existing, no_turn)}
    for d in sorted(every):
        if d not in out:
            v.fail("aisles.no_turnarounds", f"robots on aisle {_fmt(first)} can never reach aisle {_fmt(d)} "
                   "without turning round; allow turning round at a junction between them")
    for d in sorted(every):
        if d not in back:
            v.fail("aisles.no_turnarounds", f"robots on aisle {_fmt(d)} can never reach aisle {_fmt(first)} "
                   "without turning round; allow turning round at a junction between them")
    for src_kind, dst_kind in (("robots", "pickups"), ("dropoffs", "pickups"), ("pickups", "dropoffs")):
        for sname, sa in getattr(lay, src_kind).items():
            seen = _directed_reach(sa, usable, no_turn)
            for dname, da in getattr(lay, dst_kind).items():
                if da not in seen:
                    v.fail("obstacles", f"with aisles.no_turnarounds the obstacles cut every path from "
                           f"{src_kind}.{sname} to {dst_kind}.{dname}; move an obstacle or allow turning "
                           "round near it")


def _fmt(a: Aisle) -> str:
    return f"[[{a[0][0]}, {a[0][1]}], [{a[1][0]}, {a[1][1]}]]"


class _Validator:
    """Type and range checks that raise one-line LayoutErrors naming the field."""

    def __init__(self, source: str):
        self.source = source
        self.columns = self.rows = None

    def fail(self, where: str, problem: str):
        raise LayoutError(f"{self.source}: {where}: {problem}")

    def keys(self, where, d, allowed, required=()):
        for k in d:
            if allowed is not None and k not in allowed:
                self.fail(where if where != "(top level)" else str(k),
                          f"unknown key {k!r}" + (f" in {where}" if where != "(top level)" else "")
                          + f"; allowed keys are {', '.join(sorted(allowed))}")
        for k in required:
            if k not in d:
                self.fail(where, f"missing required key {k!r}; add it")

    def mapping(self, where, d, allowed, required=()):
        if d is None:
            d = {}
        if not isinstance(d, dict):
            self.fail(where, f"must be a mapping of keys, not {type(d).__name__}")
        self.keys(where, d, allowed, required)
        return d

    def sequence(self, where, x):
        if x is None:
            return []
        if not isinstance(x, list):
            self.fail(where, f"must be a list, not {type(x).__name__}")
        return x

    def integer(self, where, x, minimum=None, maximum=None):
        if isinstance(x, bool) or not isinstance(x, int):
            self.fail(where, f"must be a whole number, not {x!r}")
        self._range(where, x, minimum, maximum)
        return x

    def number(self, where, x, minimum=None, maximum=None):
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            self.fail(where, f"must be a number, not {x!r}")
        try:
            finite = math.isfinite(x)
        except OverflowError:       # an int too large for a float
            finite = False
        if not finite:
            self.fail(where, f"must be a finite number, not {x!r}")
        self._range(where, x, minimum, maximum)
        return float(x)

    def _range(self, where, x, minimum, maximum):
        if minimum is not None and x < minimum:
            self.fail(where, f"is {x} but must be at least {minimum}")
        if maximum is not None and x > maximum:
            self.fail(where, f"is {x} but must be at most {maximum}")

    def node(self, where, x) -> Node:
        if (not isinstance(x, list) or len(x) != 2
                or any(isinstance(i, bool) or not isinstance(i, int) for i in x)):
            self.fail(where, f"a node is written [column, row] with two whole numbers, not {x!r}")
        c, r = x
        if not (0 <= c < self.columns and 0 <= r < self.rows):
            self.fail(where, f"node [{c}, {r}] is off the grid (columns 0-{self.columns - 1}, "
                      f"rows 0-{self.rows - 1}); move it onto the grid")
        return (c, r)

    def aisle(self, where, x) -> Aisle:
        if not isinstance(x, list) or len(x) != 2:
            self.fail(where, f"an aisle is written [[c1, r1], [c2, r2]] (two neighbouring nodes), not {x!r}")
        a, b = self.node(where, x[0]), self.node(where, x[1])
        if abs(a[0] - b[0]) + abs(a[1] - b[1]) != 1:
            self.fail(where, f"nodes {list(a)} and {list(b)} are not neighbours; an aisle joins "
                      f"two nodes one step apart")
        return (a, b)

    def named_aisles(self, where, d, minimum) -> dict[str, Aisle]:
        d = self.mapping(where, d, None)
        if len(d) < minimum:
            self.fail(where, f"needs at least {minimum} entry; add one as NAME: [[c1, r1], [c2, r2]]")
        return {str(k): self.aisle(f"{where}.{k}", a) for k, a in d.items()}
