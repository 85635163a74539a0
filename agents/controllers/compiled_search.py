"""The reservation planner's safe-interval A* (`reservation.plan_route`) compiled with numba.

At 160 robots nearly all of the planner's computing is this search, mostly in searches that
fail after their 8000 expansions; in Python each expansion costs some microseconds of heap
tuples, generators and dictionary look-ups. Compiled, the same search (the same order of
expansions, the same answer) runs over flat arrays. `reservation.plan_route_python` is the
search as it was written first; the tests hold the two to the same plans on random tables.

What the compiled search is handed (int64 arrays unless said otherwise):

  the aisle graph (`GraphArrays`, built once per `SegmentGraph`):
    succ_ptr, succ    node n's successors are succ[succ_ptr[n]:succ_ptr[n + 1]], in the
                      order of `SegmentGraph.succ` (the order the search pushes them in);
    resource, travel  per node; junction (bool) per node; capacity per resource;

  the reservation table (`StayArrays`, kept by `Reservations` beside its dictionaries):
    one row per stay added: slot_resource, slot_in, slot_out, slot_robot (the robot's
    code, -1 once the robot is removed), slot_open (1 for an open stay);
    latest[r]         the table's `latest` (a time after which nothing is reserved on r;
                      -INF when nothing is), as `Reservations.latest` has it;
    sharing (bool)    per robot code: the robots the searching robot may share its start
                      segment with.

  Each search first groups the live rows by resource (`_group`: a counting sort, so
  resource r's rows are order[ptr[r]:ptr[r + 1]]). The busy intervals of a one-robot
  resource, [t_in, t_out + CLEAR] of each stay as in `intervals.BusyIntervals`, are built
  the first time the search asks about it (`_Busy`): sorted by end with the earliest start
  of every suffix (so whether a stay fits and until when a robot may hold a segment are
  binary searches), and merged into disjoint blocks (where the free windows start).

The search's own state: the frontier is a binary heap of rows (f, tie, t_in, node, leg,
min_stay, parent), ordered as Python orders those tuples, so the expansions come in the
order of `heapq`; the expanded states (node, t_in, parent) are kept in arrays, and the
states already expanded, (node, t_in, leg), in an open-addressing hash set of int64 keys.
"""
from __future__ import annotations

import numpy as np
from numba import njit

CLEAR = 2        # as in reservation.py (imported from there would be circular)
HEADWAY = 1
INF = 10 ** 9
NONE_YET = np.int64(2 ** 62)   # "no interval": the float('inf') of `BusyIntervals`

FOUND, PARTIAL, NOT_FOUND = 0, 1, 2

# states of a resource's busy intervals within one search
UNBUILT, BUILT, SCAN = 0, 1, 2


class GraphArrays:
    """The search graph of a `SegmentGraph` as the compiled search reads it."""

    def __init__(self, graph):
        counts = [len(s) for s in graph.succ]
        self.succ_ptr = np.zeros(len(counts) + 1, np.int64)
        self.succ_ptr[1:] = np.cumsum(counts)
        self.succ = np.array([m for s in graph.succ for m in s], np.int64)
        self.resource = np.array(graph.resource, np.int64)
        self.travel = np.array(graph.travel, np.int64)
        self.junction = np.array([k == "junction" for k in graph.kind], np.bool_)
        self.capacity = np.array(graph.capacity, np.int64)
        self.time_to = {s: np.asarray(t, np.float64) for s, t in graph.time_to.items()}
        self._time_to_of: dict[tuple, np.ndarray] = {}

    def time_to_of(self, stations: tuple) -> np.ndarray:
        """Free-floor times to each of `stations` (a row each), as the search's heuristic reads them."""
        rows = self._time_to_of.get(stations)
        if rows is None:
            rows = self._time_to_of[stations] = np.stack([self.time_to[s] for s in stations])
        return rows


