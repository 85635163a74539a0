"""DQN and Double DQN with shared parameters for every robot (paper 3.2, eq. 15-18).

Double DQN: the online network picks the next action, the target network scores it,
    y = r + gamma * (1 - done) * Q_target(s', argmax_{a' in mask(s')} Q_online(s', a')),
which removes the max operator's overestimation. Plain DQN (`double=False`) uses
max_{a' in mask(s')} Q_target(s', a'). Both respect the action mask when acting and in the
target. Loss: Huber on the TD error, weighted by the prioritized-replay importance weights.
"""
from __future__ import annotations

import copy

import numpy as np
import torch
import torch.nn.functional as F

from agents.learners.networks import FlatParameters, QNetwork, SharedPolicy
from agents.learners.replay import UNLABELLED
from sumo_env.actions import decode


class RMSprop(torch.optim.RMSprop):
    """torch's RMSprop (state, checkpoints, every option), with its step written out for the
    case the DQN learner has: one flat parameter tensor, centred, no momentum or weight
    decay. The kernels are those of torch's foreach step, in its order, so the numbers are
    the same; what goes is the ~0.15 ms of Python the generic step spends per call."""

    @torch.no_grad()
    def step(self, closure=None):
        group = self.param_groups[0]
        plain = (closure is None and len(self.param_groups) == 1 and len(group["params"]) == 1
                 and group["centered"] and not (group["momentum"] or group["weight_decay"] or group["maximize"]
                                                or group["capturable"] or group["differentiable"]))
        param = group["params"][0]
        if not plain or param.grad is None or param.is_complex():
            return super().step(closure)
        state = self.state[param]
        if not state:
            state["step"] = torch.zeros((), dtype=torch.get_default_dtype())
            state["square_avg"] = torch.zeros_like(param, memory_format=torch.preserve_format)
            state["grad_avg"] = torch.zeros_like(param, memory_format=torch.preserve_format)
        grad, alpha, square_avg, grad_avg = param.grad, group["alpha"], state["square_avg"], state["grad_avg"]
        state["step"] += 1
        square_avg.mul_(alpha).addcmul_(grad, grad, value=1 - alpha)
        grad_avg.lerp_(grad, 1 - alpha)
        avg = torch.addcmul(square_avg, grad_avg, grad_avg, value=-1).sqrt_().add_(group["eps"])
        param.addcdiv_(grad, avg, value=-group["lr"])
        return None


def make_optimizer(name: str, params, lr: float, eps: float = 1e-5) -> torch.optim.Optimizer:
    if name == "rmsprop":
        return RMSprop(params, lr=lr, alpha=0.95, eps=eps, centered=True, foreach=True)
    return torch.optim.Adam(params, lr=lr, eps=eps, foreach=True)


def soft_update(target: torch.nn.Module, source: torch.nn.Module, tau: float):
    with torch.no_grad():
        torch._foreach_lerp_(list(target.parameters()), list(source.parameters()), tau)


def resolve_device(name: str) -> torch.device:
    """`auto`: the GPU when torch sees one, else the CPU (the pinned torch is a CPU build)."""
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    return torch.device(name)


TEACHER_GAP = 0.8   # teacher_margin's margin, DQfD's value


