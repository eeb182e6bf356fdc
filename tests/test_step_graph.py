"""The post-physics part of a step can be replayed as a CUDA graph: checked on the CPU, compared on a GPU."""

from __future__ import annotations

import pytest
import torch

import legged_traverse.tasks  # noqa: F401
from legged_traverse.envs.step_graph import StepGraph
from legged_traverse.registry import task_registry
from legged_traverse.utils.graph_safety import external_reads


def make_env(task: str, n: int = 4, device: str = "cpu", **sim):
    cfg, _ = task_registry.make_cfgs(task)
    cfg.env.num_envs = n
    for k, v in sim.items():
        setattr(cfg.sim, k, v)
    return task_registry.make_env(task, cfg, device=device, verbose=False)


def test_the_read_recorder_sees_state_kept_by_rebinding():
    class Carried:
        def __init__(self) -> None:
            self.x = torch.zeros(3)

        def in_place(self) -> None:
            self.x += 1.0

        def rebinding(self) -> None:
            self.x = self.x + 1.0

    c = Carried()
    assert set(external_reads(c.in_place)) == set(external_reads(c.in_place))
    first = external_reads(c.rebinding)
    assert set(external_reads(c.rebinding)) != set(first)  # the second call reads the tensor the first one made


@pytest.mark.parametrize("task", ["go2_flat", "go2_traverse"])
def test_consecutive_post_physics_steps_read_their_state_from_the_same_memory(task):
    env = make_env(task)
    env.set_log_interval(1000)  # no booking in between (it runs outside the graph anyway)
    actions = torch.zeros(env.num_envs, env.num_actions)
    for _ in range(3):
        env.step(actions)
    env.episode_length_buf[:2] = env.max_episode_length - 1  # resets in the recorded steps

    def one_step():
        env.sim.step()
        env.common_step_counter += 1
        env._write_host_settings()
        return external_reads(env._post_physics_step)

    first, second = one_step(), one_step()
    assert first.keys() == second.keys(), {k: first.get(k) or second.get(k) for k in first.keys() ^ second.keys()}


def test_the_penetrable_wall_ramp_is_read_on_the_device():
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    cfg.env.num_envs = 4
    cfg.obstacles.penetrable.types = ["crack"]
    cfg.obstacles.penetrable.solid_from_step, cfg.obstacles.penetrable.solid_full_step = 0, 10
    env = task_registry.make_env("go2_traverse", cfg, verbose=False)
    env.common_step_counter = 5
    env._write_host_settings()
    assert float(env.penetrable_walls._solid_p) == pytest.approx(0.5)
    reads = external_reads(lambda: env._reset(torch.ones(4, dtype=torch.bool)))
    assert env.penetrable_walls._solid_p.untyped_storage().data_ptr() in reads


def test_a_step_graph_warms_up_before_it_captures():
    with pytest.raises(ValueError, match="warm-up"):
        StepGraph(lambda: None, warmup=0)
    assert make_env("go2_flat", n=2).step_graph is None  # never on the CPU


@pytest.mark.gpu
@pytest.mark.parametrize("task", ["go2_flat", "go2_traverse"])
def test_captured_steps_equal_eager_steps_on_a_gpu(task):
    def rollout(graph: bool) -> list[torch.Tensor]:
        torch.manual_seed(5)
        env = make_env(task, n=64, device="cuda", cuda_graph_step=graph)
        env.set_log_interval(8)
        g = torch.Generator(device="cuda").manual_seed(11)
        out = []
        for _ in range(40):
            actions = 0.5 * torch.randn(env.num_envs, env.num_actions, device="cuda", generator=g)
            obs, rew, dones, extras = env.step(actions)
            out += [obs["policy"].clone(), rew.clone(), dones.clone(), env.sim.qpos.clone()]
            out += [torch.stack(list(extras["log"].values())).float()] if extras["log"] else []
        assert (env.step_graph is not None) == graph and (not graph or env.step_graph.graph is not None)
        return out

    for eager, replayed in zip(rollout(False), rollout(True), strict=True):
        torch.testing.assert_close(replayed, eager, rtol=1e-5, atol=1e-5)