class StayArrays:
    """The reservation table's stays as rows of flat arrays (see the module docstring).
    A robot's rows are added in runs (one per `add`) and marked dead when it is removed;
    the dead rows are dropped once they outnumber the live ones."""

    def __init__(self, n_resources: int):
        self.rows = np.empty((256, 5), np.int64)   # resource, t_in, t_out, robot code, open
        self.n = 0
        self.dead = 0
        self.runs: dict[int, list[tuple[int, int]]] = {}   # robot code -> (first row, end) of its runs
        self.latest = np.full(n_resources, -INF, np.int64)

    def add(self, code: int, rows: list[tuple]):
        k = len(rows)
        if k == 0:
            return
        if self.n + k > len(self.rows):
            grown = np.empty((max(2 * len(self.rows), self.n + k), 5), np.int64)
            grown[:self.n] = self.rows[:self.n]
            self.rows = grown
        self.rows[self.n:self.n + k] = rows
        self.runs.setdefault(code, []).append((self.n, self.n + k))
        self.n += k

    def remove(self, code: int):
        for a, b in self.runs.pop(code, ()):
            self.rows[a:b, 3] = -1
            self.dead += b - a
        if self.dead > 1024 and 2 * self.dead > self.n:
            self._compact()

    def _compact(self):
        live = self.rows[:self.n, 3] >= 0
        new_index = np.cumsum(live) - 1
        self.runs = {code: [(int(new_index[a]), int(new_index[a]) + b - a) for a, b in runs]
                     for code, runs in self.runs.items()}
        kept = self.rows[:self.n][live]
        self.rows[:len(kept)] = kept
        self.n, self.dead = len(kept), 0


@njit(cache=True)
def _group(n_resources, rows, n):
    """Live rows grouped by resource: resource r's rows are order[ptr[r]:ptr[r + 1]]."""
    ptr = np.zeros(n_resources + 1, np.int64)
    for k in range(n):
        if rows[k, 3] >= 0:
            ptr[rows[k, 0] + 1] += 1
    for r in range(n_resources):
        ptr[r + 1] += ptr[r]
    fill = ptr[:-1].copy()
    order = np.empty(ptr[n_resources], np.int64)
    for k in range(n):
        if rows[k, 3] >= 0:
            r = rows[k, 0]
            order[fill[r]] = k
            fill[r] += 1
    return ptr, order


@njit(cache=True)
def _bisect_left(a, lo, hi, x):
    """The first index in a[lo:hi] (sorted) whose value is >= x (hi: none)."""
    while lo < hi:
        mid = (lo + hi) // 2
        if a[mid] < x:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True)
def _build_busy(r, ptr, order, rows, capacity, me, state, ends, min_start_from, block_start, block_end, n_blocks):
    """Resource r's busy intervals (`intervals.BusyIntervals`), laid out as the grouped rows
    from ptr[r] on: their ends sorted, the earliest start from each of them on, and the
    merged blocks (n_blocks[r] of them). state[r] becomes BUILT, or SCAN where the lookups
    do not apply (a station queue, or a segment with stays of the searching robot itself):
    there every stay is read, as `Reservations.fits` does."""
    a, b = ptr[r], ptr[r + 1]
    if capacity[r] != 1:
        state[r] = SCAN
        return
    for k in range(a, b):
        if rows[order[k], 3] == me:
            state[r] = SCAN
            return
    m = b - a
    starts = np.empty(m, np.int64)
    stops = np.empty(m, np.int64)
    for k in range(m):
        row = order[a + k]
        starts[k] = rows[row, 1]
        stops[k] = rows[row, 2] + CLEAR
    by_end = np.argsort(stops, kind="mergesort")
    for k in range(m):
        ends[a + k] = stops[by_end[k]]
    low = NONE_YET
    for k in range(m - 1, -1, -1):
        low = min(low, starts[by_end[k]])
        min_start_from[a + k] = low
    by_start = np.argsort(starts, kind="mergesort")
    nb = 0
    for k in range(m):
        s, e = starts[by_start[k]], stops[by_start[k]]
        if nb > 0 and s <= block_end[a + nb - 1] + 1:
            block_end[a + nb - 1] = max(block_end[a + nb - 1], e)
        else:
            block_start[a + nb] = s
            block_end[a + nb] = e
            nb += 1
    n_blocks[r] = nb
    state[r] = BUILT


@njit(cache=True)
def _earliest_start_ending_from(r, t, ptr, ends, min_start_from):
    """BusyIntervals.earliest_start_ending_from on resource r (NONE_YET: none)."""
    k = _bisect_left(ends, ptr[r], ptr[r + 1], t)
    return min_start_from[k] if k < ptr[r + 1] else NONE_YET


@njit(cache=True, inline="always")
def _foreign(robot, me, use_sharing, sharing):
    """Whether a stay of `robot` counts against `me`: another robot's, and not one it shares its start with."""
    return robot != me and not (use_sharing and sharing[robot])


