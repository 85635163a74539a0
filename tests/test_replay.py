"""Replay buffers: the sum tree's arithmetic, proportional sampling, compact storage."""
import numpy as np
import pytest

from agents.learners.replay import PrioritizedReplay, SumTree, UniformReplay


def transitions(n, obs_size=5, mask_size=48, start=0):
    rng = np.random.default_rng(start)
    return {"obs": np.full((n, obs_size), start, dtype=np.float32) + np.arange(n)[:, None],
            "action": np.arange(start, start + n) % mask_size,
            "reward": np.arange(start, start + n, dtype=np.float32),
            "next_obs": rng.normal(size=(n, obs_size)).astype(np.float32),
            "next_mask": rng.random((n, mask_size)) < 0.5,
            "done": (np.arange(n) % 3 == 0).astype(np.float32),
            "discount": np.full(n, 0.99 ** 3, dtype=np.float32)}


def test_sum_tree_prefix_search_matches_cumsum():
    rng = np.random.default_rng(0)
    tree = SumTree(37)
    values = rng.random(37)
    tree.update(np.arange(37), values)
    assert tree.total == pytest.approx(values.sum())
    mass = rng.random(500) * values.sum()
    expected = np.searchsorted(np.cumsum(values), mass)
    np.testing.assert_array_equal(tree.find(mass), expected)


def test_sum_tree_repeated_index_keeps_the_last_value():
    tree = SumTree(8)
    tree.update(np.array([3, 3, 5]), np.array([1.0, 4.0, 2.0]))
    assert tree.leaves(np.array([3, 5])).tolist() == [4.0, 2.0]
    assert tree.total == pytest.approx(6.0)


def test_prioritized_sampling_is_proportional_to_priority():
    buf = PrioritizedReplay(4, obs_size=5, mask_size=48, alpha=1.0, eps=0.0, seed=1)
    buf.add(transitions(4))
    buf.update_priorities(np.arange(4), np.array([1.0, 2.0, 3.0, 4.0]))
    counts = np.zeros(4)
    for _ in range(2000):
        counts += np.bincount(buf.sample(10, beta=1.0)["index"], minlength=4)
    np.testing.assert_allclose(counts / counts.sum(), [0.1, 0.2, 0.3, 0.4], atol=0.015)


def test_importance_weights_undo_the_sampling_bias():
    buf = PrioritizedReplay(4, obs_size=5, mask_size=48, alpha=1.0, eps=0.0, seed=1)
    buf.add(transitions(4))
    buf.update_priorities(np.arange(4), np.array([1.0, 2.0, 3.0, 4.0]))
    b = buf.sample(64, beta=1.0)
    # w_i ~ 1 / P(i), normalised by the largest: the rarest (priority 1) gets weight 1
    expected = 1.0 / np.array([1.0, 2.0, 3.0, 4.0])[b["index"]]
    np.testing.assert_allclose(b["weight"], expected / expected.max(), rtol=1e-5)


def test_new_transitions_get_the_highest_priority_seen():
    buf = PrioritizedReplay(8, obs_size=5, mask_size=48, alpha=1.0, eps=0.0)
    buf.add(transitions(2))
    buf.update_priorities(np.array([0, 1]), np.array([5.0, 0.5]))
    index = buf.add(transitions(1, start=2))
    assert buf.tree.leaves(index)[0] == pytest.approx(5.0)


def test_ring_buffer_wraps_and_stores_compactly():
    buf = UniformReplay(10, obs_size=5, mask_size=48, seed=0)
    data = transitions(15)
    buf.add(data)
    assert len(buf) == 10 and buf.added == 15
    assert sorted(buf.reward.tolist()) == list(range(5, 15))  # the oldest five were overwritten
    assert buf.obs.dtype == np.float16 and buf.next_mask.shape == (10, 6)  # 48 mask bits in 6 bytes
    b = buf._gather(np.arange(10))
    pos = b["reward"].astype(int)
    np.testing.assert_array_equal(b["next_mask"], data["next_mask"][pos])
    np.testing.assert_allclose(b["obs"], data["obs"][pos], rtol=1e-3)
    np.testing.assert_array_equal(b["action"], data["action"][pos])


def test_state_round_trip_restores_buffer_and_sampling():
    a = PrioritizedReplay(16, obs_size=5, mask_size=48, seed=3)
    a.add(transitions(12))
    a.update_priorities(np.arange(12), np.linspace(0.1, 3, 12))
    b = PrioritizedReplay(16, obs_size=5, mask_size=48, seed=99)
    b.load_state(a.state())
    sa, sb = a.sample(8, 0.5), b.sample(8, 0.5)
    np.testing.assert_array_equal(sa["index"], sb["index"])
    np.testing.assert_allclose(sa["weight"], sb["weight"])


def test_sum_tree_holds_exact_sums_after_unsorted_repeated_updates():
    """Every inner node is exactly the sum of its two children (recomputed here level by
    level), whatever order and repetitions the updates came in."""
    rng = np.random.default_rng(5)
    tree = SumTree(100)
    expected = np.zeros(tree.size)
    for _ in range(30):
        index = rng.integers(0, 100, size=rng.integers(1, 40))
        value = rng.random(len(index))
        tree.update(index, value)
        for i, v in zip(index, value):
            expected[i] = v
    np.testing.assert_array_equal(tree.tree[tree.size:], expected)
    level = expected
    node = tree.size
    while node > 1:
        level = level[0::2] + level[1::2]
        node //= 2
        np.testing.assert_array_equal(tree.tree[node:2 * node], level)
