"""The compiled loops of sumo_env/kernels.py against plain reference formulas, pair by pair:
the same neighbour, bit for bit, on random fleets and on lattices (where equal distances and
neighbours exactly at sensor range are common)."""
import numpy as np
import pytest

from sumo_env import kernels


def reference_nearest(pos, heading, vel, other, other_vel, other_heading, radius, same_set):
    """Every pair looked at: within radius by squared distance (as a k-d tree counts it),
    nearest per quadrant, the lowest index among equals."""
    n = len(pos)
    dist, fx, fy = np.full((n, 4), np.inf), np.zeros((n, 4)), np.zeros((n, 4))
    closing, hx, hy = np.zeros((n, 4)), np.zeros((n, 4)), np.zeros((n, 4))
    best = -np.ones((n, 4), dtype=int)
    for i in range(n):
        for j in range(len(other)):
            if same_set and i == j:
                continue
            rx, ry = other[j, 0] - pos[i, 0], other[j, 1] - pos[i, 1]
            if rx * rx + ry * ry > radius * radius:
                continue
            d = np.hypot(rx, ry)
            h0, h1 = heading[i]
            x, y = rx * h0 + ry * h1, -rx * h1 + ry * h0
            q = (0 if x >= 0 else 1) if y >= 0 else (2 if x < 0 else 3)
            if best[i, q] >= 0 and not d < dist[i, q]:
                continue  # j rises, so an equal distance keeps the lower index
            dist[i, q], best[i, q], fx[i, q], fy[i, q] = d, j, x, y
            dv = other_vel[j] - vel[i]
            closing[i, q] = -(rx * dv[0] + ry * dv[1]) / d if d > 0 else 0.0
            if other_heading is not None:
                o0, o1 = other_heading[j]
                hx[i, q], hy[i, q] = o0 * h0 + o1 * h1, -o0 * h1 + o1 * h0
    return dist, fx, fy, closing, hx, hy, best >= 0


def fleet(rng, n, lattice):
    if lattice:  # robots on a 2-m lattice, heading along the axes: many equal distances
        pos = rng.integers(0, 12, size=(n, 2)).astype(float) * 2.0
        angle = rng.integers(0, 4, size=n) * np.pi / 2
    else:
        pos = rng.uniform(0, 40, size=(n, 2))
        angle = rng.uniform(0, 2 * np.pi, size=n)
    heading = np.stack([np.sin(angle), np.cos(angle)], axis=1)
    return pos, heading, heading * rng.uniform(0, 1, size=(n, 1))


@pytest.mark.parametrize("lattice", [False, True])
@pytest.mark.parametrize("seed", range(4))
def test_quadrant_nearest_is_the_reference(seed, lattice):
    rng = np.random.default_rng(seed)
    pos, heading, vel = fleet(rng, 60, lattice)
    other = rng.integers(0, 12, size=(15, 2)).astype(float) * 2.0
    for args in ((pos, heading, vel, pos, vel, heading, 10.0, True),
                 (pos, heading, vel, other, np.zeros_like(other), None, 10.0, False)):
        got = kernels.quadrant_nearest(*args[:5], np.zeros((0, 2)) if args[5] is None else args[5], *args[6:])
        want = reference_nearest(*args)
        for g, w in zip(got, want):
            np.testing.assert_array_equal(g, w)
        # where none was found the place and heading are +0, so that arctan2 gives the 0 of "none"
        found = got[-1]
        for g in got[1:3] + got[4:6]:
            assert not np.signbit(g[~found]).any() and not g[~found].any()
    if lattice:  # the lattice puts neighbours exactly at sensor range: they count
        dist = kernels.quadrant_nearest(pos, heading, vel, pos, vel, heading, 4.0, True)[0]
        assert (dist == 4.0).any()


