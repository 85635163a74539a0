"""The learners' update rules on hand-made batches: Double-DQN's target, the action mask,
DDPG and TD3 changing their policy, checkpoints round-tripping."""
import copy

import numpy as np
import pytest
import torch

from agents.training import checkpoint
from agents.learners import make_learner
from agents.training.config import make_config
from sumo_env.actions import CONTINUOUS_SIZE, N_ACTIONS

from sumo_env import OBS_SIZE as OBS  # noqa: E402


def batch(n=32, seed=0, discrete=True, mask_fill=True):
    rng = np.random.default_rng(seed)
    return {"obs": rng.normal(size=(n, OBS)).astype(np.float32),
            "action": (rng.integers(0, N_ACTIONS, n) if discrete
                       else rng.uniform(-1, 1, (n, CONTINUOUS_SIZE)).astype(np.float32)),
            "reward": rng.normal(size=n).astype(np.float32),
            "next_obs": rng.normal(size=(n, OBS)).astype(np.float32),
            "next_mask": np.full((n, N_ACTIONS if discrete else 4), mask_fill),
            "done": np.zeros(n, dtype=np.float32), "discount": np.full(n, 0.99, dtype=np.float32),
            "weight": np.ones(n, dtype=np.float32)}


def fix_q(net, row):
    """Q(s, .) = a fixed row, whatever s (a joint head with zero weights and the row as its
    bias): lets a test read off the target."""
    last = net.head[-1]
    with torch.no_grad():
        last.weight.zero_()
        last.bias.copy_(torch.as_tensor(row, dtype=torch.float32))


def dqn_target(double: bool, mask):
    cfg = make_config(overrides={"algo": "ddqn" if double else "dqn", "gamma": 0.5, "q_head": "joint"})
    learner = make_learner(cfg, OBS)
    online = np.zeros(N_ACTIONS)
    online[5], online[7] = 10.0, 1.0      # online net prefers action 5, then 7
    target = np.zeros(N_ACTIONS)
    target[5], target[7], target[9] = 2.0, 4.0, 100.0
    fix_q(learner.q, online)
    fix_q(learner.q_target, target)
    b = batch(1)
    b["reward"][:] = 0.0
    b["discount"][:] = cfg.gamma
    b["next_mask"] = mask[None, :]
    # y = r + gamma * value of s'; read it back through the TD error with Q(s, a) = online[a]
    b["action"][:] = 0
    info = learner.update(b)
    return float(info["td_error"][0]) / cfg.gamma  # |y - 0| / gamma


def test_double_dqn_scores_the_online_choice_with_the_target_net():
    mask = np.ones(N_ACTIONS, dtype=bool)
    mask[9] = False                       # the target's best action is not allowed
    assert dqn_target(double=True, mask=mask) == pytest.approx(2.0)   # Q_target(s', argmax Q_online) = Q_target[5]
    assert dqn_target(double=False, mask=mask) == pytest.approx(4.0)  # max over allowed of Q_target = [7]


def test_the_mask_binds_in_the_target_and_when_acting():
    mask = np.ones(N_ACTIONS, dtype=bool)
    mask[5] = False                       # online favourite masked: next best online is 7
    assert dqn_target(double=True, mask=mask) == pytest.approx(4.0)
    learner = make_learner(make_config(), OBS)
    rng = np.random.default_rng(0)
    obs = np.random.default_rng(1).normal(size=(200, OBS)).astype(np.float32)
    allowed = np.zeros((200, N_ACTIONS), dtype=np.int8)
    allowed[:, [3, 17, 40]] = 1
    for eps in (0.0, 0.5, 1.0):
        assert set(learner.act(obs, allowed, eps, rng)) <= {3, 17, 40}


@pytest.mark.parametrize("double", [True, False])
def test_a_next_state_with_no_allowed_action_does_not_bootstrap(double):
    """A robot with nothing allowed in s' (a row of the mask all false) gets y = r, beside
    one that bootstraps as usual in the same batch."""
    cfg = make_config(overrides={"algo": "ddqn" if double else "dqn", "gamma": 0.5, "q_head": "joint"})
    learner = make_learner(cfg, OBS)
    fix_q(learner.q, np.zeros(N_ACTIONS))
    fix_q(learner.q_target, np.full(N_ACTIONS, 8.0))
    b = batch(2)
    b["reward"][:] = 1.0
    b["discount"][:] = cfg.gamma
    b["next_mask"][0] = False
    b["action"][:] = 0
    np.testing.assert_allclose(learner.update(b)["td_error"], [1.0, 1.0 + 0.5 * 8.0], rtol=1e-6)


