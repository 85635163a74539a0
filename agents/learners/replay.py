"""Experience replay: a uniform ring buffer and proportional prioritized replay.

Transitions are stored compactly in preallocated numpy arrays: observations as float16
(the features are normalised to a few units, so 3 significant digits are plenty), action
masks as packed bits. Prioritized replay (Schaul et al. 2016, proportional variant) keeps
the priorities p_i^alpha in a sum tree, so sampling and updating cost O(log n) each and
are vectorised over the batch; the tree's descent and repair run compiled (numba), one
loop over the batch instead of a dozen numpy calls for each of its ~18 levels.
"""
from __future__ import annotations

import numpy as np
from numba import njit

FIELDS = ("obs", "action", "reward", "next_obs", "next_mask", "done", "discount", "told")
UNLABELLED = -1   # "told" where no teacher labelled the transition


@njit(cache=True)
def _set_leaves(tree, node, value, depth):
    """Write the leaves, then each level's parents from their two children (left + right,
    the sum numpy's pairwise reduction gives for two), level by level as in numpy."""
    n = node.shape[0]
    at = node.copy()
    for k in range(n):
        tree[at[k]] = value[k]
    for _ in range(depth):
        for k in range(n):
            at[k] >>= 1
            parent = at[k]
            tree[parent] = tree[2 * parent] + tree[2 * parent + 1]


@njit(cache=True)
def _descend(tree, mass, depth, size, capacity):
    """Per value of `mass`: the leaf where the prefix sums reach it (one descent each)."""
    n = mass.shape[0]
    out = np.empty(n, dtype=np.int64)
    for k in range(n):
        m, node = mass[k], 1
        for _ in range(depth):
            node <<= 1
            left = tree[node]
            if m > left:
                m -= left
                node += 1
        out[k] = min(node - size, capacity - 1)
    return out


class SumTree:
    """A binary tree whose leaves hold priorities and whose inner nodes hold sums."""

    def __init__(self, capacity: int):
        self.capacity = int(capacity)
        self.size = 1
        while self.size < self.capacity:
            self.size *= 2
        self.depth = self.size.bit_length() - 1  # levels below the root
        self.tree = np.zeros(2 * self.size)

    @property
    def total(self) -> float:
        return float(self.tree[1])

    def update(self, index: np.ndarray, value: np.ndarray):
        """Set leaves `index` to `value` (in order: the last write wins for a repeated index)
        and repair the sums above them, one level at a time (every leaf is at the same depth;
        a parent listed twice just gets the same sum twice)."""
        index = np.asarray(index, dtype=np.int64)
        _set_leaves(self.tree, index + self.size, np.asarray(value, dtype=float), self.depth)

    def find(self, mass: np.ndarray) -> np.ndarray:
        """Leaf indices where the prefix sums reach `mass` (one descent per value)."""
        return _descend(self.tree, np.asarray(mass, dtype=float), self.depth, self.size, self.capacity)

    def leaves(self, index: np.ndarray) -> np.ndarray:
        return self.tree[np.asarray(index, dtype=np.int64) + self.size]