@njit(cache=True)
def _fits_scan(r, t_in, t_out, open_, use_sharing, ptr, order, rows, capacity, me, sharing):
    """Reservations.fits read off every stay on r but the robot's own (and, with
    `use_sharing`, but those of the robots it shares its start with)."""
    end = t_out + CLEAR
    cap = capacity[r]
    a, b = ptr[r], ptr[r + 1]
    if cap == 1:
        for k in range(a, b):
            row = order[k]
            if not _foreign(rows[row, 3], me, use_sharing, sharing):
                continue
            if not (t_in > rows[row, 2] + CLEAR or rows[row, 1] > end):
                return False
        return True
    # a station queue: first in, first out, at most `cap` inside at once
    n_overlapping = 0
    for k in range(a, b):
        row = order[k]
        if not _foreign(rows[row, 3], me, use_sharing, sharing):
            continue
        o_in, o_out, o_open = rows[row, 1], rows[row, 2], rows[row, 4]
        if o_in <= t_in:
            if t_in < o_in + HEADWAY or (not open_ and t_out < o_out + HEADWAY):
                return False
        elif o_in < t_in + HEADWAY or (o_open == 0 and o_out < t_out + HEADWAY):
            return False
        if o_in <= end and o_out + CLEAR >= t_in:
            n_overlapping += 1
    if n_overlapping < cap:
        return True
    # at the start of the stay and wherever another overlapping stay begins after it
    for j in range(a - 1, b):
        if j < a:
            p = t_in
        else:
            row = order[j]
            if not _foreign(rows[row, 3], me, use_sharing, sharing):
                continue
            if not (rows[row, 1] <= end and rows[row, 2] + CLEAR >= t_in):
                continue
            p = max(t_in, rows[row, 1])
        inside = 0
        for k in range(a, b):
            row = order[k]
            if not _foreign(rows[row, 3], me, use_sharing, sharing):
                continue
            lo_, hi_ = rows[row, 1], rows[row, 2] + CLEAR
            if lo_ <= end and hi_ >= t_in and lo_ <= p <= hi_:
                inside += 1
        if inside >= cap:
            return False
    return True


@njit(cache=True)
def _in_file(r, t_in, t_out, ptr, order, rows, capacity, sharing):
    """Reservations.in_file: robots starting together in a station queue leave in file."""
    if capacity[r] == 1:
        return True
    for k in range(ptr[r], ptr[r + 1]):
        row = order[k]
        if not sharing[rows[row, 3]]:
            continue
        o_in, o_out, o_open = rows[row, 1], rows[row, 2], rows[row, 4]
        if (o_in < t_in and t_out < o_out + HEADWAY) or (o_in > t_in and o_open == 0 and o_out < t_out + HEADWAY):
            return False
    return True


@njit(cache=True)
def _window_starts(r, lo, hi, extra, ptr, block_start, block_end, n_blocks, out):
    """BusyIntervals.window_starts on resource r, written into `out`; how many."""
    a = ptr[r]
    nb = n_blocks[r]
    count = 0
    cur = lo
    m = _bisect_left(block_end, a, a + nb, lo)
    while m < a + nb:
        blocked_from = block_start[m] - extra
        if blocked_from > hi:
            break
        if cur < blocked_from:
            out[count] = cur
            count += 1
        cur = max(cur, block_end[m] + 1)
        if cur > hi:
            return count
        m += 1
    if cur <= hi:
        out[count] = cur
        count += 1
    return count


@njit(cache=True)
def _heap_less(i, j, hf, hrow):
    """Whether heap row i comes before row j, as Python compares the tuples."""
    if hf[i] != hf[j]:
        return hf[i] < hf[j]
    for c in range(6):
        if hrow[i, c] != hrow[j, c]:
            return hrow[i, c] < hrow[j, c]
    return False


@njit(cache=True)
def _heap_swap(i, j, hf, hrow):
    hf[i], hf[j] = hf[j], hf[i]
    for c in range(6):
        hrow[i, c], hrow[j, c] = hrow[j, c], hrow[i, c]


@njit(cache=True)
def _heap_up(k, hf, hrow):
    while k > 0:
        parent = (k - 1) // 2
        if not _heap_less(k, parent, hf, hrow):
            break
        _heap_swap(k, parent, hf, hrow)
        k = parent


@njit(cache=True)
def _heap_down(k, size, hf, hrow):
    while True:
        child = 2 * k + 1
        if child >= size:
            return
        if child + 1 < size and _heap_less(child + 1, child, hf, hrow):
            child += 1
        if not _heap_less(child, k, hf, hrow):
            return
        _heap_swap(k, child, hf, hrow)
        k = child


