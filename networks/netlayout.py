"""Network-backed layouts: a floor that is any SUMO network (drawn in netedit, converted
with netconvert, made by netgenerate), with stations, obstacles, start places and slow
zones placed on its edges by id.

    name: plant
    network: plant.net.xml          # relative to this file
    pickups:
      K1: bay_in                    # an edge id: the station is centred on it
      K2: {edge: e4, pos: 30.0}     # or centred 30 m along the edge
    dropoffs: {M1: e9}
    obstacles: {Z1: e7}             # blocks the edge and the one back (every lane)
    robots: {A: e1, B: {edge: e2, pos: 5.0}}
    extra_starts: {spacing: 4.0}
    stations: {length: 8.0, load_time: 10.0, unload_time: 10.0}
    robot: {...}                    # as on a grid layout
    zones: {assembly: {edges: [e3, e4], speed: 0.5}}

The network is read with sumolib and checked here, so that a floor robots cannot use is
refused in one line before anything is built: an edge that does not exist or is closed to
the robots' vehicle class, a station longer than its edge, a junction with more exits than
the route action has slots, a floor in pieces, a station some robot cannot reach (one-way
aisles or missing connections) and obstacles that cut a station off.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components

from networks.layout import EdgeZone, Layout, LayoutError, Spot, common_parts, name_parts
from sumo_env.slots import SLOT_NAMES

NETWORK_KEYS = {
    "name", "description", "network", "pickups", "dropoffs", "obstacles", "robots",
    "extra_starts", "stations", "robot", "zones",
}
REQUIRED = ("network", "pickups", "dropoffs", "robots")


def robot_vclass() -> str:
    from networks.build import ROBOT_VCLASS
    return ROBOT_VCLASS


def read_network(path: Path, where: str, v):
    """sumolib's reading of the layout's network; anything else is a one-line error."""
    import sumolib
    if not path.is_file():
        v.fail(where, f"network file {path} does not exist; give the path of a .net.xml "
               "(relative to the layout file)")
    try:
        net = sumolib.net.readNet(str(path), withInternal=True)
    except Exception as exc:  # sumolib raises whatever its XML parser hit
        detail = " ".join(str(exc).split()) or type(exc).__name__
        v.fail(where, f"{path} is not a SUMO network ({type(exc).__name__}: {detail}); "
               "give a .net.xml written by netedit, netconvert or netgenerate")
    if not net.getEdges(withInternal=False):
        v.fail(where, f"{path} is not a SUMO network (it has no edges); "
               "give a .net.xml written by netedit, netconvert or netgenerate")
    return net


def robot_edges(net) -> list:
    """The edges robots may drive on (open to their vehicle class), sorted by id."""
    vclass = robot_vclass()
    return sorted((e for e in net.getEdges(withInternal=False) if e.allows(vclass)), key=lambda e: e.getID())


def exits(edge, usable: set[str]) -> list:
    """Edges robots can turn into at the end of `edge` (connected and open to them)."""
    return [f for f in edge.getOutgoing() if f.getID() in usable]


def parse_network_layout(data: dict, source: str, v) -> Layout:
    """Validate a network-backed layout already read into Python objects."""
    v.keys("(top level)", data, NETWORK_KEYS, required=REQUIRED)
    if not isinstance(data["network"], str) or not data["network"].strip():
        v.fail("network", "must be the path of a SUMO network file (.net.xml), relative to the layout")
    net_path = (Path(source).parent / data["network"]).resolve()
    net = read_network(net_path, "network", v)
    edges = robot_edges(net)
    if not edges:
        v.fail("network", f"no edge of {net_path.name} is open to the robots' vehicle class "
               f"{robot_vclass()}; allow it on the aisles in netedit (lane permissions)")
    usable = {e.getID() for e in edges}
    _check_junctions(net, edges, usable, v)

    extra_spacing, (station_length, load_time, unload_time), robot = common_parts(data, v)
    spots = {}
    for kind, minimum in (("pickups", 1), ("dropoffs", 1), ("obstacles", 0), ("robots", 1)):
        named = v.mapping(kind, data.get(kind) or {}, None)
        if len(named) < minimum:
            v.fail(kind, f"needs at least {minimum} entry; add one as NAME: EDGE_ID")
        spots[kind] = {str(k): _spot(f"{kind}.{k}", x, net, usable, v) for k, x in named.items()}
    taken: dict[str, str] = {}   # edge -> the station or start on it (one per edge, as on a grid)
    for kind in ("pickups", "dropoffs", "robots"):
        for name, spot in spots[kind].items():
            if spot.edge in taken:
                v.fail(f"{kind}.{name}", f"edge {spot.edge!r} is already taken by {taken[spot.edge]}; "
                       "features may not stand on top of each other, move one")
            taken[spot.edge] = f"{kind}.{name}"
    for kind in ("pickups", "dropoffs"):
        for name, spot in spots[kind].items():
            _check_station(f"{kind}.{name}", spot, net.getEdge(spot.edge), station_length, v)
    for name, spot in spots["robots"].items():
        length = net.getEdge(spot.edge).getLength()
        if spot.pos is not None and not robot.length <= spot.pos <= length:
            v.fail(f"robots.{name}", f"pos {spot.pos} is off edge {spot.edge} (the robot's front must be "
                   f"between {robot.length} and {length:.1f} m); move it")

    zones = []
    for zname, z in v.mapping("zones", data.get("zones", {}) or {}, None).items():
        z = v.mapping(f"zones.{zname}", z, {"edges", "speed"}, required=("edges", "speed"))
        ids = tuple(str(e) for e in v.sequence(f"zones.{zname}.edges", z["edges"]))
        for k, e in enumerate(ids):
            _edge(f"zones.{zname}.edges[{k}]", e, net, usable, v)
        zones.append(EdgeZone(str(zname), ids, v.number(f"zones.{zname}.speed", z["speed"], minimum=0.2,
                                                        maximum=5.0)))

    name, description = name_parts(data, source, v)
    lengths = np.array([e.getLength() for e in edges])
    lanes = [lane for e in edges for lane in e.getLanes()]
    lay = Layout(
        name=name, columns=0, rows=0, spacing=float(np.median(lengths)),
        lanes=max(e.getLaneNumber() for e in edges), lane_width=float(min(lane.getWidth() for lane in lanes)),
        speed=float(max(e.getSpeed() for e in edges)), removed=(),
        pickups=spots["pickups"], dropoffs=spots["dropoffs"], obstacles=spots["obstacles"], robots=spots["robots"],
        extra_start_spacing=extra_spacing, station_length=station_length, load_time=load_time,
        unload_time=unload_time, robot=robot, zones=tuple(zones), description=description, source=source,
        network=str(net_path),
    )
    _check_reach(lay, net, edges, usable, v)
    return lay


def _edge(where: str, x, net, usable: set[str], v):
    if isinstance(x, bool) or not isinstance(x, (str, int)):
        v.fail(where, f"an edge is written as its id (text), not {x!r}")
    eid = str(x)
    if not net.hasEdge(eid) or eid.startswith(":"):
        v.fail(where, f"no edge {eid!r} in the network; use an edge id as netedit shows it")
    if eid not in usable:
        v.fail(where, f"edge {eid!r} is closed to the robots' vehicle class {robot_vclass()}; allow it "
               "there in netedit (lane permissions) or move the feature to another edge")
    return eid


def _spot(where: str, x, net, usable: set[str], v) -> Spot:
    if isinstance(x, dict):
        x = v.mapping(where, x, {"edge", "pos"}, required=("edge",))
        eid = _edge(f"{where}.edge", x["edge"], net, usable, v)
        pos = v.number(f"{where}.pos", x["pos"], minimum=0.0) if "pos" in x else None
        if pos is not None and pos > net.getEdge(eid).getLength():
            v.fail(f"{where}.pos", f"is {pos} but edge {eid!r} is only {net.getEdge(eid).getLength():.1f} m "
                   "long; give a position on the edge")
        return Spot(eid, pos)
    return Spot(_edge(where, x, net, usable, v))


def _check_station(where: str, spot: Spot, edge, length: float, v) -> None:
    """A station's span (centred on `pos`, or on the edge) lies on its edge's first lane."""
    lane_length = edge.getLanes()[0].getLength()
    if length + 1 > lane_length:
        v.fail(where, f"the station ({length} m, stations.length) is longer than edge {spot.edge!r} "
               f"({lane_length:.1f} m); use a shorter stations.length or a longer edge")
    if spot.pos is not None and not (0.5 <= spot.pos - length / 2 and spot.pos + length / 2 <= lane_length - 0.5):
        v.fail(f"{where}.pos", f"a {length} m station centred at {spot.pos} m runs off edge {spot.edge!r} "
               f"({lane_length:.1f} m); move it to between {length / 2 + 0.5:.1f} and "
               f"{lane_length - length / 2 - 0.5:.1f} m")


def _check_junctions(net, edges, usable: set[str], v) -> None:
    """Every junction has at most as many exits as the route action has slots."""
    out: dict[str, set[str]] = {}
    for e in edges:
        out.setdefault(e.getFromNode().getID(), set()).add(e.getID())
    for node, leaving in sorted(out.items()):
        if len(leaving) > len(SLOT_NAMES):
            v.fail("network", f"junction {node!r} has {len(leaving)} exits but the route action has "
                   f"{len(SLOT_NAMES)} slots ({', '.join(SLOT_NAMES)}); split it into junctions of at most "
                   f"{len(SLOT_NAMES)} exits in netedit")


def _graph(edges, usable: set[str], blocked: set[str] = frozenset()):
    index = {e.getID(): i for i, e in enumerate(edges)}
    rows, cols = [], []
    for e in edges:
        if e.getID() in blocked:
            continue
        for f in exits(e, usable):
            if f.getID() not in blocked:
                rows.append(index[e.getID()])
                cols.append(index[f.getID()])
    n = len(edges)
    return index, csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))


def blocked_by(lay: Layout, net, obstacles) -> set[str]:
    """Edge ids an obstacle blocks: its edge and every edge back between the same junctions."""
    out = set()
    for spot in obstacles.values():
        e = net.getEdge(spot.edge)
        out.add(spot.edge)
        out |= {f.getID() for f in e.getToNode().getOutgoing() if f.getToNode() == e.getFromNode()}
    return out


def _check_reach(lay: Layout, net, edges, usable: set[str], v) -> None:
    """One floor: one piece, every edge able to reach every other (robots start anywhere
    with extra_starts and must reach any station), and the obstacles cut no station off."""
    index, graph = _graph(edges, usable)
    ids = [e.getID() for e in edges]
    pieces, piece = connected_components(graph, directed=True, connection="weak")
    if pieces > 1:
        main = np.bincount(piece).argmax()
        stray = [ids[k] for k in np.flatnonzero(piece != main)]
        v.fail("network", f"the floor is in {pieces} pieces: edge(s) {', '.join(stray[:4])}"
               f"{' ...' if len(stray) > 4 else ''} are not joined to the rest; join them in netedit "
               "or delete the stray piece")
    features = [(f"{kind}.{name}", spot) for kind in ("pickups", "dropoffs", "robots")
                for name, spot in getattr(lay, kind).items()]
    for where, spot in features:
        seen = set(breadth_first_order(graph, index[spot.edge], directed=True, return_predecessors=False))
        back = set(breadth_first_order(graph.T.tocsr(), index[spot.edge], directed=True, return_predecessors=False))
        if len(seen) < len(ids):
            other = ids[min(set(range(len(ids))) - seen)]
            v.fail(where, f"edge {spot.edge!r}: robots there can never reach edge {other!r} (one-way aisles or "
                   "missing connections); add a way on in netedit or move it")
        if len(back) < len(ids):
            other = ids[min(set(range(len(ids))) - back)]
            v.fail(where, f"edge {spot.edge!r} cannot be reached by robots on edge {other!r} (one-way aisles or "
                   "missing connections); add a way there in netedit or move it")
    # every edge reaches every other; now without the obstacles' edges
    blocked = blocked_by(lay, net, lay.obstacles)
    for where, spot in features:
        if spot.edge in blocked:
            v.fail(where, f"edge {spot.edge!r} is blocked by an obstacle; move one of them")
    _, cut = _graph(edges, usable, blocked)
    for src_kind, dst_kind in (("robots", "pickups"), ("pickups", "dropoffs"), ("dropoffs", "pickups")):
        for sname, s in getattr(lay, src_kind).items():
            seen = set(breadth_first_order(cut, index[s.edge], directed=True, return_predecessors=False))
            for dname, d in getattr(lay, dst_kind).items():
                if index[d.edge] not in seen:
                    v.fail("obstacles", f"the obstacles cut every path from {src_kind}.{sname} to "
                           f"{dst_kind}.{dname}; move or remove an obstacle")