def reference_foes(junction, approach, direction, eta, distance):
    n = len(junction)
    gap, foe_d, side = np.full(n, np.inf), np.full(n, np.inf), np.zeros(n)
    for i in range(n):
        foes = [j for j in range(n) if junction[j] == junction[i] and approach[j] != approach[i]]
        if foes:
            j = min(foes, key=lambda j: (abs(eta[j] - eta[i]), j))
            gap[i], foe_d[i] = eta[j] - eta[i], distance[j]
            rel = (direction[j] - direction[i]) % 4
            side[i] = 1.0 if rel == 3 else -1.0 if rel == 1 else 0.0
    return gap, foe_d, side


def reference_windows(junction, approach, arrive, leave):
    n = len(junction)
    wait, slack = np.zeros(n), np.full(n, np.inf)
    for i in range(n):
        for j in range(n):
            if junction[j] == junction[i] and approach[j] != approach[i]:
                if arrive[j] <= arrive[i]:
                    wait[i] = max(wait[i], leave[j] - arrive[i])
                else:
                    slack[i] = min(slack[i], arrive[j] - leave[i])
    return wait, slack


@pytest.mark.parametrize("seed", range(6))
def test_junction_kernels_are_the_reference(seed):
    rng = np.random.default_rng(seed)
    n = 50
    junction = rng.integers(0, 6, size=n)
    approach = rng.integers(0, 14, size=n)
    on_it = np.flatnonzero(rng.random(n) < 0.2)
    approach[on_it] = -1 - on_it   # robots on the junction: an approach of their own
    direction = rng.integers(0, 4, size=n)
    eta = rng.integers(0, 8, size=n).astype(float)   # whole seconds: many equal gaps
    distance = rng.uniform(0, 20, size=n)
    for g, w in zip(kernels.junction_foes(junction, approach, direction, eta, distance),
                    reference_foes(junction, approach, direction, eta, distance)):
        np.testing.assert_array_equal(g, w)
    leave = eta + rng.uniform(0, 5, size=n)
    for g, w in zip(kernels.junction_windows(junction, approach, eta, leave),
                    reference_windows(junction, approach, eta, leave)):
        np.testing.assert_array_equal(g, w)


@pytest.mark.parametrize("seed", range(3))
def test_step_kernels_are_their_numpy_formulas(seed):
    """The per-robot passes of the observation and the commands, against the numpy formulas
    they replaced, bit for bit, on random robots (a subset `idx` of a larger fleet)."""
    from sumo_env import actions as act
    rng = np.random.default_rng(seed)
    n_all, edges = 40, 30
    idx = np.sort(rng.choice(n_all, size=25, replace=False))
    x, y, speed = rng.uniform(0, 50, n_all), rng.uniform(0, 50, n_all), rng.uniform(0, 1.5, n_all)
    speed[rng.random(n_all) < 0.3] = 0.0
    angle = rng.uniform(0, 2 * np.pi, len(idx))
    head = np.stack([np.sin(angle), np.cos(angle)], axis=1)
    front, centre, vel = kernels.body_frames(x, y, speed, idx, head, 0.7)
    want_front = np.stack([x[idx], y[idx]], axis=1)
    np.testing.assert_array_equal(front, want_front)
    np.testing.assert_array_equal(centre, want_front - head * 0.7 / 2)
    np.testing.assert_array_equal(vel, head * speed[idx][:, None])

    length, from_node, to_node = rng.uniform(2, 12, edges), rng.integers(0, 9, edges), rng.integers(0, 9, edges)
    edge = rng.integers(0, edges, len(idx))
    pos = rng.uniform(0, 1, len(idx)) * length[edge]
    internal = rng.random(n_all) < 0.25
    got = kernels.junction_ahead(idx, edge, pos, internal, speed, length, from_node, to_node)
    on = internal[idx]
    edge_left = length[edge] - pos
    j_dist = np.where(on, 0.0, edge_left)
    want = (edge_left, j_dist, np.where(on, -1 - idx, edge), np.minimum(j_dist / np.maximum(speed[idx], 0.1), 600.0),
            np.where(on, from_node[edge], to_node[edge]))
    for g, w in zip(got, want):
        np.testing.assert_array_equal(g, w)

    command = rng.integers(0, act.N_ACTIONS, len(idx))
    target, lane_cmd, route_cmd = kernels.discrete_targets(command, speed, idx, 0.5 * 1.0, 0.9 * 1.0, 2 * 0.9 * 1.0)
    s, ln, r = act.decode(command)
    v = speed[idx]
    want_target = np.where(s == 0, v + 0.5, np.where(s == 1, v, np.where(s == 2, v - 0.9, v - 2 * 0.9)))
    for g, w in zip((target, lane_cmd, route_cmd), (want_target, ln, r)):
        np.testing.assert_array_equal(g, w)

    lane, lanes = rng.integers(0, 3, n_all), rng.integers(1, 4, edges)
    lane[idx] = np.minimum(lane[idx], lanes[edge] - 1)
    docking, dwelling = rng.random(len(idx)) < 0.2, rng.random(len(idx)) < 0.2
    route_ok = rng.random((len(idx), 4)) < 0.6
    changeable = ~internal[idx] & ~docking & ~dwelling
    np.testing.assert_array_equal(
        kernels.discrete_masks(idx, edge, lane, internal, lanes, docking, dwelling, route_ok, np.zeros(n_all, dtype=bool)),
        act.masks(changeable & (lane[idx] < lanes[edge] - 1), changeable & (lane[idx] > 0), route_ok,
                  speed_free=~docking & ~dwelling))


