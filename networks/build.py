"""Turn a layout into a SUMO network with SUMO's own netconvert, plus the stations file.

    python -m networks.build networks/layouts/paper.yaml   # validate and build one
    python -m networks.build --all                         # every bundled layout

A network-backed layout (``network: file.net.xml``) is not converted: its network is
copied as it is (with the slow zones' speed limits set on their edges), so what a user
saved in netedit is what runs.

Outputs go to ``networks/built/``: ``<name>.net.xml`` (aisles and junctions),
``<name>.add.xml`` (robot and obstacle vehicle types, the K and M stations as SUMO
container stops, obstacle markers) and ``<name>.sumocfg`` (to open both in sumo-gui or
netedit). A build is written to a temporary folder and moved into place only when it is
complete, so a failed build leaves no half-written files. Builds are cached by the
layout file's hash.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree
from xml.sax.saxutils import quoteattr

import sumo
import sumolib

from networks.cli import ArgumentParser
from networks.layout import Layout, LayoutError, bundled_layouts, edge_id, load_layout, node_id

BUILT_DIR = Path(__file__).resolve().parent / "built"
ROBOT_VCLASS = "custom1"
JUNCTION_RADIUS = 0.5  # m; robots turn on the spot, cars need metres
BUILDER_VERSION = 4    # bump when the files this module writes change, to invalidate caches


@dataclass(frozen=True)
class NetOptions:
    """How the junctions are built; the defaults are the project's network. The junction
    study (agents/studies/junctions.py) builds variants of it to measure each choice.

    connections: "all": every lane of an aisle leads to every aisle ahead (same lane index).
    turnarounds: "all": a turn round at every junction from every lane; "none": no turn rounds.
    netconvert:  further netconvert options, as (option, value) pairs.
    vtype:       further attributes of the robots' vType (e.g. the junction model's jm*).
    radius:      the junctions' corner radius, m.
    """
    connections: str = "all"
    turnarounds: str = "all"
    radius: float = JUNCTION_RADIUS
    netconvert: tuple = ()
    vtype: tuple = ()

    def stamp(self) -> str:
        return "" if self == NetOptions() else f" {self!r}"


DEFAULT_OPTIONS = NetOptions()


@dataclass(frozen=True)
class BuiltNetwork:
    layout: Layout
    net_file: Path
    additional_file: Path
    config_file: Path


def sumo_binary(name: str) -> str:
    """Path of a SUMO tool shipped inside the eclipse-sumo wheel (no system SUMO needed)."""
    path = Path(sumo.SUMO_HOME) / "bin" / name
    if not path.exists():
        raise FileNotFoundError(f"{path} is missing; reinstall with `make setup`")
    return str(path)


def station_span(layout: Layout, edge_length: float, centre: float | None = None) -> tuple[float, float]:
    """Start and end position of a station centred on an aisle edge of the given length
    (or at `centre` m along it, where a network-backed layout says)."""
    if centre is None:
        start = max(0.5, (edge_length - layout.station_length) / 2)
    else:
        start = max(0.5, centre - layout.station_length / 2)
    return start, min(edge_length - 0.5, start + layout.station_length)


def _aisle_speed(layout: Layout, a, b) -> float:
    for zone in layout.zones:
        if zone.contains(a) and zone.contains(b):
            return zone.speed
    return layout.speed


def _write_plain(layout: Layout, folder: Path) -> tuple[Path, Path]:
    nodes = folder / f"{layout.name}.nod.xml"
    edges = folder / f"{layout.name}.edg.xml"
    with nodes.open("w") as f:
        f.write("<nodes>\n")
        for r in range(layout.rows):
            for c in range(layout.columns):
                f.write(f'  <node id="{node_id((c, r))}" x="{c * layout.spacing:.2f}" '
                        f'y="{r * layout.spacing:.2f}" type="priority"/>\n')
        f.write("</nodes>\n")
    with edges.open("w") as f:
        f.write("<edges>\n")
        for a, b in layout.aisles():
            speed = _aisle_speed(layout, a, b)
            for frm, to in ((a, b), (b, a)):
                f.write(f'  <edge id="{edge_id((frm, to))}" from="{node_id(frm)}" to="{node_id(to)}" '
                        f'numLanes="{layout.lanes}" speed="{speed}" width="{layout.lane_width}" '
                        f'allow="{ROBOT_VCLASS}"/>\n')
        f.write("</edges>\n")
    return nodes, edges


def _write_connections(layout: Layout, folder: Path, options: NetOptions = DEFAULT_OPTIONS) -> Path:
    """Every lane of an aisle leads to every aisle at the junction ahead (same lane index),
    back along its own aisle too (a turn round) except at the layout's no_turnarounds.

    netconvert would reserve turns for particular lanes, as for cars; an AGV choosing its
    lane to pass others must still be able to take any turn, so the lane action and the
    route action stay independent.
    """
    path = folder / f"{layout.name}.con.xml"
    out: dict = {}
    no_turn = set(layout.no_turnarounds)
    for a, b in layout.aisles():
        for frm, to in ((a, b), (b, a)):
            out.setdefault(frm, []).append(to)
    with path.open("w") as f:
        f.write("<connections>\n")
        for mid, neighbours in out.items():
            for src in neighbours:          # incoming aisle src -> mid
                for dst in neighbours:      # outgoing aisle mid -> dst (dst == src: turn round)
                    turn = _turn(src, mid, dst)
                    if turn == "t" and (options.turnarounds == "none" or (src, mid) in no_turn):
                        continue
                    for lane in _lanes_for(turn, layout.lanes, options.connections):
                        f.write(f'  <connection from="{edge_id((src, mid))}" to="{edge_id((mid, dst))}" '
                                f'fromLane="{lane}" toLane="{lane}"/>\n')
        f.write("</connections>\n")
    return path


def _turn(src, mid, dst) -> str:
    """r, s, l or t (turn round) for driving src -> mid -> dst on the grid (right-hand traffic)."""
    ax, ay = mid[0] - src[0], mid[1] - src[1]
    bx, by = dst[0] - mid[0], dst[1] - mid[1]
    cross, dot = ax * by - ay * bx, ax * bx + ay * by
    return "s" if cross == 0 and dot > 0 else "t" if cross == 0 else "l" if cross > 0 else "r"


def _lanes_for(turn: str, lanes: int, scheme: str) -> range | tuple:
    """The lanes (index 0 = rightmost) whose connection makes `turn`. "all": every lane;
    "lanes": straight on from every lane, right turns from the rightmost lane only, left
    turns and turn rounds from the leftmost lane only, so no two connections of one
    approach cross inside the junction."""
    if scheme == "all" or lanes == 1 or turn == "s":
        return range(lanes)
    if scheme == "lanes":
        return (0,) if turn == "r" else (lanes - 1,)
    raise ValueError(f"unknown connection scheme {scheme!r}")


def _write_additional(layout: Layout, net, path: Path, options: NetOptions = DEFAULT_OPTIONS) -> None:
    rb = layout.robot
    extra = "".join(f' {k}="{v}"' for k, v in options.vtype)
    lines = [
        "<additional>",
        f'  <vType id="agv" vClass="{ROBOT_VCLASS}" length="{rb.length}" width="{rb.width}" '
        f'minGap="{rb.min_gap}" maxSpeed="{rb.max_speed}" accel="{rb.accel}" decel="{rb.decel}" '
        f'emergencyDecel="{2 * rb.decel}" sigma="0" speedFactor="1" speedDev="0" guiShape="truck" color="0,0.45,0.9"{extra}/>',
        f'  <vType id="obstacle" vClass="{ROBOT_VCLASS}" length="1.0" width="{layout.lane_width}" '
        f'minGap="0" maxSpeed="0.01" guiShape="passenger" color="0.85,0.1,0.1"/>',
    ]
    for kind, stations in (("pickup", layout.pickups), ("dropoff", layout.dropoffs)):
        for name, feature in stations.items():
            edge = net.getEdge(layout.edge_of(feature))
            start, end = station_span(layout, edge.getLength(), layout.pos_of(feature))
            lines.append(f'  <containerStop id={quoteattr(name)} lane="{edge.getID()}_0" '
                         f'startPos="{start:.2f}" endPos="{end:.2f}" name="{kind}"/>')
    for name, feature in layout.obstacles.items():
        x, y = obstacle_xy(layout, net, feature)
        lines.append(f'  <poi id={quoteattr(name)} type="obstacle" x="{x:.2f}" y="{y:.2f}" '
                     f'color="0.85,0.1,0.1" width="2" height="2"/>')
    lines.append("</additional>")
    path.write_text("\n".join(lines) + "\n")


def obstacle_xy(layout: Layout, net, feature) -> tuple[float, float]:
    """Where an obstacle's marker stands: mid-aisle on a grid; on a network, on its edge
    (mid-edge or at its position)."""
    if layout.is_grid:
        (a, b) = feature
        return (a[0] + b[0]) / 2 * layout.spacing, (a[1] + b[1]) / 2 * layout.spacing
    edge = net.getEdge(feature.edge)
    pos = edge.getLength() / 2 if feature.pos is None else feature.pos
    return sumolib.geomhelper.positionAtShapeOffset(edge.getShape(), pos)


def _copy_network(layout: Layout, target: Path) -> None:
    """The layout's own network, as saved; slow zones set their edges' lane speeds."""
    if not layout.zones:
        shutil.copyfile(layout.network, target)
        return
    tree = ElementTree.parse(layout.network)
    speed = {e: z.speed for z in layout.zones for e in z.edges}
    for edge in tree.getroot().iter("edge"):
        if edge.get("id") in speed:
            for lane in edge.iter("lane"):
                lane.set("speed", f"{speed[edge.get('id')]:.2f}")
    tree.write(target, encoding="UTF-8", xml_declaration=True)


def _write_config(layout: Layout, path: Path) -> None:
    path.write_text(
        "<configuration>\n  <input>\n"
        f'    <net-file value="{layout.name}.net.xml"/>\n'
        f'    <additional-files value="{layout.name}.add.xml"/>\n'
        "  </input>\n</configuration>\n")


def built_paths(name: str, out_dir: Path = BUILT_DIR) -> tuple[Path, Path, Path, Path]:
    return (out_dir / f"{name}.net.xml", out_dir / f"{name}.add.xml",
            out_dir / f"{name}.sumocfg", out_dir / f"{name}.stamp")


def read_net(net_file: Path, with_internal: bool = False):
    """sumolib's reading of a built network; a damaged file (for example a netedit save
    cut short) is a one-line LayoutError saying how to get a good one back."""
    try:
        return sumolib.net.readNet(str(net_file), withInternal=with_internal)
    except Exception as exc:  # sumolib raises whatever its XML parser or reader hit
        detail = " ".join(str(exc).split()) or type(exc).__name__
        raise LayoutError(f"{net_file} is not a readable SUMO network ({type(exc).__name__}: {detail}); "
                          "delete it to have it rebuilt from its layout, or run make net") from None


def build_network(layout: Layout | str | Path, out_dir: Path = BUILT_DIR,
                  force: bool = False, options: NetOptions = DEFAULT_OPTIONS) -> BuiltNetwork:
    """Validate and build a layout (cached by its hash); raise LayoutError if it is invalid."""
    if not isinstance(layout, Layout):
        layout = load_layout(layout)
    net_file, add_file, cfg_file, stamp = built_paths(layout.name, out_dir)
    stamp_text = f"{layout.digest} builder-{BUILDER_VERSION}{options.stamp()}"
    if (not force and stamp.exists() and stamp.read_text() == stamp_text
            and net_file.exists() and add_file.exists()):
        return BuiltNetwork(layout, net_file, add_file, cfg_file)

    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=out_dir, prefix=f".{layout.name}-") as tmp:
        tmp = Path(tmp)
        tmp_net = tmp / net_file.name
        if layout.is_grid:
            _netconvert(layout, tmp, tmp_net, options)
        else:
            _copy_network(layout, tmp_net)
        net = sumolib.net.readNet(str(tmp_net), withInternal=False)
        _check_built(layout, net)
        _write_additional(layout, net, tmp / add_file.name, options)
        _write_config(layout, tmp / cfg_file.name)
        (tmp / stamp.name).write_text(stamp_text)
        for f in (net_file, add_file, cfg_file, stamp):  # stamp last: it marks a whole build
            os.replace(tmp / f.name, f)
    return BuiltNetwork(layout, net_file, add_file, cfg_file)


def _netconvert(layout: Layout, tmp: Path, tmp_net: Path, options: NetOptions) -> None:
    """A grid layout's network, made by netconvert from plain node, edge and connection files."""
    nodes, edges = _write_plain(layout, tmp)
    connections = _write_connections(layout, tmp, options)
    cmd = [sumo_binary("netconvert"), "--node-files", str(nodes), "--edge-files", str(edges),
           "--connection-files", str(connections),
           "--output-file", str(tmp_net), "--offset.disable-normalization", "true",
           "--default.junctions.radius", str(options.radius), "--junctions.corner-detail", "0",
           "--no-warnings", "true", "--no-turnarounds", str(options.turnarounds == "none").lower()]
    cmd += [str(x) for kv in options.netconvert for x in kv]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        first = (proc.stderr.strip().splitlines() or ["no output"])[0]
        raise LayoutError(f"{layout.source}: netconvert failed: {first}")


