"""Safe-interval lookups on a one-robot segment (a cell or a junction): the reservation
table's answers in O(log n) instead of a scan of every stay (`reservation.py`).

A stay [t_in, t_out] keeps a one-robot segment busy over [t_in, t_out + CLEAR]. Another
stay [a, b] fits beside it when a > t_out + CLEAR or t_in > b + CLEAR, that is, when its
own busy time [a, b + CLEAR] meets none. The search asks two things many times over:
  - whether one stay fits (`fits`),
  - for a robot waiting in a segment and then moving on: until when it may hold the
    segment it is in (`earliest_start_ending_from`), and at which exit times the next
    segment's free windows start (`window_starts`).
Both are answered from the busy intervals sorted by their end (with the smallest start
of every suffix) and the same intervals merged into disjoint blocks."""
from __future__ import annotations

from bisect import bisect_left


class BusyIntervals:
    """The busy times [start, end] of the stays on one one-robot segment."""

    __slots__ = ("ends", "min_start_from", "block_starts", "block_ends")

    def __init__(self, busy: list[tuple[int, int]]):
        by_end = sorted(busy, key=lambda x: x[1])
        self.ends = [b for _, b in by_end]
        # min_start_from[k]: the earliest start among the intervals k, k+1, ... by end
        self.min_start_from = [0] * (len(by_end) + 1)
        self.min_start_from[-1] = float("inf")
        for k in range(len(by_end) - 1, -1, -1):
            self.min_start_from[k] = min(by_end[k][0], self.min_start_from[k + 1])
        # disjoint blocks (touching ones merged: no whole second free between them)
        starts, ends = [], []
        for a, b in sorted(busy):
            if starts and a <= ends[-1] + 1:
                ends[-1] = max(ends[-1], b)
            else:
                starts.append(a)
                ends.append(b)
        self.block_starts, self.block_ends = starts, ends

    def earliest_start_ending_from(self, t: int):
        """The earliest start of an interval that ends at t or later (inf: none)."""
        return self.min_start_from[bisect_left(self.ends, t)]

    def fits(self, a: int, b_busy: int) -> bool:
        """Whether busy time [a, b_busy] meets no interval."""
        return self.earliest_start_ending_from(a) > b_busy

    def window_starts(self, lo: int, hi: int, extra: int):
        """The times t in [lo, hi] at which a free window starts for a stay entered at t
        whose busy time is [t, t + extra]: t is free and t - 1 is not (or t == lo)."""
        starts, ends = self.block_starts, self.block_ends
        cur = lo
        for m in range(bisect_left(ends, lo), len(ends)):
            blocked_from = starts[m] - extra
            if blocked_from > hi:
                break
            if cur < blocked_from:
                yield cur
            cur = max(cur, ends[m] + 1)
            if cur > hi:
                return
        if cur <= hi:
            yield cur