def test_store_state_puts_each_robot_in_its_row():
    from sumo_env.simulation import empty_state
    st = empty_state(6)
    rows = np.array([4, 1, 3])
    xy = np.array([[1.5, 2.5], [3.0, 4.0], [5.0, 6.0]])
    numbers = np.array([[90.0, 180.0, 270.0], [1.0, 0.5, 0.0], [0.1, -0.2, 0.0], [10.0, 20.0, 30.0],
                        [2.0, 3.0, 4.0], [0.0, 2.0, 1.0]])
    kernels.store_state(rows, xy, numbers, st["x"], st["y"], st["angle"], st["speed"], st["accel"],
                        st["odometer"], st["pos"], st["lane"])
    for k, i in enumerate(rows):
        assert (st["x"][i], st["y"][i]) == tuple(xy[k])
        assert (st["angle"][i], st["speed"][i], st["accel"][i], st["odometer"][i], st["pos"][i]) == tuple(numbers[:5, k])
        assert st["lane"][i] == int(numbers[5, k])
    assert not st["x"][[0, 2, 5]].any()


@pytest.mark.parametrize("seed", range(4))
def test_blockers_follow_the_robot_ahead_as_the_stable_sorts_did(seed):
    """gridlock._blockers orders the robots by aisle, lane and place (ties by index) with one
    sort and a pass per lane; the robot ahead must be the one three stable sorts find."""
    from sumo_env.gridlock import FOLLOW_GAP, _blockers
    rng = np.random.default_rng(seed)
    n = 80
    edge, lane = rng.integers(0, 6, n), rng.integers(0, 3, n)
    pos = rng.integers(0, 12, n).astype(float) * 0.5     # half-metre places: many robots at one place
    internal, on_floor = rng.random(n) < 0.1, rng.random(n) < 0.9
    standing = np.ones(n, dtype=bool)
    none = np.full(n, -1)
    got = _blockers(edge, lane, pos, internal, on_floor, standing, 0.7, 0.3, none, np.full(6, -1))
    a = np.flatnonzero(on_floor & ~internal)
    for key in (pos, lane, edge):
        a = a[np.argsort(key[a], kind="stable")]
    want = np.arange(n)
    for b, c in zip(a[:-1], a[1:]):
        if edge[b] == edge[c] and lane[b] == lane[c] and pos[c] - 0.7 - pos[b] <= 0.3 + FOLLOW_GAP:
            want[b] = c
    np.testing.assert_array_equal(got, want)
