"""The legged env on CPU Warp: every registered task steps cleanly, health guards, DR, terminations, frames."""

from __future__ import annotations

import math

import pytest
import torch

import legged_traverse.tasks  # noqa: F401
from legged_traverse.registry import UnknownTaskError, task_registry


def make(task: str = "go2_flat", n: int = 4, quiet_dr: bool = False, **edits):
    cfg, _ = task_registry.make_cfgs(task)
    cfg.env.num_envs = n
    if quiet_dr:
        cfg.observations.add_noise = False
        for name in ("friction", "added_mass", "com_displacement", "motor_strength", "push"):
            setattr(cfg.events, name, None)  # nominal physics, no pushes
        cfg.init_state.dof_pos_reset_scale = [1.0, 1.0]
        cfg.init_state.base_vel_reset = 0.0
    for path, value in edits.items():
        group, name = path.split("__")
        setattr(getattr(cfg, group), name, value)
    return task_registry.make_env(task, cfg, device="cpu", verbose=False)


@pytest.mark.parametrize("task", task_registry.names)
def test_every_registered_task_builds_and_steps(task):
    torch.manual_seed(0)
    env = make(task, n=3)
    obs = env.get_observations()
    assert obs["policy"].shape == (3, 45)
    assert obs["privileged"].shape == (3, 1 + 1 + 3 + env.num_actions)
    for _ in range(3):
        obs, rew, dones, extras = env.step(torch.randn(3, env.num_actions))
        for name, group in obs.items():
            assert torch.isfinite(group).all(), name
        assert rew.shape == (3,) and torch.isfinite(rew).all()
        assert dones.shape == (3,) and dones.dtype == torch.bool
        assert extras["time_outs"].shape == (3,)


def test_nonfinite_world_is_reset_counted_and_never_reaches_the_learner():
    env = make(n=3)
    env.sim.qvel[1, 2] = float("nan")  # world 1 blows up
    obs, rew, dones, extras = env.step(torch.zeros(3, env.num_actions))
    assert all(torch.isfinite(g).all() for g in obs.values())
    assert torch.isfinite(rew).all() and rew[1] == 0.0
    assert bool(dones[1]) and not bool(extras["time_outs"][1])
    assert int(env.nonfinite_total) == 1
    assert float(extras["log"]["/sim/nonfinite_worlds"]) == 1.0
    assert torch.isfinite(env.sim.qpos).all() and torch.isfinite(env.sim.qvel).all()
    obs, rew, dones, _ = env.step(torch.zeros(3, env.num_actions))
    assert int(env.nonfinite_total) == 1 and torch.isfinite(rew).all()


def test_domain_randomisation_reaches_each_world_and_the_privileged_group():
    torch.manual_seed(1)
    env = make(n=4)
    m = env.scene.model
    fric = env.sim.model_view("geom_friction")[:, :, 0]
    dr = env.dr  # each randomisation's draws, by event
    expected = torch.tensor(m.geom_friction[:, 0], dtype=torch.float).unsqueeze(0) * dr["friction"].unsqueeze(1)
    torch.testing.assert_close(fric, expected)
    assert len(set(dr["friction"].tolist())) == 4  # each world has its own draw
    b = env.base_body
    torch.testing.assert_close(env.sim.model_view("body_mass")[:, b], float(m.body_mass[b]) + dr["added_mass"])
    kp = torch.tensor([env.cfg.control.stiffness[j] for j in env.joint_names])  # per joint, in actuator order
    kd = torch.tensor([env.cfg.control.damping[j] for j in env.joint_names])
    torch.testing.assert_close(env.sim.model_view("actuator_gainprm")[:, :, 0], kp * dr["motor_strength"])
    # the one PD-law layout: each world's law is the model's (apply_pd_law) with its motors' strength
    bias = env.sim.model_view("actuator_biasprm")
    torch.testing.assert_close(bias[:, :, 1], -kp * dr["motor_strength"])
    torch.testing.assert_close(bias[:, :, 2], -kd * dr["motor_strength"])
    torch.testing.assert_close(bias[:, :, 0], torch.zeros_like(dr["motor_strength"]))
    priv = env.get_observations()["privileged"]
    torch.testing.assert_close(priv[:, 0], dr["friction"])
    torch.testing.assert_close(priv[:, 1], dr["added_mass"])
    torch.testing.assert_close(priv[:, 5:], dr["motor_strength"])


def test_heavier_world_sinks_lower_under_the_same_pd():
    env = make(n=2, quiet_dr=True)
    env.sim.model_view("body_mass")[1, env.base_body] += 4.0
    for _ in range(50):
        env.step(torch.zeros(2, env.num_actions))
    assert float(env.base_pos[1, 2]) < float(env.base_pos[0, 2]) - 0.005


