"""The static factory floor as the environment sees it: aisle edges, stations, obstacles,
start places and the routing tables that give network distances to every station.

Read once per layout from the built SUMO network with sumolib; routing tables depend on
which aisles are blocked, so they are rebuilt (in milliseconds) when obstacles move.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from networks.build import BuiltNetwork, read_net, station_span
from networks.layout import Aisle, edge_id

# Compass directions of the route action: the aisle to take at the coming junction.
DIRECTIONS = ("north", "east", "south", "west")
_DIR_VECTORS = np.array([[0, 1], [1, 0], [0, -1], [-1, 0]], dtype=float)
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


class Floor:
    """Aisle graph of a built network with edge indices, directions and station places."""

    def __init__(self, built: BuiltNetwork):
        self.built = built
        self.layout = lay = built.layout
        net = read_net(built.net_file, with_internal=True)
        edges = [e for e in net.getEdges(withInternal=False)]
        edges.sort(key=lambda e: e.getID())
        self.edge_ids: list[str] = [e.getID() for e in edges]
        self.index: dict[str, int] = {eid: i for i, eid in enumerate(self.edge_ids)}
        self.length = np.array([e.getLength() for e in edges])
        self.lanes = np.array([e.getLaneNumber() for e in edges], dtype=np.int64)
        self.speed = np.array([e.getSpeed() for e in edges])
        n = len(edges)
        # out[e, d] = index of the edge leaving e's end junction towards direction d, or -1;
        # via[e, d] = length of the junction crossing for it.
        self.out = -np.ones((n, 4), dtype=np.int64)
        self.via = np.zeros((n, 4))
        for i, e in enumerate(edges):
            for f, conns in e.getOutgoing().items():
                j = self.index[f.getID()]
                d = self._direction(f)
                crossing = min(net.getLane(c.getViaLaneID()).getLength() for c in conns if c.getViaLaneID())
                self.out[i, d], self.via[i, d] = j, crossing
        self.direction = np.array([self._direction(e) for e in edges], dtype=np.int64)
        nodes = sorted({e.getToNode().getID() for e in edges} | {e.getFromNode().getID() for e in edges})
        node_index = {nid: k for k, nid in enumerate(nodes)}
        self.from_node = np.array([node_index[e.getFromNode().getID()] for e in edges], dtype=np.int64)
        self.to_node = np.array([node_index[e.getToNode().getID()] for e in edges], dtype=np.int64)
        self.lane_shapes = {e.getID(): [np.array(l.getShape()) for l in e.getLanes()] for e in edges}
        xs = [xy for e in edges for xy in e.getShape()]
        self.bounds = (np.min(xs, axis=0), np.max(xs, axis=0))
        self.scale = float(lay.spacing * (lay.columns + lay.rows))  # distances are divided by it

        self.stations: dict[str, Station] = {}
        for kind, named in (("pickup", lay.pickups), ("dropoff", lay.dropoffs)):
            for name, aisle in named.items():
                i = self.index[edge_id(aisle)]
                start, end = station_span(lay, self.length[i])
                self.stations[name] = Station(name, kind, i, start, end, self.lane_point(i, 0, end))
        self.station_names = list(self.stations)
        self.named_starts = [StartPlace(name, self.index[edge_id(a)], 0, self.length[self.index[edge_id(a)]] / 2)
                             for name, a in lay.robots.items()]

    @staticmethod
    def _direction(edge) -> int:
        (x0, y0), (x1, y1) = edge.getFromNode().getCoord(), edge.getToNode().getCoord()
        return int(np.argmax(_DIR_VECTORS @ np.array([x1 - x0, y1 - y0])))

    def lane_point(self, edge: int, lane: int, pos: float) -> np.ndarray:
        shape = self.lane_shapes[self.edge_ids[edge]][lane]
        seg = np.diff(shape, axis=0)
        cum = np.concatenate([[0], np.cumsum(np.hypot(seg[:, 0], seg[:, 1]))])
        return np.array([np.interp(pos, cum, shape[:, 0]), np.interp(pos, cum, shape[:, 1])])

    def aisle_edges(self, aisle: Aisle) -> list[int]:
        """Both directed edges of an aisle."""
        return [self.index[edge_id(aisle)], self.index[edge_id((aisle[1], aisle[0]))]]

    def obstacle_places(self, obstacles: dict[str, Aisle]) -> list[tuple[str, int, int, float]]:
        """(vehicle id, edge, lane, pos): an obstacle fills every lane of both directions mid-aisle."""
        places = []
        for name, aisle in obstacles.items():
            for e in self.aisle_edges(aisle):
                for lane in range(self.lanes[e]):
                    places.append((f"{name}/{self.edge_ids[e]}/{lane}", e, lane, self.length[e] / 2 + 0.5))
        return places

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


class Routes:
    """Network distances to every station from every edge, avoiding blocked aisles.

    ``cost[s, f]`` is the driving distance from the *start* of edge f to station s's stop
    point, never entering a blocked edge (a robot already on one may still drive out).
    """

    def __init__(self, floor: Floor, blocked_edges: set[int]):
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

    def station_index(self, name: str) -> int:
        return self.floor.station_names.index(name)

    def via_directions(self, s: int, edge: np.ndarray, pos: np.ndarray) -> np.ndarray:
        """Distance to station s through each direction at the end of `edge`, shape (k, 4);
        infinite where there is no aisle that way or it is blocked."""
        fl = self.floor
        nxt = fl.out[edge]                                   # (k, 4)
        ok = (nxt >= 0) & ~self.is_blocked[np.maximum(nxt, 0)]
        rest = (fl.length[edge] - pos)[:, None] + fl.via[edge]
        return np.where(ok, rest + self.cost[s][np.maximum(nxt, 0)], UNREACHABLE)

    def distance(self, s: int, edge: np.ndarray, pos: np.ndarray) -> np.ndarray:
        """Distance from (edge, pos) to station s: straight on if it lies ahead on this edge."""
        st = self.floor.stations[self.floor.station_names[s]]
        ahead = (edge == st.edge) & (pos <= st.end + 0.5)
        around = self.via_directions(s, edge, pos).min(axis=1)
        return np.where(ahead, np.maximum(st.end - pos, 0.0), around)

    def best_direction(self, s: int, edge: int) -> int:
        return int(np.argmin(self.via_directions(s, np.array([edge]), np.array([0.0]))[0]))

    def path(self, s: int, edge: int, first_direction: int | None = None, max_edges: int = 3) -> list[int]:
        """Edges from `edge` on (inclusive): the first turn as given (if there is an aisle that
        way), then the shortest way to station s, and one edge past the station so that a
        SUMO route never ends at a stop."""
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
