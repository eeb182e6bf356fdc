"""No host syncs in a steady-state env step (counted on the CPU), and the mask-based resets that make it so."""

from __future__ import annotations

import pytest
import torch
from mujoco_warp._src.types import OverflowType

import legged_traverse.tasks  # noqa: F401
from legged_traverse.registry import task_registry
from legged_traverse.sim.warp_sim import SimOverflowError
from legged_traverse.utils.host_syncs import count_host_syncs, env_mask, per_env


def make_env(task: str, n: int = 4):
    cfg, _ = task_registry.make_cfgs(task)
    cfg.env.num_envs = n
    return task_registry.make_env(task, cfg, verbose=False)


def test_the_counter_sees_each_kind_of_sync_and_nothing_else():
    x, mask = torch.arange(6.0), torch.tensor([True, False] * 3)
    with count_host_syncs() as syncs:
        x.sum().item()
        bool(x.any())
        float(x[0])
        x[mask]
        x[mask] = 0.0
        mask.nonzero()
        torch.unique(x)
        x.tolist()
        torch.where(mask)
    assert syncs.total == 9  # one per line
    assert syncs.calls["Tensor.__getitem__[mask]"] == 1 and syncs.calls["Tensor.__setitem__[mask]"] == 1
    with count_host_syncs() as syncs:
        x[torch.tensor([1, 3])] = 2.0
        torch.where(mask, x, -x)
        x.masked_fill_(mask, 1.0)
        x[1:3].sum()
    assert syncs.total == 0
    assert isinstance(torch.Tensor.item(torch.tensor(1.0)), float)  # patches undone


def test_env_selectors_turn_ids_into_masks_and_spread_values():
    assert env_mask(torch.tensor([0, 2]), 4).tolist() == [True, False, True, False]
    mask = torch.tensor([False, True, False])
    assert env_mask(mask, 3) is mask
    with pytest.raises(ValueError, match="shape"):
        env_mask(mask, 4)
    assert per_env(torch.tensor([3, 1]), torch.tensor([5.0, 7.0]), 4).tolist() == [0.0, 7.0, 0.0, 5.0]


@pytest.mark.parametrize("task", ["go2_flat", "go2_traverse"])
def test_steady_state_steps_make_no_host_sync_resets_included(task):
    env = make_env(task)
    actions = torch.zeros(env.num_envs, env.num_actions)
    env.step(actions)
    env.check_health()  # as the runner does once per iteration: from then on the steps leave the flags alone
    env.episode_length_buf[:] = torch.tensor([env.max_episode_length - 1, 3, env.max_episode_length - 2, 7])
    dones = []
    with count_host_syncs() as syncs:
        for _ in range(int(env.cfg.sim.overflow_check_interval) + 2):  # past the old periodic overflow read too
            actions.normal_(0.0, 0.3)
            dones.append(env.step(actions)[2].clone())
    assert syncs.total == 0, dict(syncs.calls)
    dones = torch.stack(dones)
    assert bool(dones[0].any() or dones[1].any()) and not bool(dones[:2].all())  # steps with and without resets


def test_a_masked_reset_resets_the_chosen_envs_and_leaves_the_others_bitwise_alone():
    env = make_env("go2_traverse")
    for _ in range(3):
        env.step(0.3 * torch.randn(env.num_envs, env.num_actions))
    env.episode_length_buf[:] = 5
    n = env.num_envs

    def per_env_state():
        state = {k: v.clone() for k, v in vars(env).items() if isinstance(v, torch.Tensor) and v.shape[:1] == (n,)}
        state.update({f"course.{k}": v.clone() for k, v in vars(env.course).items() if isinstance(v, torch.Tensor)})
        for name in ("qpos", "qvel", "ctrl", "qacc_warmstart", "sensordata"):
            state[f"sim.{name}"] = env.sim.data_view(name).clone()
        for name in env.sim.options.batched_fields:
            state[f"model.{name}"] = env.sim.model_view(name).clone()
        return state

    before = per_env_state()
    mask = torch.tensor([True, False, False, True])
    env.extras = {"log": {}}
    env.reset_idx(mask)
    after = per_env_state()
    for k, v in before.items():
        if k.startswith("course.") and v.shape[:1] != (n,):
            continue  # per-type statistics (the fall rate) are shared by all envs
        assert torch.equal(after[k][~mask], v[~mask]), k
    assert env.episode_length_buf.tolist() == [0, 5, 5, 0]
    assert not env.last_actions[mask].any() and bool(env.feet_pos_fresh[mask].all())
    init = torch.tensor(list(env.cfg.init_state.pos))
    assert torch.allclose(env.sim.qpos[mask, :3], init.expand(2, 3))
    assert torch.equal(env.start_pos[mask], env.sim.qpos[mask, :3])
    slots = env.sim.model_view("geom_pos")[:, env.slot_geoms]
    assert torch.equal(slots, env.course.centers)  # every world's slots hold its course boxes


def test_episode_logs_are_means_over_the_finished_envs_and_held_when_none_finished():
    env = make_env("go2_traverse")
    ended = env.termination_results  # views of termination_fired: what the log reads
    ended["base_contact"][:] = torch.tensor([True, False, True, True])
    ended["stall"][:] = torch.tensor([False, False, True, False])
    env._end_episodes(torch.tensor([True, True, True, False]))
    log = env._book_log()
    assert float(log["fell_by_contact"]) == pytest.approx(2 / 3) and float(log["stalled"]) == pytest.approx(1 / 3)
    ended["base_contact"][:] = False
    env._end_episodes(torch.zeros(4, dtype=torch.bool))  # a booking in which no episode finished
    assert float(env._book_log()["fell_by_contact"]) == pytest.approx(2 / 3)
    env._end_episodes(torch.tensor([False, True, False, False]))
    assert float(env._book_log()["fell_by_contact"]) == 0.0


def test_the_log_is_summed_over_an_interval_and_booked_once():
    env = make_env("go2_traverse")
    env.set_log_interval(3)
    logs = [env.step(torch.zeros(env.num_envs, env.num_actions))[3]["log"] for _ in range(6)]
    assert [bool(log) for log in logs] == [False, False, True, False, False, True]
    assert "/metrics/lin_vel_error" in logs[2] and "fell_by_contact" in logs[5]
    with pytest.raises(ValueError, match="at least one step"):
        env.set_log_interval(0)


def test_overflows_are_read_by_check_health_and_by_step_only_while_nobody_calls_it():
    env = make_env("go2_flat", n=2)
    actions = torch.zeros(2, env.num_actions)
    interval = int(env.cfg.sim.overflow_check_interval)
    fatal = int(OverflowType.NEFC)
    env.sim.data_view("overflow")[1] = fatal
    with pytest.raises(SimOverflowError, match="NEFC"):
        for _ in range(interval):
            env.step(actions)
    env.sim.clear_overflow()
    env.check_health()  # the caller takes over
    env.sim.data_view("overflow")[0] = fatal
    for _ in range(interval + 1):
        env.step(actions)  # no read in the steps any more
    with pytest.raises(SimOverflowError, match="NEFC"):
        env.check_health()