def test_terminal_transitions_do_not_bootstrap():
    learner = make_learner(make_config(overrides={"gamma": 0.9, "q_head": "joint"}), OBS)
    fix_q(learner.q, np.zeros(N_ACTIONS))
    fix_q(learner.q_target, np.full(N_ACTIONS, 50.0))
    b = batch(2)
    b["reward"][:] = 1.0
    b["discount"][:] = 0.9
    b["done"][:] = [1.0, 0.0]
    info = learner.update(b)
    np.testing.assert_allclose(info["td_error"], [1.0, 1.0 + 0.9 * 50.0], rtol=1e-5)


def test_soft_target_update_moves_by_tau():
    learner = make_learner(make_config(overrides={"tau": 0.25}), OBS)
    before = [p.detach().clone() for p in learner.q_target.parameters()]
    learner.update(batch())
    for t, o, b in zip(learner.q_target.parameters(), learner.q.parameters(), before):
        torch.testing.assert_close(t, b + 0.25 * (o.detach() - b))


def test_dqn_hard_copies_its_target_every_period():
    learner = make_learner(make_config(overrides={"algo": "dqn", "target_period": 3}), OBS)
    assert learner.cfg.target_update == "hard" and learner.cfg.replay == "uniform"
    first = [p.detach().clone() for p in learner.q_target.parameters()]
    for _ in range(2):
        learner.update(batch())
    assert all(torch.equal(a, b) for a, b in zip(first, learner.q_target.parameters()))
    learner.update(batch())
    assert all(torch.equal(a, b) for a, b in zip(learner.q.parameters(), learner.q_target.parameters()))


@pytest.mark.parametrize("algo", ["ddpg", "td3"])
def test_actor_critic_updates_change_the_policy(algo):
    torch.manual_seed(0)
    learner = make_learner(make_config(overrides={"algo": algo}), OBS)
    obs = batch(16, seed=5, discrete=False)["obs"]
    before = learner.act(obs, np.ones((16, 4)), 0.0, np.random.default_rng(0))
    for k in range(6):
        info = learner.update(batch(64, seed=k, discrete=False))
        assert np.isfinite(info["loss"]) and info["td_error"].shape == (64,)
    after = learner.act(obs, np.ones((16, 4)), 0.0, np.random.default_rng(0))
    assert after.shape == (16, CONTINUOUS_SIZE) and np.abs(after).max() <= 1.0
    assert np.abs(after - before).max() > 1e-4
    assert len(learner.critics) == (2 if algo == "td3" else 1)


def test_td3_delays_its_actor():
    learner = make_learner(make_config(overrides={"algo": "td3", "policy_delay": 3}), OBS)
    start = [p.detach().clone() for p in learner.actor.parameters()]
    learner.update(batch(32, discrete=False))
    learner.update(batch(32, seed=1, discrete=False))
    assert all(torch.equal(a, b) for a, b in zip(start, learner.actor.parameters()))
    learner.update(batch(32, seed=2, discrete=False))
    assert not all(torch.equal(a, b) for a, b in zip(start, learner.actor.parameters()))


@pytest.mark.parametrize("algo", ["ddqn", "td3"])
def test_checkpoint_round_trip_gives_the_same_greedy_actions(tmp_path, algo):
    cfg = make_config(overrides={"algo": algo})
    learner = make_learner(cfg, OBS)
    for k in range(3):
        learner.update(batch(32, seed=k, discrete=algo == "ddqn"))
    path = tmp_path / "c.pt"
    checkpoint.save(path, cfg=cfg.to_dict(), obs_size=OBS, learner_state=learner.state_dict(), progress={})
    payload = checkpoint.load(path, obs_size=OBS, algo=algo)
    other = make_learner(make_config(payload["config"]), OBS)
    other.load_state_dict(payload["learner"])
    obs = batch(50, seed=9)["obs"]
    mask = np.ones((50, N_ACTIONS if algo == "ddqn" else 4), dtype=np.int8)
    rng = np.random.default_rng(0)
    np.testing.assert_array_equal(learner.act(obs, mask, 0.0, rng), other.act(obs, mask, 0.0, rng))
    assert not list(tmp_path.glob(".*.tmp"))  # the temporary file was renamed away