@njit(cache=True)
def _slot(key, mask):
    return np.int64((np.uint64(key) * np.uint64(0x9E3779B97F4A7C15)) >> np.uint64(20)) & mask


@njit(cache=True)
def _seen_has(key, keys, used, mask):
    k = _slot(key, mask)
    while used[k]:
        if keys[k] == key:
            return True
        k = (k + 1) & mask
    return False


@njit(cache=True)
def _seen_add(key, keys, used, mask):
    k = _slot(key, mask)
    while used[k]:
        if keys[k] == key:
            return
        k = (k + 1) & mask
    used[k] = True
    keys[k] = key


@njit(cache=True)
def reaches(succ_ptr, succ, resource, start, goals, closed):
    """SegmentGraph.reaches: a way from `start` through each goal in turn entering no node
    of a closed resource (closed: bool per resource)."""
    n = len(resource)
    seen = np.zeros(n, np.bool_)
    todo = np.empty(n, np.int64)
    for goal in goals:
        seen[:] = False
        seen[start] = True
        todo[0] = start
        size = 1
        while size > 0 and not seen[goal]:
            size -= 1
            node = todo[size]
            for k in range(succ_ptr[node], succ_ptr[node + 1]):
                m = succ[k]
                if not seen[m] and not closed[resource[m]]:
                    seen[m] = True
                    todo[size] = m
                    size += 1
        if not seen[goal]:
            return False
        start = goal
    return True