def test_stands_under_pd_for_5_seconds():
    env = make(n=2, quiet_dr=True)
    steps = int(5.0 / env.policy_dt)
    heights = []
    for _ in range(steps):
        _, _, dones, _ = env.step(torch.zeros(2, env.num_actions))
        assert not dones.any()
        heights.append(env.base_pos[:, 2].clone())
    h = torch.stack(heights[steps // 5 :])  # after the drop from the spawn height has settled
    assert float(h.min()) > 0.22 and float(h.max()) < 0.36
    assert float(env.projected_gravity[:, 2].max()) < -0.98


def test_feet_positions_and_velocities_follow_the_foot_bodies():
    env = make(n=2, quiet_dr=True)
    foot = [env.scene.model.body(f).id for f in env.cfg.asset.foot_bodies]
    for _ in range(3):
        env.step(torch.zeros(2, env.num_actions))
    before = env.sim.data_view("xpos")[:, foot].clone()
    env.sim.qvel[:, 0] = 1.0  # slide the whole robot forward
    env.step(torch.zeros(2, env.num_actions))
    after = env.sim.data_view("xpos")[:, foot]
    torch.testing.assert_close(env.feet_pos, after)
    torch.testing.assert_close(env.feet_vel, (after - before) / env.policy_dt)
    assert float(env.feet_vel[..., 0].min()) > 0.3  # it moved forward
    env.episode_length_buf[0] = env.max_episode_length - 1  # world 0 times out and restarts elsewhere
    env.step(torch.zeros(2, env.num_actions))
    env.step(torch.zeros(2, env.num_actions))  # its first step: no velocity from the jump back to the spawn point
    assert torch.equal(env.feet_vel[0], torch.zeros_like(env.feet_vel[0]))
    assert env.feet_vel[1].abs().sum() > 0


def test_upside_down_robot_terminates_and_resets():
    env = make(n=2, quiet_dr=True)
    env.sim.qpos[0, 2] = 0.25
    env.sim.qpos[0, 3:7] = torch.tensor([0.0, 1.0, 0.0, 0.0])  # rolled by pi about x
    _, rew, dones, extras = env.step(torch.zeros(2, env.num_actions))
    assert dones.tolist() == [True, False]
    assert not bool(extras["time_outs"][0])
    assert float(extras["log"]["fell_by_tilt"]) == 1.0  # the one finished episode ended by tilting over
    assert float(env.projected_gravity[0, 2]) < -0.9  # world 0 was reset upright
    assert int(env.episode_length_buf[0]) == 0


def test_time_out_is_reported_separately():
    env = make(n=2, quiet_dr=True)
    env.episode_length_buf[1] = env.max_episode_length - 1
    _, _, dones, extras = env.step(torch.zeros(2, env.num_actions))
    assert dones.tolist() == [False, True]
    assert extras["time_outs"].tolist() == [False, True]
    log = extras["log"]
    assert float(log["fell_by_tilt"]) == 0.0 and float(log["fell_by_contact"]) == 0.0  # a time-out is no fall
    assert "rew_tracking_lin_vel" in log and "/metrics/lin_vel_error" in log  # episode stats beside step metrics


def test_body_frame_velocity_uses_wxyz_quaternions():
    env = make(n=1, quiet_dr=True)
    half = math.pi / 4  # yaw +90 deg: w = cos(45°), z = sin(45°)
    env.sim.qpos[0, 3:7] = torch.tensor([math.cos(half), 0.0, 0.0, math.sin(half)])
    env.sim.qvel[0, 0:3] = torch.tensor([1.0, 0.0, 0.0])  # world +x
    env._read_physics_state()
    torch.testing.assert_close(env.base_lin_vel[0], torch.tensor([0.0, -1.0, 0.0]), atol=1e-6, rtol=0)
    torch.testing.assert_close(env.projected_gravity[0], torch.tensor([0.0, 0.0, -1.0]), atol=1e-6, rtol=0)


def test_configs_are_fresh_per_make():
    cfg, _ = task_registry.make_cfgs("go2_flat")
    cfg.env.num_envs = 3
    cfg.rewards.collision.weight = -99.0
    again, _ = task_registry.make_cfgs("go2_flat")
    assert again.env.num_envs != 3 and again.rewards.collision.weight != -99.0


def test_bad_input_is_refused_at_start_up():
    with pytest.raises(UnknownTaskError, match="unknown task 'nope'"):
        task_registry.make_cfgs("nope")
    with pytest.raises(ValueError, match="num_envs"):
        make(n=0)
    with pytest.raises(ValueError, match="lin_vel_x"):
        cfg, _ = task_registry.make_cfgs("go2_flat")
        cfg.env.num_envs = 1
        cfg.commands.ranges.lin_vel_x = [1.0, 0.0]
        task_registry.make_env("go2_flat", cfg, verbose=False)
    with pytest.raises(ValueError, match=r"events\.friction\.range"):
        cfg, _ = task_registry.make_cfgs("go2_flat")
        cfg.env.num_envs = 1
        cfg.events.friction.range = [-0.5, 1.0]
        task_registry.make_env("go2_flat", cfg, verbose=False)


@pytest.mark.parametrize(
    "task, key",
    [
        ("go2_flat", "contact_force_threshold"),
        ("go2_traverse", "contact_force_threshold"),
        ("go2_traverse", "collision_force_threshold"),
    ],
)
def test_negative_force_thresholds_are_refused(task, key):
    """Below 0 N every link reads as in contact (every episode ends after a step) or as colliding in free space."""
    cfg, _ = task_registry.make_cfgs(task)
    cfg.env.num_envs = 1
    setattr(cfg.asset, key, -1.0)
    with pytest.raises(ValueError, match=f"asset.{key} must be >= 0"):
        task_registry.make_env(task, cfg, verbose=False)
