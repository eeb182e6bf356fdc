"""LeggedTraverse.place_robot: a robot put at a chosen pose, at rest, with its contacts, collision labels and collision
domain recomputed there without a step (CPU Warp)."""

from __future__ import annotations

import math

import pytest
import torch

import legged_traverse.tasks  # noqa: F401
from legged_traverse.registry import task_registry
from legged_traverse.tasks.traverse.collision import occupancy

CLEARANCE = 0.30  # [m] every env's tunnel ceiling, underside above the ground


@pytest.fixture(scope="module")
def env():
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    cfg.env.num_envs = 3
    cfg.observations.add_noise = False
    cfg.events.push = None
    cfg.obstacles.proportions = {"tunnel": 1.0}
    cfg.obstacles.overrides = {"tunnel": {"train_range": [CLEARANCE, CLEARANCE]}}  # one value at every level
    torch.manual_seed(0)
    return task_registry.make_env("go2_traverse", cfg, verbose=False)


def labelled(env, i):
    return {name for name, hit in zip(env.link_names, env.collision_labels[i].tolist(), strict=True) if hit}


def test_pose_joints_and_rest(env):
    start_x = float(env.cfg.obstacles.start_x)
    joints = env.default_dof_pos + 0.1
    before = env.sim.qpos[2].clone()
    env.place_robot([0, 1], torch.tensor([[start_x - 0.5, 0.1, 0.33], [0.2, -0.1, 0.34]]), yaw=0.5, dof_pos=joints)
    torch.testing.assert_close(env.base_pos[:2], torch.tensor([[start_x - 0.5, 0.1, 0.33], [0.2, -0.1, 0.34]]))
    half = 0.25  # yaw 0.5 rad about z
    torch.testing.assert_close(env.base_quat[:2], torch.tensor([[math.cos(half), 0.0, 0.0, math.sin(half)]] * 2))
    torch.testing.assert_close(env.dof_pos[:2], joints.expand(2, -1))
    torch.testing.assert_close(env.sim.ctrl[:2], joints.expand(2, -1))  # the PD targets hold that pose
    assert (env.sim.qvel[:2] == 0.0).all()
    torch.testing.assert_close(env.sim.qpos[2], before)  # other envs stay where they were


def test_labels_and_collision_domain_under_a_low_ceiling(env):
    start_x = float(env.cfg.obstacles.start_x)
    torch.testing.assert_close(env.course.difficulty(), torch.full((3,), CLEARANCE))
    env.place_robot([0], [start_x + 0.5, 0.0, 0.32])  # standing height, inside the tunnel: the back hits the ceiling
    env.place_robot([1], [start_x + 0.5, 0.0, 0.18])  # crouched below it
    env.place_robot([2], [start_x - 1.0, 0.0, 0.32])  # 1 m before the tunnel's mouth
    assert "base" in labelled(env, 0)
    assert float(env.link_obstacle_force[0, env.link_names.index("base")]) > 1.0
    assert not labelled(env, 1) and not labelled(env, 2)

    # yaw 0: the same boxes, tested straight
    ref = occupancy(env.base_pos, torch.zeros(3), env.domain_offsets, env.course.centers, env.course.halves)
    assert (env.collision_domain == ref).all()
    assert env.collision_domain[0].any() and env.collision_domain[1].any()  # the ceiling is in the 0.5 m box above
    assert not env.collision_domain[2].any()  # the box reaches 0.45 m ahead: the tunnel is out of sight


def test_a_step_after_placing_starts_from_the_pose(env):
    start_x = float(env.cfg.obstacles.start_x)
    env.place_robot([0, 1, 2], [start_x - 0.8, 0.0, 0.32])
    env.step(torch.zeros(3, env.num_actions))
    assert (env.base_pos[:, 0] - (start_x - 0.8)).abs().max() < 0.05  # at rest: it stays about where it was put
    history = env.history.view(3, env.history_length, -1)
    assert (history == history[:, -1:]).all()  # the placed envs' history starts afresh from the new pose


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(env_ids=[0, 5], pos=[0.0, 0.0, 0.3]), "env_ids must be indices"),
        (dict(env_ids=[0], pos=[0.0, 0.3]), "pos must have shape"),
        (dict(env_ids=[0, 1], pos=[0.0, 0.0, 0.3], yaw=[0.1, 0.2, 0.3]), "yaw must have shape"),
        (dict(env_ids=[0], pos=[0.0, 0.0, 0.3], dof_pos=[0.0] * 5), "dof_pos must have shape"),
    ],
)
def test_bad_input_is_one_clear_error(env, kwargs, message):
    with pytest.raises(ValueError, match=message):
        env.place_robot(**kwargs)
