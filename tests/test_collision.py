"""Collision domain against a brute-force reference; per-world obstacle slots seen by the broadphase; per-link
collision labels with known answers on the Go2 (CPU Warp)."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
import torch

import legged_traverse.tasks  # noqa: F401
from legged_traverse.registry import task_registry
from legged_traverse.sim.scene import OBSTACLE_BODY
from legged_traverse.sim.warp_sim import SimOptions, WarpSim
from legged_traverse.tasks.traverse.collision import grid_offsets, link_collisions, occupancy


# ---------------------------------------------------------------------------------------------- collision domain
def test_grid_has_the_papers_size():
    off = grid_offsets((0.90, 0.40, 0.50), 0.05)
    assert off.shape == (18 * 8 * 10, 3)
    assert float(off[:, 0].min()) == pytest.approx(-0.425) and float(off[:, 0].max()) == pytest.approx(0.425)
    assert float(off[:, 2].min()) == pytest.approx(-0.225) and float(off[:, 2].max()) == pytest.approx(0.225)
    with pytest.raises(ValueError, match="does not divide"):
        grid_offsets((0.90, 0.40, 0.50), 0.07)


def test_occupancy_matches_brute_force():
    g = torch.Generator().manual_seed(0)
    n, b = 5, 3
    off = grid_offsets((0.90, 0.40, 0.50), 0.1)
    base = torch.rand(n, 3, generator=g) * torch.tensor([1.0, 1.0, 0.4])
    yaw = (torch.rand(n, generator=g) - 0.5) * 2 * math.pi
    centers = base.unsqueeze(1) + (torch.rand(n, b, 3, generator=g) - 0.5) * 0.8
    halves = 0.05 + torch.rand(n, b, 3, generator=g) * 0.2
    got = occupancy(base, yaw, off, centers, halves)
    for i in range(n):
        c, s = math.cos(yaw[i]), math.sin(yaw[i])
        for p in range(off.shape[0]):
            ox, oy, oz = off[p].tolist()
            pt = np.array([base[i, 0] + c * ox - s * oy, base[i, 1] + s * ox + c * oy, base[i, 2] + oz])
            ref = any(np.all(np.abs(pt - centers[i, k].numpy()) <= halves[i, k].numpy()) for k in range(b))
            assert bool(got[i, p]) == ref, (i, p)
    assert got.any() and not got.all()


def test_feet_on_top_are_support_but_against_a_riser_collide():
    force = torch.tensor([[[0.0, 0.0, 30.0], [20.0, 0.0, 5.0], [0.0, 0.5, 0.2]]])  # top, riser, too weak
    is_foot = torch.tensor([True, True, True])
    assert link_collisions(force, 1.0, is_foot).tolist() == [[False, True, False]]
    assert link_collisions(force, 1.0, torch.tensor([False, False, False])).tolist() == [[True, True, False]]


# ---------------------------------------------------------------------------------------------- broadphase
SLOT_XML = f"""
<mujoco>
  <option timestep="0.005"/>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 1"/>
    <body name="{OBSTACLE_BODY}" mocap="true"><geom name="slot" type="box" size="0.2 0.2 0.05" pos="0 0 0.05"/></body>
    <body name="ball" pos="0 0 1"><freejoint/><geom type="sphere" size="0.05" mass="0.1"/></body>
  </worldbody>
  <sensor><contact body1="ball" body2="{OBSTACLE_BODY}" data="found force" reduce="netforce"/></sensor>
</mujoco>
"""


def test_broadphase_sees_per_world_slot_geometry():
    m = mujoco.MjModel.from_xml_string(SLOT_XML)
    fields = ("geom_pos", "geom_size", "geom_rbound", "geom_aabb")
    sim = WarpSim(m, SimOptions(num_worlds=4, device="cpu", decimation=10, nconmax=8, batched_fields=fields))
    slot = m.geom("slot").id
    heights = torch.tensor([0.05, 0.15, 0.30, 0.45])  # box top per world
    half = torch.stack([torch.full((4,), 0.2), torch.full((4,), 0.2), heights / 2], dim=1)
    sim.model_view("geom_pos")[:, slot] = torch.stack([torch.zeros(4), torch.zeros(4), heights / 2], dim=1)
    sim.model_view("geom_size")[:, slot] = half
    sim.model_view("geom_rbound")[:, slot] = torch.norm(half, dim=1)
    sim.model_view("geom_aabb")[:, slot, 1] = half
    for _ in range(40):  # 2 s
        sim.step()
    sim.check_overflow()
    ball_z = sim.qpos[:, 2]
    torch.testing.assert_close(ball_z, heights + 0.05, atol=3e-3, rtol=0)  # resting on each world's own box top
    found, fz = sim.sensordata[:, 0], sim.sensordata[:, 3]
    assert (found >= 1).all()
    torch.testing.assert_close(fz.abs(), torch.full((4,), 0.1 * 9.81), atol=0.05, rtol=0)


# ---------------------------------------------------------------------------------------------- labels on the Go2
def traverse_env(n: int = 1):
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    cfg.env.num_envs = n
    cfg.observations.add_noise = False
    for name in ("friction", "added_mass", "com_displacement", "motor_strength", "push"):
        setattr(cfg.events, name, None)  # nominal physics, no pushes
    cfg.init_state.dof_pos_reset_scale = [1.0, 1.0]
    cfg.init_state.base_vel_reset = 0.0
    torch.manual_seed(0)
    return task_registry.make_env("go2_traverse", cfg, verbose=False)


def standing_env():
    """A Go2 that has stood up in the open (obstacle slots parked far below)."""
    env = traverse_env()
    place_boxes(env, [(0.0, 0.0, -5.0)], [(0.01, 0.01, 0.01)])
    settle(env, 40)
    return env


def place_boxes(env, centers, halves):
    """Put explicit boxes (course frame) into world 0's slots, parking the rest."""
    ids = torch.tensor([0])
    env.course.centers[0] = torch.tensor([[0.0, 0.0, -10.0]] * env.course.num_slots)
    env.course.halves[0] = torch.tensor([[0.01, 0.01, 0.01]] * env.course.num_slots)
    for k, (c, h) in enumerate(zip(centers, halves, strict=True)):
        env.course.centers[0, k] = torch.tensor(c)
        env.course.halves[0, k] = torch.tensor(h)
    env._write_slot_geometry(ids)


