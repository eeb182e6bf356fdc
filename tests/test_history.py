"""The proprioceptive ``history`` observation group of go2_traverse: layout, shifting, refill on reset, length."""

from __future__ import annotations

import pytest
import torch

import legged_traverse.tasks  # noqa: F401
from legged_traverse.registry import task_registry

DIM = 45  # the go2 policy observation


def make_env(n: int = 2, history_length: int | None = None):
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    cfg.env.num_envs = n
    cfg.observations.add_noise = False  # exact equalities
    cfg.events.push = None
    if history_length is not None:
        cfg.observations.history_length = history_length
    torch.manual_seed(0)
    return task_registry.make_env("go2_traverse", cfg, verbose=False)


def frames(obs, k: int) -> torch.Tensor:
    """The history group as (n, k, dim), oldest first."""
    hist = obs["history"]
    assert hist.shape == (hist.shape[0], k * DIM)
    return hist.view(hist.shape[0], k, DIM)


def step(env):
    obs, *_ = env.step(torch.zeros(env.num_envs, env.num_actions))
    return obs.clone()


@pytest.fixture(scope="module")
def env():
    return make_env()


def test_default_length_and_start_filled_with_the_current_observation(env):
    assert env.history_length == 10
    obs = env.get_observations()
    assert obs["history"].shape == (2, 10 * DIM)
    h = frames(obs, 10)
    torch.testing.assert_close(h, obs["policy"].unsqueeze(1).expand(-1, 10, -1), rtol=0, atol=0)


def test_shifts_by_one_each_step_newest_last(env):
    prev = step(env)
    for _ in range(3):
        obs = step(env)
        assert not env.reset_buf.any()
        h, hp = frames(obs, 10), frames(prev, 10)
        torch.testing.assert_close(h[:, -1], obs["policy"], rtol=0, atol=0)  # newest last = current policy group
        torch.testing.assert_close(h[:, -2], prev["policy"], rtol=0, atol=0)  # the previous newest, second newest
        torch.testing.assert_close(h[:, :-1], hp[:, 1:], rtol=0, atol=0)  # oldest dropped
        assert not torch.equal(h[:, -1], h[:, -2])
        prev = obs


def test_a_reset_env_refills_while_the_other_keeps_shifting(env):
    prev = step(env)
    env.episode_length_buf[0] = env.max_episode_length - 1  # env 0 times out on the next step
    obs = step(env)
    assert env.reset_buf.tolist() == [True, False]
    h, hp = frames(obs, 10), frames(prev, 10)
    torch.testing.assert_close(h[0], obs["policy"][0].expand(10, -1), rtol=0, atol=0)
    torch.testing.assert_close(h[1, :-1], hp[1, 1:], rtol=0, atol=0)
    torch.testing.assert_close(h[1, -1], obs["policy"][1], rtol=0, atol=0)
    nxt = step(env)  # and from then on env 0 shifts again
    torch.testing.assert_close(frames(nxt, 10)[:, :-1], h[:, 1:], rtol=0, atol=0)
    torch.testing.assert_close(frames(nxt, 10)[0, -1], nxt["policy"][0], rtol=0, atol=0)


def test_history_length_is_configurable():
    env = make_env(n=1, history_length=12)
    obs = env.get_observations()
    assert obs["history"].shape == (1, 12 * DIM)
    obs = step(env)
    torch.testing.assert_close(frames(obs, 12)[:, -1], obs["policy"], rtol=0, atol=0)
    assert "history" not in make_env(n=1, history_length=0).get_observations()


def test_negative_history_length_fails():
    with pytest.raises(ValueError, match="history_length"):
        make_env(n=1, history_length=-1)
