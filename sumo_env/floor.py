"""The static factory floor as the environment sees it: aisle edges, stations, obstacles,
start places and the routing tables that give network distances to every station.

Read once per layout from the built SUMO network with sumolib; routing tables depend on
which aisles are blocked, so they are rebuilt (in milliseconds) when obstacles move. The
floor may be a grid or any SUMO network: the exits of each junction take the route
action's four slots by heading (sumo_env/slots.py), which on a grid are exactly north,
east, south and west.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from networks.build import ROBOT_VCLASS, BuiltNetwork, read_net, station_span
from networks.layout import Aisle, Spot, edge_id
from sumo_env import kernels, slots

# Compass directions of the route action: the aisle to take at the coming junction.
DIRECTIONS = slots.SLOT_NAMES
UNREACHABLE = np.inf


@dataclass(frozen=True)
class Station:
    name: str
    kind: str          # "pickup" or "dropoff"
    edge: int          # edge index
    start: float       # m along the lane
    end: float         # m; a robot docking first stops with its front here
    xy: np.ndarray     # position of `end` on lane 0


@dataclass(frozen=True)
class StartPlace:
    name: str | None   # named start places (A, B, ...) keep their name
    edge: int
    lane: int
    pos: float


def crossing_lanes(net, via: str):
    """The internal lanes of a junction crossing that starts on internal lane `via`: that lane
    and the ones after it up to the next aisle. A turn that SUMO splits at an internal junction
    (left turns, turn-rounds) runs over two internal lanes."""
    while via:
        lane = net.getLane(via)
        yield lane
        via = next((c.getViaLaneID() for c in lane.getOutgoing() if c.getViaLaneID()), "")


def crossing_length(net, via: str) -> float:
    """The length of a junction crossing that starts on internal lane `via` (crossing_lanes):
    the first internal lane alone is a fraction of the way a robot drives on a split turn."""
    return sum(lane.getLength() for lane in crossing_lanes(net, via))


class Floor:
    """Aisle graph of a built network with edge indices, directions and station places."""

    def __init__(self, built: BuiltNetwork):
        self.built = built
        self.layout = lay = built.layout
        net = read_net(built.net_file, with_internal=True)
        edges = [e for e in net.getEdges(withInternal=False) if e.allows(ROBOT_VCLASS)]
        edges.sort(key=lambda e: e.getID())
        self.edge_ids: list[str] = [e.getID() for e in edges]
        self.index: dict[str, int] = {eid: i for i, eid in enumerate(self.edge_ids)}
        self.length = np.array([e.getLength() for e in edges])
        self.lanes = np.array([e.getLaneNumber() for e in edges], dtype=np.int64)
        self.speed = np.array([e.getSpeed() for e in edges])
        n = len(edges)
        # direction[e] = the route slot edge e takes at its start junction (its compass way)
        self.direction = self._slots(edges)
        # out[e, d] = index of the edge leaving e's end junction in slot d, or -1;
        # via[e, d] = length of the junction crossing for it.
        self.out = -np.ones((n, 4), dtype=np.int64)
        self.via = np.zeros((n, 4))
        # lane_to[e, d, l] = the lane of out[e, d] that lane l of e crosses into (-1: it has none)
        self.lane_to = -np.ones((n, 4, int(self.lanes.max())), dtype=np.int64)
        self.into_lane: dict[str, int] = {}   # internal lane id -> the lane of the aisle it crosses into
        for i, e in enumerate(edges):
            for f, conns in e.getOutgoing().items():
                if f.getID() not in self.index:
                    continue
                j = self.index[f.getID()]
                d = self.direction[j]
                crossing = min((crossing_length(net, c.getViaLaneID()) for c in conns if c.getViaLaneID()),
                               default=0.0)
                self.out[i, d], self.via[i, d] = j, crossing
                for c in conns:   # which lane of the exit each lane of e leads into
                    self.lane_to[i, d, c.getFromLane().getIndex()] = c.getToLane().getIndex()
                    for lane in crossing_lanes(net, c.getViaLaneID()):   # and each lane of its crossing
                        self.into_lane[lane.getID()] = c.getToLane().getIndex()
        nodes = sorted({e.getToNode().getID() for e in edges} | {e.getFromNode().getID() for e in edges})
        node_index = {nid: k for k, nid in enumerate(nodes)}
        self.node_ids = nodes   # SUMO's junction id of each node index
        self.from_node = np.array([node_index[e.getFromNode().getID()] for e in edges], dtype=np.int64)
        self.to_node = np.array([node_index[e.getToNode().getID()] for e in edges], dtype=np.int64)
        self.lane_shapes = {e.getID(): [np.array(l.getShape()) for l in e.getLanes()] for e in edges}
        xs = [xy for e in edges for xy in e.getShape()]
        self.bounds = (np.min(xs, axis=0), np.max(xs, axis=0))
        # distances are divided by it: the grid's span in aisles, or the network's extent
        extent = self.bounds[1] - self.bounds[0]
        self.scale = float(lay.spacing * (lay.columns + lay.rows)) if lay.is_grid else float(max(extent.sum(), 1.0))
        # edges back between the same two junctions (an obstacle blocks both ways)
        self.reverse = {i: [self.index[f.getID()] for f in e.getToNode().getOutgoing()
                            if f.getToNode() == e.getFromNode() and f.getID() in self.index]
                        for i, e in enumerate(edges)}

        self.stations: dict[str, Station] = {}
        for kind, named in (("pickup", lay.pickups), ("dropoff", lay.dropoffs)):
            for name, feature in named.items():
                i = self.index[lay.edge_of(feature)]
                start, end = station_span(lay, self.length[i], lay.pos_of(feature))
                self.stations[name] = Station(name, kind, i, start, end, self.lane_point(i, 0, end))
        self.station_names = list(self.stations)
        self.named_starts = []
        for name, feature in lay.robots.items():
            i = self.index[lay.edge_of(feature)]
            pos = lay.pos_of(feature)
            self.named_starts.append(StartPlace(name, i, 0, self.length[i] / 2 if pos is None else pos))

    @staticmethod
    def _slots(edges) -> np.ndarray:
        """The route slot of every edge at its start junction: the exits of each junction
        take the slots by heading, one exit per slot (slots.assign)."""
        leaving: dict[str, list[int]] = {}
        for i, e in enumerate(edges):
            leaving.setdefault(e.getFromNode().getID(), []).append(i)
        out = np.zeros(len(edges), dtype=np.int64)
        for node, members in leaving.items():
            heads = [slots.heading(edges[i].getShape()) for i in members]
            for i, d in zip(members, slots.assign(heads)):
                out[i] = d
        return out

    def lane_point(self, edge: int, lane: int, pos: float) -> np.ndarray:
        shape = self.lane_shapes[self.edge_ids[edge]][lane]
        seg = np.diff(shape, axis=0)
        cum = np.concatenate([[0], np.cumsum(np.hypot(seg[:, 0], seg[:, 1]))])
        return np.array([np.interp(pos, cum, shape[:, 0]), np.interp(pos, cum, shape[:, 1])])

    def aisle_edges(self, aisle: Aisle | Spot) -> list[int]:
        """Both directed edges of an aisle; on a network, an obstacle's edge and the edges
        back between its junctions."""
        if isinstance(aisle, Spot):
            i = self.index[aisle.edge]
            return [i] + self.reverse[i]
        return [self.index[edge_id(aisle)], self.index[edge_id((aisle[1], aisle[0]))]]

    def aisles(self) -> list:
        """Every place an obstacle can stand, each aisle once: the grid's aisles, or on a
        network one Spot per edge (the edge with the lower index of a two-way pair)."""
        if self.layout.is_grid:
            return self.layout.aisles()
        return [Spot(self.edge_ids[i]) for i in range(len(self.edge_ids)) if all(i < j for j in self.reverse[i])]

    def obstacle_places(self, obstacles: dict) -> list[tuple[str, int, int, float]]:
        """(vehicle id, edge, lane, pos): an obstacle fills every lane of both directions mid-aisle."""
        places = []
        for name, aisle in obstacles.items():
            edges = self.aisle_edges(aisle)
            for e in edges:
                pos = self.length[e] / 2 + 0.5
                if isinstance(aisle, Spot) and aisle.pos is not None:  # where the layout puts it
                    along = aisle.pos if e == edges[0] else self.length[e] - aisle.pos
                    pos = float(np.clip(along + 0.5, 1.0, self.length[e]))
                for lane in range(self.lanes[e]):
                    places.append((f"{name}/{self.edge_ids[e]}/{lane}", e, lane, pos))
        return places

    def marker_xy(self, aisle: Aisle | Spot) -> np.ndarray:
        """Where a drawing marks an obstacle: mid-aisle on a grid, on its edge on a network."""
        if isinstance(aisle, Spot):
            i = self.index[aisle.edge]
            return self.lane_point(i, 0, self.length[i] / 2 if aisle.pos is None else aisle.pos)
        (a, b), sp = aisle, self.layout.spacing
        return np.array([(a[0] + b[0]) / 2 * sp, (a[1] + b[1]) / 2 * sp])

    def extra_starts(self, blocked_edges: set[int]) -> list[StartPlace]:
        """Start places every `extra_starts.spacing` metres on every lane of every free aisle."""
        spacing = self.layout.extra_start_spacing
        if spacing is None:
            return []
        reserved = set(blocked_edges) | {s.edge for s in self.stations.values()}
        reserved |= {s.edge for s in self.named_starts}
        places = []
        for e in range(len(self.edge_ids)):
            if e in reserved:
                continue
            for pos in np.arange(2.0 + self.layout.robot.length, self.length[e] - 2.0, spacing):
                for lane in range(self.lanes[e]):
                    places.append(StartPlace(None, e, lane, float(pos)))
        return places


EXIT_DETOUR = 0.5      # aisle lengths a way through a closed-in station exit counts longer (Routes)
THROUGH_DETOUR = 0.5   # aisle lengths a way through another station's junction counts longer, keep_off_stations


class Routes:
    """Network distances to every station from every edge, avoiding blocked aisles, and the
    ways robots take to them.

    ``cost[s, f]`` is the driving distance from the *start* of edge f to station s's stop
    point, never entering a blocked edge (a robot already on one may still drive out).
    Distances, deadlines and rewards use it.

    ``route_cost`` is what the ways are chosen by (``best``, ``path`` and the ``through``
    of ``toward``): the same, except where an obstacle closes an aisle out of a station's
    exit junction (the one at its aisle's end). All its served robots leave through the
    aisles left there, and a robot bound for it that came through that junction (to turn
    round at the aisle's entry) crosses the leaving stream there and takes that junction's
    grants from them (on one validation floor it lost 17 of 160 robots so). For robots bound
    for such a station a way through its exit junction counts EXIT_DETOUR aisle lengths
    longer, so that of two ways about as short they take the one in by the aisle's entry.
    Elsewhere the penalty costs more than it wins (README, "Keeping off a closed-in station
    exit"), so it applies only there.

    With ``arrive_by_entry`` (a rule of the shield, off by default) the same EXIT_DETOUR holds
    at every pick-up's exit junction, closed in or not: its robots come onto its aisle by the
    entry, not by turning round there past the robots leaving it, whose grants at the exit
    they would take (README, "Arrivals by the entry").

    With ``keep_off_stations`` (a rule of the shield, off by default) a way through either
    junction of a station's aisle also counts THROUGH_DETOUR aisle lengths longer for every
    robot not bound for that station, so that those junctions' grants go to the robots the
    station serves (README, "Ways kept off other stations").
    """

    def __init__(self, floor: Floor, blocked_edges: set[int], keep_off_stations: bool = False,
                 arrive_by_entry: bool = False):
        self.floor = floor
        n = len(floor.edge_ids)
        rows, cols, w = [], [], []
        for e in range(n):
            for d in range(4):
                f = floor.out[e, d]
                if f >= 0 and f not in blocked_edges:
                    rows.append(e)
                    cols.append(f)
                    w.append(floor.length[e] + floor.via[e, d])
        graph = csr_matrix((w, (rows, cols)), shape=(n, n))
        targets = [floor.stations[s].edge for s in floor.station_names]
        # Distances *to* each target: dijkstra on the transposed graph.
        to_start = dijkstra(graph.T.tocsr(), directed=True, indices=targets)
        ends = np.array([floor.stations[s].end for s in floor.station_names])
        self.cost = to_start + ends[:, None]
        self.blocked = set(blocked_edges)
        self.is_blocked = np.zeros(n, dtype=bool)
        self.is_blocked[list(self.blocked)] = True
        self.station_edge = np.array(targets, dtype=np.int64)
        self.station_end = ends
        self.route_cost = self._route_cost(np.array(rows, dtype=np.int64), np.array(cols, dtype=np.int64),
                                           np.array(w, dtype=float), keep_off_stations, arrive_by_entry)
        # best_direction of every station and edge, looked up by path() at each re-route
        every = np.arange(n)
        self.best = np.stack([np.argmin(self.via_directions(s, every, np.zeros(n), self.route_cost), axis=1)
                              for s in range(len(targets))]).reshape(len(targets), n)
        self._paths: dict = {}   # path()'s answers by its arguments: the tables above never change

    def _route_cost(self, rows: np.ndarray, cols: np.ndarray, w: np.ndarray, keep_off_stations: bool,
                    arrive_by_entry: bool) -> np.ndarray:
        """cost, with the ways' penalties of the class docstring added per station (the
        junction a move crosses is the one at the end of the aisle it leaves); cost itself
        where no penalty applies."""
        fl = self.floor
        crossed = fl.to_node[rows]
        ends = {int(n) for k in self.station_edge for n in (fl.from_node[k], fl.to_node[k])}
        route_cost = self.cost
        for s, k in enumerate(self.station_edge):
            penalty = np.zeros(len(w))
            exits = fl.out[k]
            pickup = fl.stations[fl.station_names[s]].kind == "pickup"
            if self.is_blocked[exits[exits >= 0]].any() or (arrive_by_entry and pickup):   # arrivals keep off it
                penalty += EXIT_DETOUR * fl.layout.spacing * ((crossed == fl.to_node[k]) & (rows != k))
            if keep_off_stations:
                others = list(ends - {int(fl.from_node[k]), int(fl.to_node[k])})
                penalty += THROUGH_DETOUR * fl.layout.spacing * np.isin(crossed, others)
            if not penalty.any():
                continue
            if route_cost is self.cost:
                route_cost = self.cost.copy()
            graph = csr_matrix((w + penalty, (rows, cols)), shape=(len(fl.edge_ids),) * 2)
            route_cost[s] = dijkstra(graph.T.tocsr(), directed=True, indices=[k])[0] + self.station_end[s]
        return route_cost

    def station_index(self, name: str) -> int:
        return self.floor.station_names.index(name)

    def via_directions(self, s, edge: np.ndarray, pos: np.ndarray, cost: np.ndarray | None = None) -> np.ndarray:
        """Distance to station s through each direction at the end of `edge`, shape (k, 4);
        infinite where there is no aisle that way or it is blocked. `s` is one station or
        one per robot. By `cost` (route_cost: what the ways are chosen by), else the
        driving distance."""
        fl, cost = self.floor, self.cost if cost is None else cost
        nxt = fl.out[edge]                                   # (k, 4)
        ok = (nxt >= 0) & ~self.is_blocked[np.maximum(nxt, 0)]
        rest = (fl.length[edge] - pos)[:, None] + fl.via[edge]
        to_go = cost[s][np.maximum(nxt, 0)] if np.ndim(s) == 0 else cost[s[:, None], np.maximum(nxt, 0)]
        return np.where(ok, rest + to_go, UNREACHABLE)

    def distance(self, s, edge: np.ndarray, pos: np.ndarray) -> np.ndarray:
        """Distance from (edge, pos) to station s: straight on if it lies ahead on this edge."""
        return self.toward(s, edge, pos)[1]

    def toward(self, s, edge: np.ndarray, pos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(via_directions by route_cost, distance) to station s (one, or one per robot) in
        one compiled pass."""
        edge = np.asarray(edge, dtype=np.int64)
        station = np.full(len(edge), s, dtype=np.int64) if np.ndim(s) == 0 else np.asarray(s, dtype=np.int64)
        fl = self.floor
        return kernels.toward(self.cost, self.route_cost, station, edge, np.asarray(pos, dtype=float), fl.out,
                              self.is_blocked, fl.length, fl.via, self.station_edge, self.station_end)

    def best_direction(self, s: int, edge: int) -> int:
        return int(self.best[s, edge])

    def path(self, s: int, edge: int, first_direction: int | None = None, max_edges: int = 3) -> list[int]:
        """Edges from `edge` on (inclusive): the first turn as given (if there is an aisle that
        way), then the shortest way to station s, and one edge past the station so that a
        SUMO route never ends at a stop."""
        key = (s, edge, first_direction, max_edges)
        if key not in self._paths:
            self._paths[key] = self._path(s, edge, first_direction, max_edges)
        return list(self._paths[key])

    def _path(self, s: int, edge: int, first_direction: int | None, max_edges: int) -> list[int]:
        fl, st = self.floor, self.floor.stations[self.floor.station_names[s]]
        d = first_direction
        if d is None or fl.out[edge, d] < 0:
            d = self.best_direction(s, edge)
        out = [edge]
        for _ in range(max_edges):
            nxt = int(fl.out[out[-1], d])
            if nxt < 0:
                break
            out.append(nxt)
            if nxt == st.edge:
                straight = fl.direction[nxt]
                beyond = fl.out[nxt, straight] if fl.out[nxt, straight] >= 0 else fl.out[nxt][fl.out[nxt] >= 0][0]
                out.append(int(beyond))
                break
            d = self.best_direction(s, nxt)
        return out