def settle(env, steps: int):
    """Step with zero actions; the set of links flagged at any step, and the peak force per link."""
    labels = torch.zeros(len(env.link_names), dtype=torch.bool)
    env.peak_force = torch.zeros(len(env.link_names))
    for _ in range(steps):
        env.step(torch.zeros(env.num_envs, env.num_actions))
        labels |= env.collision_labels[0]
        env.peak_force = torch.maximum(env.peak_force, env.link_obstacle_force[0])
    return {name for name, hit in zip(env.link_names, labels.tolist(), strict=True) if hit}


def test_trunk_pressed_into_a_tunnel_ceiling():
    env = standing_env()
    base_z = float(env.base_pos[0, 2])
    # a ceiling beam over the middle of the trunk (|x| < 10 cm, clear of the hips at |x| > 14 cm), its underside
    # 4.5 cm above the base centre: 1.2 cm into the trunk, whose top is 5.7 cm up
    x0 = float(env.base_pos[0, 0])
    place_boxes(env, [(x0, 0.0, base_z + 0.045 + 0.1)], [(0.10, 0.5, 0.1)])
    hit = settle(env, 5)
    assert hit == {"base"}
    assert float(env.peak_force[env.link_names.index("base")]) > 1.0


def test_hip_against_a_crack_wall():
    env = standing_env()
    m = env.scene.model
    hip = env.sim.data_view("xpos")[0, m.body("FL_hip").id]
    # a crack wall on the left beside the front-left hip only: its inner face 1 cm inside the hip cylinder's outer
    # end (hip body + 8 cm offset + 2 cm half length), from 3.5 cm above the hip axis: above the thigh
    face = float(hip[1]) + 0.08 + 0.02 - 0.01
    place_boxes(env, [(float(hip[0]), face + 0.5, float(hip[2]) + 0.085)], [(0.045, 0.5, 0.05)])
    hit = settle(env, 3)
    assert "FL_hip" in hit
    assert not {"FR_hip", "RR_hip", "RL_hip", "base"} & hit  # only the hip beside the wall


def test_foot_on_the_highland_riser_and_on_its_top():
    env = standing_env()
    m = env.scene.model
    foot_x = float(env.sim.data_view("xpos")[0, m.body("FL_foot").id, 0])
    riser = foot_x + 0.022 - 0.004  # 4 mm into the front-left foot sphere
    place_boxes(env, [(riser + 1.0, 0.0, 0.04)], [(1.0, 1.5, 0.04)])  # an 8 cm step, below the head's overhang
    hit = settle(env, 2)
    assert "FL_foot" in hit
    assert hit <= {"FL_foot", "FR_foot"}  # nothing else touches the step

    env2 = traverse_env()  # the whole robot standing on a platform: its feet are supported, not colliding
    env2.sim.qpos[0, 2] += 0.10
    place_boxes(env2, [(0.0, 0.0, 0.05)], [(1.5, 1.5, 0.05)])
    for _ in range(40):
        env2.step(torch.zeros(1, env2.num_actions))
    feet = env2.link_obstacle_force[0, env2.feet_idx]
    assert (feet > 1.0).all()  # the feet do press on the obstacle...
    assert not env2.collision_labels[0, env2.feet_idx].any()  # ...but that is ground, not collision
    assert not env2.feet_air_time[0].any()  # and, like the ground, contact: no foot is in the air


def test_collision_domain_sees_the_obstacle_ahead():
    env = traverse_env()
    place_boxes(env, [(0.40, 0.0, 0.3)], [(0.05, 1.0, 0.3)])  # a thin wall 35-45 cm ahead of the base
    env._read_physics_state()
    env._compute_observations()
    dom = env.collision_domain[0]
    pts = env.domain_offsets + env.base_pos[0]
    ahead = (pts[:, 0] > 0.36) & (pts[:, 0] < 0.44)
    assert dom[ahead].all() and not dom[~ahead].any()