def _check_built(layout: Layout, net) -> None:
    """The network netconvert made has every edge the layout refers to, long enough."""
    for kind in ("pickups", "dropoffs", "robots"):
        for name, feature in getattr(layout, kind).items():
            eid = layout.edge_of(feature)
            if not net.hasEdge(eid):
                raise LayoutError(f"{layout.source}: {kind}.{name}: netconvert built no aisle "
                                  f"{eid}; check aisles.removed")
            length = net.getEdge(eid).getLength()
            if kind != "robots" and length < layout.station_length + 1:
                raise LayoutError(f"{layout.source}: stations.length: {layout.station_length} m "
                                  f"does not fit aisle {eid} ({length:.1f} m); shorten it")


def main(argv: list[str] | None = None) -> int:
    parser = ArgumentParser(prog="python -m networks.build", description=__doc__.split("\n")[0])
    parser.add_argument("layouts", nargs="*", help="layout files (.yaml) or bundled names")
    parser.add_argument("--all", action="store_true", help="build every bundled layout")
    parser.add_argument("--force", action="store_true", help="rebuild even if cached")
    args = parser.parse_args(argv)
    targets = list(args.layouts) + (bundled_layouts() if args.all else [])
    if not targets:
        parser.error("name a layout file, or use --all")
    for target in targets:
        try:
            built = build_network(target, force=args.force)
            net = read_net(built.net_file)
        except LayoutError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        print(f"built {built.layout.name}: {len(net.getNodes())} junctions, "
              f"{len(net.getEdges())} aisle edges -> {built.net_file}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