def test_bad_checkpoints_are_refused_in_one_line(tmp_path):
    cfg = make_config()
    learner = make_learner(cfg, OBS)
    good = tmp_path / "good.pt"
    checkpoint.save(good, cfg=cfg.to_dict(), obs_size=OBS, learner_state=learner.policy_state(), progress={},
                    policy_only=True)
    truncated = tmp_path / "truncated.pt"
    truncated.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    garbage = tmp_path / "garbage.pt"
    garbage.write_bytes(b"not a checkpoint at all")
    cases = [(tmp_path / "missing.pt", {}, "does not exist"),
             (truncated, {}, "truncated or corrupt"),
             (garbage, {}, "truncated or corrupt"),
             (good, {"obs_size": OBS + 162}, f"expects observations of {OBS} values"),
             (good, {"algo": "td3"}, "holds a ddqn learner"),
             (good, {"need_full": True}, "cannot resume")]
    for path, kwargs, words in cases:
        with pytest.raises(checkpoint.CheckpointError) as e:
            checkpoint.load(path, **kwargs)
        assert words in str(e.value) and "\n" not in str(e.value)


def test_conv_encoder_reads_the_occupancy_grid():
    cfg = make_config(overrides={"occupancy_patch": 9, "encoder": "conv"})
    size = OBS + 2 * 81
    learner = make_learner(cfg, size)
    b = batch(16)
    for key in ("obs", "next_obs"):
        b[key] = np.concatenate([b[key], np.zeros((16, 162), dtype=np.float32)], axis=1)
    assert np.isfinite(learner.update(b)["loss"])
    obs = b["obs"][:1].copy()
    with torch.no_grad():
        empty = learner.q(torch.as_tensor(obs))
        obs[0, OBS + 40] = 1.0  # a robot in the middle of the grid
        occupied = learner.q(torch.as_tensor(obs))
    assert not torch.allclose(empty, occupied)


def test_factored_head_is_value_plus_centred_advantages():
    """The one-matrix form of the dueling head gives Q = V + sum_k (A_k - mean A_k) with
    the joint index speed * 12 + lane * 4 + route."""
    import torch

    from agents.learners.networks import QNetwork
    torch.manual_seed(0)
    net = QNetwork(50, 48, [32, 32])
    x = torch.randn(5, 50)
    with torch.no_grad():
        q = net(x).reshape(5, 4, 3, 4)
        h = net.trunk(x)
        v = net.value(h)[:, 0]
        a = [m(h) - m(h).mean(dim=1, keepdim=True) for m in net.advantages]
    for s, lane, r in [(0, 0, 0), (3, 2, 1), (1, 1, 3), (2, 0, 2)]:
        expected = v + a[0][:, s] + a[1][:, lane] + a[2][:, r]
        assert torch.allclose(q[:, s, lane, r], expected, atol=1e-5)


def test_flat_parameters_train_exactly_as_per_tensor_ones():
    """The learner's flat parameters, its RMSprop step and its clipping give the very
    numbers of torch's RMSprop and clip_grad_norm_ on the separate tensors."""
    from agents.learners.dqn import make_optimizer
    cfg = make_config(overrides={"grad_clip": 0.05})  # small enough to clip every step
    torch.manual_seed(3)
    learner = make_learner(cfg, OBS)
    reference = copy.deepcopy(learner.q)  # deepcopy clones: separate tensors, not views
    optimizer = torch.optim.RMSprop(reference.parameters(), lr=cfg.lr, alpha=0.95, eps=cfg.optimizer_eps,
                                    centered=True, foreach=True)
    flat = learner.online.flat
    assert all(p.untyped_storage().data_ptr() == flat.untyped_storage().data_ptr() for p in learner.q.parameters())
    assert isinstance(learner.optimizer, torch.optim.RMSprop) and type(learner.optimizer) is not torch.optim.RMSprop
    for k in range(4):
        b = batch(40, seed=k)
        obs = torch.as_tensor(b["obs"])
        for net, opt, params in ((learner.q, learner.optimizer, learner.online.params),
                                 (reference, optimizer, list(reference.parameters()))):
            loss = net(obs).square().mean()
            grads = torch.autograd.grad(loss, params)
            if net is learner.q:
                learner.online.set_grad(grads, clip=cfg.grad_clip)
            else:
                for p, g in zip(params, grads):
                    p.grad = g
                torch.nn.utils.clip_grad_norm_(params, cfg.grad_clip, foreach=True)
            opt.step()
        for a, r in zip(learner.q.parameters(), reference.parameters()):
            assert torch.equal(a, r)
    state = learner.optimizer.state_dict()["state"][0]
    theirs = optimizer.state_dict()["state"]
    for key in ("square_avg", "grad_avg"):
        assert torch.equal(state[key], torch.cat([theirs[i][key].reshape(-1) for i in sorted(theirs)]))
    assert make_optimizer("rmsprop", [torch.nn.Parameter(torch.zeros(3))], 0.1).param_groups[0]["centered"]