class DQNLearner(SharedPolicy):
    """Online and target Q networks, the update rule and the epsilon-greedy policy.

    Both networks' parameters are flat (networks.FlatParameters): the optimizer, the
    gradient clipping and the soft target update are one kernel each over all weights."""

    discrete = True

    def __init__(self, cfg, obs_size: int, n_actions: int, double: bool = True, device: str = "cpu"):
        self.cfg, self.double = cfg, double
        self.obs_size, self.n_actions = obs_size, n_actions
        self.device = resolve_device(device)
        self.q = QNetwork(obs_size, n_actions, cfg.hidden, cfg.encoder, cfg.occupancy_patch,
                          head=cfg.q_head).to(self.device)
        self.acting = self.q
        self.q_target = copy.deepcopy(self.q).requires_grad_(False)
        self.online, self.target = FlatParameters(self.q), FlatParameters(self.q_target)
        self.optimizer = make_optimizer(cfg.optimizer, [self.online.flat], cfg.lr, cfg.optimizer_eps)
        self.updates = 0
        self._gradient = None   # the compiled gradient (`compile: true`), built at the first update
        # teacher_margin: a function of a batch of observations giving a teacher's actions, for
        # states nobody labelled as they were made (training's workers label every one)
        self.teacher = None

    def scale_lr(self, scale: float):
        """Set the learning rate to cfg.lr x `scale` (the training's lr_decay schedule)."""
        for group in self.optimizer.param_groups:
            group["lr"] = self.cfg.lr * scale

    # ------------------------------------------------------------------ acting
    def act(self, obs: np.ndarray, mask: np.ndarray, explore: float, rng: np.random.Generator) -> np.ndarray:
        """Epsilon-greedy over the allowed actions; `explore` is epsilon."""
        mask = mask.astype(bool)
        mask[~mask.any(axis=1)] = True
        with torch.inference_mode():
            q = self.q(torch.as_tensor(obs, dtype=torch.float32, device=self.device)).cpu().numpy()
        greedy = np.argmax(np.where(mask, q, -np.inf), axis=1)
        if explore <= 0:
            return greedy
        random = np.argmax(rng.random(mask.shape) * mask, axis=1)  # uniform among the allowed
        return np.where(rng.random(len(obs)) < explore, random, greedy)

    def q_values(self, obs: np.ndarray, action: np.ndarray) -> np.ndarray:
        """Q(s, a) of the online network (fig. 10's fit)."""
        with torch.inference_mode():
            q = self.q(torch.as_tensor(obs, dtype=torch.float32, device=self.device))
            a = torch.as_tensor(action, dtype=torch.int64, device=self.device)
            return q.gather(1, a[:, None]).squeeze(1).cpu().numpy()

    # ------------------------------------------------------------------ learning
    def update(self, batch: dict) -> dict:
        """One gradient step on a replay batch; returns the loss, the mean Q(s, a) and the
        TD errors for the priorities."""
        if self.cfg.compile:
            return self._compiled_update(batch)
        dev = self.device
        obs = torch.as_tensor(batch["obs"], device=dev)
        action = torch.as_tensor(batch["action"], dtype=torch.int64, device=dev)
        next_obs = torch.as_tensor(batch["next_obs"], device=dev)
        next_mask = torch.as_tensor(batch["next_mask"], dtype=torch.bool, device=dev)

        head = self.q.joint_head()  # built once, for Q(s) with autograd and for Q(s') without
        q_s = self.q(obs, head)
        q_sa = q_s.gather(1, action[:, None]).squeeze(1)
        masked = ~next_mask
        with torch.inference_mode():  # (s' through the online net without autograd: cheaper than one joint pass)
            target_q = self.q_target(next_obs)
            if self.double:
                online = self.q(next_obs, head).masked_fill(masked, -torch.inf)
                best = online.argmax(dim=1, keepdim=True)
                # `best` is an allowed action, so the target needs masking only where none is:
                # where the online value it picked is -inf (cheaper to test than the mask's rows)
                none_allowed = online.gather(1, best).squeeze(1) == -torch.inf
                next_v = target_q.gather(1, best).squeeze(1).masked_fill(none_allowed, -torch.inf)
            else:
                next_v = target_q.masked_fill(masked, -torch.inf).max(dim=1).values
        with torch.no_grad():
            reward = torch.as_tensor(batch["reward"], device=dev)
            done = torch.as_tensor(batch["done"], device=dev)
            discount = torch.as_tensor(batch["discount"], device=dev)
            next_v = torch.nan_to_num(next_v, nan=0.0, posinf=0.0, neginf=0.0)  # no allowed action: no bootstrap
            y = reward + discount * (1.0 - done) * next_v
        weight = torch.as_tensor(batch["weight"], device=dev)
        loss = (weight * F.huber_loss(q_sa, y, reduction="none", delta=self.cfg.huber_delta)).mean()
        if self.cfg.teacher_margin > 0:
            loss = loss + self.cfg.teacher_margin * self._imitation(q_s, batch["obs"], batch.get("told"))
        self._descend(loss)
        with torch.no_grad():
            q_sa = q_sa.detach()
            td = (y - q_sa).abs_()
        return {"loss": loss.item(), "q": q_sa.mean().item(), "td_error": td.cpu().numpy()}

    def imitation_update(self, obs: np.ndarray, told: np.ndarray | None = None) -> float:
        """One gradient step of the margin loss alone (no TD loss) on a batch of states: the
        DAgger rounds of agents/training/imitation.py. `told`: the teacher's actions on them,
        where it labelled them as they were made (else `teacher` labels them now). Returns
        the loss."""
        q_s = self.q(torch.as_tensor(obs, device=self.device))
        loss = self._imitation(q_s, obs, told)
        self._descend(loss)
        return loss.item()

    def _imitation(self, q_s: torch.Tensor, obs: np.ndarray, told: np.ndarray | None = None) -> torch.Tensor:
        """DQfD's large-margin loss (Hester et al., AAAI 2018) against the teacher's action a_T
        on every state of the batch: max_a [Q(s, a) + gap (a != a_T)] - Q(s, a_T), which is 0
        once a_T leads every other action by TEACHER_GAP. The TD loss still sets the values;
        this keeps the greedy action the teacher's where the values do not tell otherwise.
        `told`: the teacher's actions as labelled when the states were made (UNLABELLED rows,
        or all of them if None, are labelled by `teacher` now)."""
        unlabelled = np.ones(len(obs), dtype=bool) if told is None else np.asarray(told) == UNLABELLED
        if unlabelled.any():
            if self.teacher is None:
                raise RuntimeError("teacher_margin: a batch has states no teacher labelled and the learner has "
                                   "no teacher to label them")
            told = self.teacher(obs) if told is None else np.where(unlabelled, self.teacher(obs), told)
        taught = torch.as_tensor(told, dtype=torch.int64, device=q_s.device)[:, None]
        gap = torch.full_like(q_s, TEACHER_GAP).scatter_(1, taught, 0.0)
        margin = (q_s + gap).max(dim=1).values - q_s.gather(1, taught).squeeze(1)
        # the states where the teacher accelerates and those where it holds back (hold, brake or
        # stop) weigh half each: holding back is a few steps in a hundred, and without this the
        # policy learns to cruise and never to yield
        slows = torch.as_tensor(decode(told)[0] > 0, dtype=torch.int64, device=q_s.device)
        count = torch.bincount(slows, minlength=2).to(q_s.dtype)
        weight = (1.0 / count)[slows] / (count > 0).sum()
        return (weight * margin).sum()

    def _compiled_update(self, batch: dict) -> dict:
        """`update` with the gradient computed by one compiled graph (agents/learners/compiled.py)."""
        if self._gradient is None:
            from agents.learners.compiled import compiled_gradient
            self._gradient = compiled_gradient(self.q, self.online.sizes, self.double, self.cfg.huber_delta,
                                               self.cfg.grad_clip)
        dev = self.device
        tensors = [torch.as_tensor(batch["obs"], device=dev),
                   torch.as_tensor(batch["action"], dtype=torch.int64, device=dev),
                   torch.as_tensor(batch["next_obs"], device=dev),
                   torch.as_tensor(batch["next_mask"], dtype=torch.bool, device=dev),
                   *(torch.as_tensor(batch[k], device=dev) for k in ("reward", "done", "discount", "weight"))]
        grad, loss, q_mean, td = self._gradient(self.online.flat.detach(), self.target.flat, *tensors)
        self.online.flat.grad = grad
        self._step_and_follow()
        return {"loss": loss.item(), "q": q_mean.item(), "td_error": td.cpu().numpy()}

    def _descend(self, loss: torch.Tensor):
        """The clipped gradient of `loss`, the optimizer's step on it and the target's follow."""
        grads = torch.autograd.grad(loss, self.online.params)
        self.online.set_grad(grads, clip=self.cfg.grad_clip)
        self._step_and_follow()

    def _step_and_follow(self):
        """The optimizer's step on the gradient in `flat.grad`, then the target network follows."""
        self.optimizer.step()
        self.updates += 1
        with torch.no_grad():
            if self.cfg.target_update == "soft":
                self.target.flat.lerp_(self.online.flat, self.cfg.tau)
            elif self.updates % self.cfg.target_period == 0:
                self.target.flat.copy_(self.online.flat)

    # ------------------------------------------------------------------ parameters
    def start_from_policy(self, state: dict):
        """Fine-tuning from a policy file (its Q network alone): the target network starts as
        that network too; the optimizer starts fresh."""
        self.load_policy_state(state)
        with torch.no_grad():
            self.target.flat.copy_(self.online.flat)

    def state_dict(self) -> dict:
        return {"q": self.q.state_dict(), "q_target": self.q_target.state_dict(),
                "optimizer": self.optimizer.state_dict(), "updates": self.updates}

    def load_state_dict(self, state: dict):
        self.q.load_state_dict(state["q"])
        self.q_target.load_state_dict(state["q_target"])
        self.optimizer.load_state_dict(self._flat_optimizer_state(state["optimizer"]))
        self.updates = state["updates"]

    def _flat_optimizer_state(self, saved: dict) -> dict:
        """A checkpoint written before the parameters were flat keeps one optimizer state per
        parameter tensor: join them into the one state of the flat parameters."""
        per_param = saved["state"]
        if len(saved["param_groups"][0]["params"]) == 1:
            return saved
        order = saved["param_groups"][0]["params"]
        if len(order) != len(self.online.params) or not per_param:
            return saved  # the optimizer itself says what does not fit (or nothing was stepped yet)
        first = per_param[order[0]]
        joined = {key: first[key] if key == "step" else self.online.flatten_state([per_param[i][key] for i in order])
                  for key in first}
        group = {**saved["param_groups"][0], "params": [0]}
        return {"state": {0: joined}, "param_groups": [group]}