class UniformReplay:
    """A ring buffer of transitions, sampled uniformly."""

    prioritized = False

    def __init__(self, capacity: int, obs_size: int, mask_size: int, action_shape=(), action_dtype=np.int64,
                 seed: int | None = None):
        self.capacity = int(capacity)
        self.mask_size = int(mask_size)
        self.obs = np.zeros((self.capacity, obs_size), dtype=np.float16)
        self.next_obs = np.zeros((self.capacity, obs_size), dtype=np.float16)
        self.next_mask = np.zeros((self.capacity, (mask_size + 7) // 8), dtype=np.uint8)
        self.action = np.zeros((self.capacity, *action_shape), dtype=action_dtype)
        self.reward = np.zeros(self.capacity, dtype=np.float32)
        self.done = np.zeros(self.capacity, dtype=np.float32)
        self.discount = np.zeros(self.capacity, dtype=np.float32)  # gamma^n of an n-step transition
        # teacher_margin: the teacher's action on obs, labelled by the worker that made it
        self.told = np.full(self.capacity, UNLABELLED, dtype=np.int16)
        self.cursor = 0
        self.count = 0
        self.added = 0
        self.rng = np.random.default_rng(seed)

    def __len__(self):
        return self.count

    @property
    def nbytes(self) -> int:
        return sum(getattr(self, f).nbytes for f in FIELDS)

    def add(self, batch: dict) -> np.ndarray:
        """Store a batch of transitions (dict of arrays with a leading batch axis)."""
        n = len(batch["reward"])
        if n == 0:
            return np.zeros(0, dtype=np.int64)
        self.added += n
        if n > self.capacity:  # only the newest fit
            batch = {k: v[-self.capacity:] for k, v in batch.items()}
            n = self.capacity
        index = (self.cursor + np.arange(n)) % self.capacity
        self.obs[index] = batch["obs"]
        self.next_obs[index] = batch["next_obs"]
        self.next_mask[index] = np.packbits(np.asarray(batch["next_mask"], dtype=bool), axis=1)
        self.action[index] = batch["action"]
        self.reward[index] = batch["reward"]
        self.done[index] = batch["done"]
        self.discount[index] = batch["discount"]
        self.told[index] = batch["told"] if "told" in batch else UNLABELLED
        self.cursor = int((self.cursor + n) % self.capacity)
        self.count = min(self.count + n, self.capacity)
        return index

    def _gather(self, index: np.ndarray) -> dict:
        return {
            "obs": self.obs[index].astype(np.float32),
            "action": self.action[index],
            "reward": self.reward[index],
            "next_obs": self.next_obs[index].astype(np.float32),
            "next_mask": np.unpackbits(self.next_mask[index], axis=1, count=self.mask_size).astype(bool),
            "done": self.done[index],
            "discount": self.discount[index],
            "told": self.told[index].astype(np.int64),
            "index": index,
        }

    def sample(self, batch_size: int, beta: float = 0.0) -> dict:
        index = self.rng.integers(0, self.count, size=batch_size)
        batch = self._gather(index)
        batch["weight"] = np.ones(batch_size, dtype=np.float32)
        return batch

    def update_priorities(self, index, td_error):
        """Uniform replay has no priorities."""

    def state(self) -> dict:
        """Everything needed to rebuild the buffer exactly (for checkpoints)."""
        keep = {f: getattr(self, f)[: self.count].copy() for f in FIELDS}
        return {"fields": keep, "cursor": self.cursor, "count": self.count, "added": self.added,
                "rng": self.rng.bit_generator.state}

    def load_state(self, state: dict):
        for f, arr in state["fields"].items():
            getattr(self, f)[: len(arr)] = arr
        self.cursor, self.count, self.added = state["cursor"], state["count"], state["added"]
        self.rng.bit_generator.state = state["rng"]


class PrioritizedReplay(UniformReplay):
    """Proportional prioritized replay: P(i) = p_i^alpha / sum p^alpha, p_i = |delta_i| + eps,
    with importance weights w_i = (N P(i))^-beta / max w. New transitions get the highest
    priority seen so far, so each is replayed at least about once."""

    prioritized = True

    def __init__(self, capacity: int, obs_size: int, mask_size: int, action_shape=(), action_dtype=np.int64,
                 alpha: float = 0.6, eps: float = 1e-3, seed: int | None = None):
        super().__init__(capacity, obs_size, mask_size, action_shape, action_dtype, seed)
        self.alpha, self.eps = float(alpha), float(eps)
        self.tree = SumTree(self.capacity)
        self.max_priority = 1.0

    def add(self, batch: dict) -> np.ndarray:
        index = super().add(batch)
        if len(index):
            self.tree.update(index, np.full(len(index), self.max_priority ** self.alpha))
        return index

    def sample(self, batch_size: int, beta: float = 0.4) -> dict:
        total = self.tree.total
        # stratified: one draw from each of batch_size equal slices of the total mass
        edges = np.arange(batch_size) * (total / batch_size)
        mass = edges + self.rng.random(batch_size) * (total / batch_size)
        index = self.tree.find(np.minimum(mass, total * (1 - 1e-12)))
        index = np.minimum(index, self.count - 1)
        batch = self._gather(index)
        prob = self.tree.leaves(index) / total
        weight = (self.count * np.maximum(prob, 1e-12)) ** (-beta)
        batch["weight"] = (weight / weight.max()).astype(np.float32)
        return batch

    def update_priorities(self, index, td_error):
        p = np.abs(np.asarray(td_error, dtype=float)) + self.eps
        self.max_priority = max(self.max_priority, float(p.max()))
        self.tree.update(index, p ** self.alpha)

    def state(self) -> dict:
        s = super().state()
        s["priorities"] = self.tree.leaves(np.arange(self.count))
        s["max_priority"] = self.max_priority
        return s

    def load_state(self, state: dict):
        super().load_state(state)
        self.tree = SumTree(self.capacity)
        if self.count:
            self.tree.update(np.arange(self.count), state["priorities"])
        self.max_priority = state["max_priority"]


def make_replay(prioritized: bool, capacity: int, obs_size: int, mask_size: int, action_shape=(),
                action_dtype=np.int64, alpha: float = 0.6, seed: int | None = None) -> UniformReplay:
    if prioritized:
        return PrioritizedReplay(capacity, obs_size, mask_size, action_shape, action_dtype, alpha=alpha, seed=seed)
    return UniformReplay(capacity, obs_size, mask_size, action_shape, action_dtype, seed=seed)
