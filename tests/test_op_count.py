"""The torch ops an env step issues outside the physics, counted on the CPU: a budget CI holds.

At thousands of envs on a GPU the code around the physics is bound by kernel launches, not arithmetic, so the op count
per step is its cost (docs/performance.md). Counted over one learning iteration's steps (24, the log booked once, as
the runner sets it) at 16 envs; views, slices and selects are not counted.
"""

from __future__ import annotations

import pytest
import torch

import legged_traverse.tasks  # noqa: F401
from legged_traverse.registry import task_registry
from legged_traverse.utils.op_count import count_ops, op_table

STEPS = 24
# Kernel-launching ops per step. go2_traverse: 960 before the batching of issue 27 (target 300), 321 before its item 3,
# 297.7 now; go2_flat: 507 before, 182 before item 3, 170.4 now.
OP_BUDGET = {"go2_flat": 174, "go2_traverse": 300}


def ops_per_step(task: str) -> tuple[float, str]:
    cfg, _ = task_registry.make_cfgs(task)
    cfg.env.num_envs = 16
    torch.manual_seed(0)
    env = task_registry.make_env(task, cfg, verbose=False)
    for _ in range(3):
        env.step(torch.zeros(env.num_envs, env.num_actions))
    env.check_health()  # as the runner does: the steps then leave the overflow flags alone
    env.set_log_interval(STEPS)
    env.episode_length_buf[:4] = env.max_episode_length - torch.arange(1, 5)  # some resets in the counted steps
    actions = [0.3 * torch.randn(env.num_envs, env.num_actions) for _ in range(STEPS)]
    with count_ops() as counter:
        for a in actions:
            env.step(a)
    return counter.total / STEPS, op_table(counter, 15)


@pytest.mark.parametrize("task", sorted(OP_BUDGET))
def test_an_env_step_stays_within_its_op_budget(task):
    per_step, top = ops_per_step(task)
    assert per_step <= OP_BUDGET[task], f"{per_step:.1f} ops per step (budget {OP_BUDGET[task]}); most frequent:\n{top}"


def test_the_counter_leaves_out_views_and_counts_kernels():
    x = torch.zeros(4, 3)
    with count_ops() as c:
        x[:, 1:].unsqueeze(0).transpose(0, 1)  # views only
        y = x + 1.0
        y.mul_(2.0)
        torch.empty(3)  # an allocation without a fill
    assert c.total == 2 and c.ops["aten::add"] == 1 and c.ops["aten::mul_"] == 1


class _OneLayer:
    """An ``alg`` with an update of one forward, backward and Adam step, as PPO's is, on a linear layer."""

    def __init__(self) -> None:
        self.net = torch.nn.Linear(3, 2)
        self.optimizer = torch.optim.Adam(self.net.parameters(), lr=1e-3)

    def update(self) -> float:
        loss = self.net(torch.ones(4, 3)).pow(2).sum()
        self.optimizer.zero_grad()
        loss.backward()
        self.optimizer.step()
        return float(loss.detach())


def test_an_update_s_ops_are_counted_without_its_optimizer_step_and_the_wrapping_is_undone():
    from legged_traverse.utils.op_count import counting_update_ops

    alg = _OneLayer()
    with count_ops() as everything:
        alg.update()
    with counting_update_ops(alg) as counter:
        alg.update()
        alg.optimizer.step()  # outside an update: not counted either way
    adam = sum(n for name, n in everything.ops.items() if name in ("aten::lerp_", "aten::addcdiv_"))
    assert adam >= 2  # Adam's CPU path ran inside the first count
    assert 0 < counter.total < everything.total
    assert not any(name in counter.ops for name in ("aten::lerp_", "aten::addcdiv_", "aten::sqrt"))
    assert "update" not in vars(alg) and "step" not in vars(alg.optimizer)  # the class's methods again