@njit(cache=True)
def search(succ_ptr, succ, resource, travel, junction, capacity, rows, n_rows, latest, me, sharing, has_sharing,
           start, t_start, stay0, leg0, h0, goal_node, dwell, time_to, after, horizon, max_expansions, max_wait,
           partial):
    """The loop of `reservation.plan_route_python`, state for state. Returns (outcome, the
    expanded states' node, t_in and parent arrays, the last state's index, and for FOUND the
    stay that ends the plan: node, t_in, length)."""
    n_res = len(capacity)
    n_nodes = len(resource)
    n_legs = len(goal_node)
    ptr, order = _group(n_res, rows, n_rows)
    n_grouped = max(1, len(order))
    state = np.zeros(n_res, np.int64)
    ends = np.empty(n_grouped, np.int64)
    min_start_from = np.empty(n_grouped, np.int64)
    block_start = np.empty(n_grouped, np.int64)
    block_end = np.empty(n_grouped, np.int64)
    n_blocks = np.zeros(n_res, np.int64)
    out = np.empty(max_wait + 2, np.int64)

    hf = np.empty(1024, np.float64)
    hrow = np.empty((1024, 6), np.int64)   # tie, t_in, node, leg, min_stay, parent
    size = 1
    hf[0] = t_start + h0
    hrow[0, 0], hrow[0, 1], hrow[0, 2], hrow[0, 3], hrow[0, 4], hrow[0, 5] = 0, t_start, start, leg0, stay0, -1
    p_node = np.empty(max_expansions, np.int64)
    p_t_in = np.empty(max_expansions, np.int64)
    p_parent = np.empty(max_expansions, np.int64)
    capacity_seen = 1
    while capacity_seen < 2 * max_expansions + 16:
        capacity_seen *= 2
    keys = np.empty(capacity_seen, np.int64)
    used = np.zeros(capacity_seen, np.bool_)
    mask = capacity_seen - 1
    key_t = n_nodes * (n_legs + 1)

    best_rest = 0.0
    best = -1
    limit = t_start + horizon
    counter = 0
    while size > 0 and counter < max_expansions:
        f = hf[0]
        t_in, node, leg, min_stay, parent = hrow[0, 1], hrow[0, 2], hrow[0, 3], hrow[0, 4], hrow[0, 5]
        size -= 1
        if size > 0:
            hf[0] = hf[size]
            for c in range(6):
                hrow[0, c] = hrow[size, c]
            _heap_down(0, size, hf, hrow)
        key = (t_in - t_start) * key_t + leg * n_nodes + node
        if _seen_has(key, keys, used, mask):
            continue
        _seen_add(key, keys, used, mask)
        me_ = counter
        p_node[me_], p_t_in[me_], p_parent[me_] = node, t_in, parent
        counter += 1
        r = resource[node]
        if partial and me_ > 0 and capacity[r] == 1 and not junction[node]:
            if state[r] == UNBUILT:
                _build_busy(r, ptr, order, rows, capacity, me, state, ends, min_start_from, block_start, block_end,
                            n_blocks)
            if state[r] == BUILT:
                fits = _earliest_start_ending_from(r, t_in, ptr, ends, min_start_from) > INF + CLEAR
            else:
                fits = _fits_scan(r, t_in, INF, False, False, ptr, order, rows, capacity, me, sharing)
            if fits:
                rest = f - t_in
                if best < 0 or rest < best_rest:
                    best_rest, best = rest, me_
        here_free_after = latest[r] if capacity[r] == 1 and node != start else INF
        hold = has_sharing and node == start and t_in == t_start
        lo = t_in + min_stay
        hi = min(lo + max_wait, limit)
        here_busy = False
        if here_free_after < INF and not hold:
            if state[r] == UNBUILT:
                _build_busy(r, ptr, order, rows, capacity, me, state, ends, min_start_from, block_start, block_end,
                            n_blocks)
            here_busy = state[r] == BUILT
        for s in range(succ_ptr[node], succ_ptr[node + 1]):
            nxt = succ[s]
            nleg = leg + 1 if nxt == goal_node[leg] else leg
            if nleg == n_legs:
                nstay = travel[nxt] + dwell[n_legs - 1]
                hn = 0.0
            else:
                nstay = travel[nxt] + (dwell[leg] if nleg > leg else 0)
                hn = time_to[nleg, nxt] + after[nleg]
                if not np.isfinite(hn):
                    continue
            last = nleg == n_legs
            rn = resource[nxt]
            if state[rn] == UNBUILT:
                _build_busy(rn, ptr, order, rows, capacity, me, state, ends, min_start_from, block_start, block_end,
                            n_blocks)
            # the exit times (reservation.exit_times)
            count = 0
            if here_busy and state[rn] == BUILT:
                breaks = max(lo, _earliest_start_ending_from(r, t_in, ptr, ends, min_start_from) - CLEAR)
                stop = breaks - 1 if breaks <= min(here_free_after, hi) else hi
                count = _window_starts(rn, lo, stop, nstay + CLEAR, ptr, block_start, block_end, n_blocks, out)
            else:
                next_free_after = latest[rn]
                was_free = False
                for t_out in range(lo, hi + 1):
                    if t_out <= here_free_after:
                        if not hold and state[r] == BUILT:
                            holds = _earliest_start_ending_from(r, t_in, ptr, ends, min_start_from) > t_out + CLEAR
                        else:
                            holds = _fits_scan(r, t_in, t_out, False, hold, ptr, order, rows, capacity, me, sharing)
                        if not holds:
                            break
                    if t_out > next_free_after:
                        free = True
                    elif state[rn] == BUILT:
                        free = (_earliest_start_ending_from(rn, t_out, ptr, ends, min_start_from)
                                > t_out + nstay + CLEAR)
                    else:
                        free = _fits_scan(rn, t_out, t_out + nstay, last, False, ptr, order, rows, capacity, me,
                                          sharing)
                    if free and hold:
                        free = _in_file(r, t_in, t_out, ptr, order, rows, capacity, sharing)
                    if free and not was_free:
                        out[count] = t_out
                        count += 1
                    was_free = free
                    if free and t_out > next_free_after and t_out > here_free_after:
                        break
            for w in range(count):
                t_out = out[w]
                if _seen_has((t_out - t_start) * key_t + nleg * n_nodes + nxt, keys, used, mask):
                    continue
                if last:   # arrived: the plan ends with the last dwell
                    return FOUND, p_node, p_t_in, p_parent, me_, nxt, t_out, nstay
                if size == len(hf):
                    hf2 = np.empty(2 * size, np.float64)
                    hrow2 = np.empty((2 * size, 6), np.int64)
                    hf2[:size] = hf
                    hrow2[:size] = hrow
                    hf, hrow = hf2, hrow2
                hf[size] = t_out + hn
                hrow[size, 0], hrow[size, 1], hrow[size, 2] = counter * 1000 + size, t_out, nxt
                hrow[size, 3], hrow[size, 4], hrow[size, 5] = nleg, nstay, me_
                size += 1
                _heap_up(size - 1, hf, hrow)
    if best < 0:
        return NOT_FOUND, p_node, p_t_in, p_parent, -1, -1, 0, 0
    return PARTIAL, p_node, p_t_in, p_parent, best, -1, 0, 0