def test_checkpoints_with_per_tensor_optimizer_state_still_resume():
    """Checkpoints written before the parameters were flat hold one optimizer state per
    parameter tensor; loading joins them in the order of the parameters."""
    learner = make_learner(make_config(), OBS)
    learner.update(batch())
    saved = learner.state_dict()
    flat = saved["optimizer"]["state"][0]
    sizes = learner.online.sizes
    old = {"state": {i: {"step": flat["step"].clone(), "square_avg": sq.reshape(p.shape).clone(),
                         "grad_avg": ga.reshape(p.shape).clone()}
                     for i, (p, sq, ga) in enumerate(zip(learner.online.params, flat["square_avg"].split(sizes),
                                                         flat["grad_avg"].split(sizes)))},
           "param_groups": [{**saved["optimizer"]["param_groups"][0], "params": list(range(len(sizes)))}]}
    other = make_learner(make_config(), OBS)
    other.load_state_dict({**saved, "optimizer": old})
    loaded = other.optimizer.state_dict()["state"][0]
    assert torch.equal(loaded["square_avg"], flat["square_avg"]) and torch.equal(loaded["grad_avg"], flat["grad_avg"])
    b = batch(seed=4)
    assert learner.update(b)["loss"] == other.update(b)["loss"]
    assert all(torch.equal(a, c) for a, c in zip(learner.q.parameters(), other.q.parameters()))


@pytest.mark.parametrize("algo", ["ddqn", "td3"])
def test_the_learner_lives_on_its_device_and_hands_out_cpu_weights(algo):
    """`device: auto` is the GPU where torch sees one; rollout workers get CPU weights."""
    from agents.learners.dqn import resolve_device
    expected = "cuda" if torch.cuda.is_available() else "cpu"
    assert resolve_device("auto").type == expected and resolve_device("cpu").type == "cpu"
    learner = make_learner(make_config(overrides={"algo": algo}), OBS, device="auto")
    assert learner.device.type == expected
    assert all(p.device.type == expected for p in learner.acting.parameters())
    assert np.isfinite(learner.update(batch(16, discrete=algo == "ddqn"))["loss"])
    assert all(v.device.type == "cpu" for v in learner.policy_state().values())


@pytest.mark.parametrize("algo, head, clip", [("ddqn", "factored", 0.05), ("dqn", "joint", 0.0)])
def test_the_compiled_update_trains_as_the_eager_one(algo, head, clip):
    """`compile: true` gives the eager update's losses, mean Q, TD errors and weights (online,
    target and the optimizer's state) to float32's last bits, with terminal transitions,
    next states with nothing allowed, clipping on or off and a soft or hard target."""
    overrides = {"algo": algo, "q_head": head, "grad_clip": clip, "target_period": 2}
    torch.manual_seed(5)
    eager = make_learner(make_config(overrides=overrides), OBS)
    compiled = make_learner(make_config(overrides={**overrides, "compile": True}), OBS)
    compiled.load_state_dict(eager.state_dict())
    start = compiled.online.flat.detach().clone()
    for k in range(5):
        b = batch(48, seed=k)
        rng = np.random.default_rng(k)
        b["next_mask"] = rng.random((48, N_ACTIONS)) < 0.6
        b["next_mask"][:3] = False
        b["done"][3:6] = 1.0
        b["weight"] = rng.uniform(0.2, 1.0, 48).astype(np.float32)
        mine, theirs = compiled.update(b), eager.update(b)
        assert mine["loss"] == pytest.approx(theirs["loss"], rel=1e-5)
        assert mine["q"] == pytest.approx(theirs["q"], rel=1e-5, abs=1e-6)
        np.testing.assert_allclose(mine["td_error"], theirs["td_error"], rtol=1e-5, atol=1e-5)
    assert compiled.updates == eager.updates == 5
    torch.testing.assert_close(compiled.online.flat, eager.online.flat, rtol=1e-5, atol=1e-6)
    torch.testing.assert_close(compiled.target.flat, eager.target.flat, rtol=1e-5, atol=1e-6)
    for key in ("square_avg", "grad_avg"):
        torch.testing.assert_close(compiled.optimizer.state[compiled.online.flat][key],
                                   eager.optimizer.state[eager.online.flat][key], rtol=1e-4, atol=1e-9)
    assert not torch.equal(compiled.online.flat, start)


def test_compile_is_refused_where_it_cannot_run(monkeypatch):
    from agents.training.config import ConfigError
    with pytest.raises(ConfigError, match="compiles the DQN family's update, not td3's"):
        make_config(overrides={"algo": "td3", "compile": True})
    monkeypatch.setattr("agents.learners.compiled.cpp_compiler", lambda: None)
    with pytest.raises(ConfigError, match="needs a C.. compiler"):
        make_config(overrides={"compile": True, "device": "cpu"})
