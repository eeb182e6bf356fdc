"""The env's state (legged_traverse/envs/env_state.py): an env restored from it steps on exactly as the original, and
a state is refused, with the reason, by an env of another config."""

from __future__ import annotations

import io

import pytest
import torch

import legged_traverse.tasks  # noqa: F401  (registers the tasks)
from legged_traverse.registry import task_registry


def make(seed: int, **env):
    torch.manual_seed(seed)
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    cfg.env.num_envs = 2
    cfg.env.episode_length_s = 0.1  # 5 policy steps: the continuation crosses resets
    for k, v in env.items():
        setattr(cfg.env, k, v)
    return task_registry.make_env("go2_traverse", cfg, device="cpu", verbose=False)


def through_a_file(state: dict) -> dict:
    buf = io.BytesIO()
    torch.save(state, buf)
    buf.seek(0)
    return torch.load(buf, weights_only=False)


def roll(env, steps: int, seed: int) -> list[torch.Tensor]:
    torch.manual_seed(seed)
    out = []
    for _ in range(steps):
        obs, rew, done, _ = env.step(torch.randn(env.num_envs, env.num_actions))
        out += [obs["policy"].clone(), obs["history"].clone(), rew.clone(), done.clone(), env.course.level.clone()]
    return out


@pytest.fixture(scope="module")
def stepped():
    env = make(seed=0)
    roll(env, 4, seed=1)
    return env


def test_a_restored_env_steps_on_exactly_as_the_original(stepped):
    state = through_a_file(stepped.env_state())
    other = make(seed=5)  # its own draws: nothing of them may survive the restore
    assert other.load_env_state(state) is None
    assert torch.equal(other.get_observations()["policy"], stepped.get_observations()["policy"])
    for a, b in zip(roll(stepped, 8, seed=2), roll(other, 8, seed=2), strict=True):
        assert torch.equal(a, b)


def test_another_config_is_refused_with_the_reason(stepped):
    state = stepped.env_state()
    why = make(seed=0, num_envs=3).load_env_state(state)
    assert why and "env.num_envs: 2 -> 3" in why, why
    flat, _ = task_registry.make_cfgs("go2_flat")
    flat.env.num_envs = 2
    why = task_registry.make_env("go2_flat", flat, device="cpu", verbose=False).load_env_state(state)
    assert why and "LeggedTraverse env" in why, why


def test_the_sim_refuses_a_state_of_another_shape(stepped):
    state = stepped.sim.state_dict()
    state["data"]["qpos"] = state["data"]["qpos"][:1]
    with pytest.raises(ValueError, match=r"sim state data.qpos: \(1, 19\) does not fit this sim's \(2, 19\)"):
        stepped.sim.load_state_dict(state)
