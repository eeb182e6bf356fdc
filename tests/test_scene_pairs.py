"""Collision pairs of the compiled scene: only robot-world pairs are ever tested, in C MuJoCo and MuJoCo-Warp, and
the world geoms' collision bits lose no robot-world contact."""

from __future__ import annotations

import contextlib
import io

import mujoco
import mujoco_warp as mjw
import numpy as np
import warp as wp

import legged_traverse.tasks  # noqa: F401
from legged_traverse.registry import task_registry
from legged_traverse.runner_factory import make_runner
from legged_traverse.sim import scene as scene_module
from legged_traverse.sim.scene import OBSTACLE_BODY, build_scene
from legged_traverse.terrain.course import make_obstacles
from legged_traverse.utils.cli import seed_everything


def traverse_scene():
    c, _ = task_registry.make_cfgs("go2_traverse")
    slots = max(o.num_boxes for o in make_obstacles(c.obstacles)[0])
    scene = build_scene(c.asset.file, list(c.asset.link_bodies), c.sim.dt, 4, 4, obstacle_slots=slots)
    return scene, c


def world_geoms(m: mujoco.MjModel) -> set[int]:
    world = {0, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, OBSTACLE_BODY)}
    return {g for g in range(m.ngeom) if m.geom_bodyid[g] in world}


def contacts(m: mujoco.MjModel, init_pos) -> set[tuple[int, int]]:
    """Geom pairs in contact after ``mj_forward`` with the robot's base at ``init_pos`` (joints at zero)."""
    d = mujoco.MjData(m)
    d.qpos[:3] = init_pos
    d.qpos[3] = 1.0
    mujoco.mj_forward(m, d)
    return {tuple(sorted((int(d.contact.geom1[i]), int(d.contact.geom2[i])))) for i in range(d.ncon)}


def place(m: mujoco.MjModel, slot_geoms: list[int], boxes) -> None:
    """Move slot boxes at run time. C MuJoCo's midphase keeps the bounding tree compiled around the parked boxes, so
    it is turned off here (MuJoCo-Warp reads the per-geom bounds the env writes)."""
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_MIDPHASE)
    for g, (center, half) in zip(slot_geoms, boxes, strict=True):
        m.geom_pos[g], m.geom_size[g] = center, half
        m.geom_rbound[g] = float(np.linalg.norm(half))
        m.geom_aabb[g] = [0.0, 0.0, 0.0, *half]


def test_warp_tests_only_robot_world_pairs():
    scene, _ = traverse_scene()
    m = scene.model
    world = world_geoms(m)
    with wp.ScopedDevice("cpu"):
        pairs = mjw.put_model(m).nxn_geom_pair_filtered.numpy()
    robot_colliding = [g for g in range(m.ngeom) if g not in world and (m.geom_contype[g] or m.geom_conaffinity[g])]
    assert len(pairs) == len(robot_colliding) * len(world)
    assert all((int(a) in world) != (int(b) in world) for a, b in pairs)
    for a in world:  # by the bits alone, whatever the bodies
        for b in world:
            assert not (m.geom_contype[a] & m.geom_conaffinity[b])


def test_world_bits_keep_every_robot_world_contact_and_no_world_world_one():
    scene, c = traverse_scene()
    m = scene.model
    world = world_geoms(m)
    legacy = build_scene(c.asset.file, list(c.asset.link_bodies), c.sim.dt, 4, 4, len(scene.slot_geoms)).model
    for g in world:  # the bits before: contype = conaffinity = 1 on the floor and the slots
        legacy.geom_contype[g], legacy.geom_conaffinity[g] = 1, 1
    x, z = float(c.init_state.pos[0]), float(c.init_state.pos[2])
    # slot 0 under the robot's legs (the feet sink into its top), slot 1 sunk into the floor ahead of it
    boxes = [((x, 0.0, 0.05), (0.3, 0.3, 0.1)), ((x + 1.0, 0.0, 0.0), (0.2, 0.5, 0.2))][: len(scene.slot_geoms)]
    for model in (m, legacy):
        place(model, scene.slot_geoms, boxes)
    now, before = contacts(m, (x, 0.0, z)), contacts(legacy, (x, 0.0, z))
    assert now == before  # no robot-world contact lost (and none gained)
    assert any(a in scene.slot_geoms or b in scene.slot_geoms for a, b in now)  # the legs do touch the box
    assert not any(a in world and b in world for a, b in now)


def train_losses(iterations: int = 3) -> list[dict[str, float]]:
    """The losses of each PPO update of a short go2_traverse run on a fixed seed (4 envs, 8 steps per iteration)."""
    env_cfg, train_cfg = task_registry.make_cfgs("go2_traverse")
    env_cfg.env.num_envs = 4
    train_cfg.runner.num_steps_per_env = 8
    seed_everything(0)
    env = task_registry.make_env("go2_traverse", env_cfg, verbose=False)
    with contextlib.redirect_stdout(io.StringIO()):
        runner = make_runner(env, train_cfg, log_dir=None, device="cpu")
    losses, update = [], runner.alg.update
    runner.alg.update = lambda: losses.append(update()) or losses[-1]
    runner.learn(iterations)
    return losses


def test_the_world_bits_leave_training_exactly_as_it_was(monkeypatch):
    now = train_losses()
    monkeypatch.setattr(scene_module, "WORLD_CONTYPE", 1)  # the bits before: contype = conaffinity = 1
    monkeypatch.setattr(scene_module, "WORLD_CONAFFINITY", 1)
    assert train_losses() == now and len(now) == 3
