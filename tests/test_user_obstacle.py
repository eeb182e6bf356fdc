"""A user's obstacle type defined outside the package (tests/user_obstacles/my_obstacles.py, loaded from its path):
registration, slot geometry in the sim, stepping, the collision domain, start-up errors, and the warning for a box
thinner than the collision-domain grid (CPU Warp)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest
import torch

import legged_traverse.tasks  # noqa: F401
from legged_traverse.registry import task_registry
from legged_traverse.tasks.traverse.collision import ThinObstacleWarning, grid_offsets, occupancy, thin_obstacle_lines
from legged_traverse.terrain.course import ObstacleCourse
from legged_traverse.terrain.obstacles import OBSTACLE_TYPES, Obstacle
from legged_traverse.terrain.obstacles.base import stack_boxes, vec3
from legged_traverse.utils.math import yaw_from_quat

MODULE_PATH = Path(__file__).resolve().parent / "user_obstacles" / "my_obstacles.py"
N = 4


def load_user_module():
    spec = importlib.util.spec_from_file_location("user_my_obstacles", MODULE_PATH)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def user():
    mod = load_user_module()
    assert mod.register() == mod.register() == "go2_stairs_user"  # idempotent
    return mod


def quiet_cfg(task: str, n: int = N):
    cfg, _ = task_registry.make_cfgs(task)
    cfg.env.num_envs = n
    cfg.observations.add_noise = False
    cfg.events.push = None
    return cfg


@pytest.fixture(scope="module")
def env(user):
    torch.manual_seed(0)
    return task_registry.make_env(user.TASK, quiet_cfg(user.TASK), verbose=False)


def stairs_ids(env):
    return (env.course.type_idx == env.course.names.index("stairs")).nonzero().flatten()


def test_module_is_not_part_of_the_package(user):
    assert "legged_traverse" not in Path(user.__file__).resolve().parts[-3:-1]
    assert OBSTACLE_TYPES["stairs"] is user.Stairs
    assert "go2_stairs_user" in task_registry.names


def test_stairs_geometry_in_the_sim(user, env):
    course = env.course
    assert course.names == ["stairs", "tunnel"] and course.num_slots == 3
    ids = stairs_ids(env)
    assert ids.tolist() == [0, 1]  # half the envs, in order of the proportions
    rows, cols = ids.unsqueeze(1), env.slot_geoms.unsqueeze(0)
    torch.testing.assert_close(env.sim.model_view("geom_size")[rows, cols], course.halves[ids])
    torch.testing.assert_close(env.sim.model_view("geom_pos")[rows, cols], course.centers[ids])

    start_x = float(env.cfg.obstacles.start_x)
    rise = course.difficulty(ids)
    assert ((rise >= 0.05 - 1e-6) & (rise <= 0.15 + 1e-6)).all()  # train range
    c, h = user.Stairs().boxes(rise, course.side[ids], start_x)
    torch.testing.assert_close(course.centers[ids], c)
    torch.testing.assert_close(course.halves[ids], h)
    # what the module says: three steps from start_x, touching, tops at 1, 2, 3 x the rise, bottoms on the ground
    front, back = c[..., 0] - h[..., 0], c[..., 0] + h[..., 0]
    torch.testing.assert_close(front[:, 0], torch.full_like(rise, start_x))
    torch.testing.assert_close(front[:, 1:], back[:, :-1])
    torch.testing.assert_close(c[..., 2] + h[..., 2], rise.unsqueeze(1) * torch.tensor([1.0, 2.0, 3.0]))
    torch.testing.assert_close(c[..., 2] - h[..., 2], torch.zeros_like(c[..., 2]))

    tunnel = torch.tensor([2, 3])  # one box: the other two slots stay parked below the floor
    assert (env.sim.model_view("geom_pos")[tunnel.unsqueeze(1), env.slot_geoms[1:].unsqueeze(0), 2] < -5).all()


def test_steps_with_random_actions(env):
    torch.manual_seed(1)
    for _ in range(5):
        obs, rew, done, extras = env.step(torch.randn(N, env.num_actions) * 0.5)
        assert rew.shape == (N,) and done.shape == (N,) and torch.isfinite(rew).all()
    expected = {
        "policy": 45,
        "history": 45 * 10,
        "privileged": 17,
        "base_velocity": 3,
        "collision_domain": env.domain_offsets.shape[0],
        "collision_labels": len(env.link_names),
        "collision_forces": len(env.link_names),
    }
    assert {k: v.shape for k, v in obs.items()} == {k: torch.Size([N, d]) for k, d in expected.items()}
    for name, value in obs.items():
        assert torch.isfinite(value.float()).all(), name


def test_collision_domain_in_front_of_the_stairs(user, env):
    course, ids = env.course, stairs_ids(env)
    course.level[ids] = course.num_levels - 1  # the hardest rise: 0.15 m
    course.rebuild(ids)
    env._write_slot_geometry(ids)
    start_x = float(env.cfg.obstacles.start_x)
    env.sim.qpos[ids, 0:3] = torch.tensor([start_x - 0.20, 0.0, 0.30])  # base 20 cm before the first riser
    env.sim.qpos[ids, 3:7] = torch.tensor([1.0, 0.0, 0.0, 0.0])
    env._read_physics_state()
    env._compute_observations()

    dom = env.collision_domain[ids]
    assert dom.any(dim=1).all()  # every stairs env sees the first step
    pts = env.domain_offsets.unsqueeze(0) + env.base_pos[ids].unsqueeze(1)  # yaw 0: course frame = base frame + pos
    assert (pts[dom][:, 0] >= start_x - 1e-6).all()  # nothing occupied before the riser
    assert (pts[dom][:, 2] <= 0.15 + 1e-6).all()  # only the first step (tops at 0.15 m) is within 22.5 cm
    first = (pts[..., 0] >= start_x) & (pts[..., 2] <= 0.15)
    assert (dom == first).all()
    c, h = user.Stairs().boxes(course.difficulty(ids), course.side[ids], start_x)  # the same boxes, straight
    ref = occupancy(env.base_pos[ids], yaw_from_quat(env.base_quat[ids]), env.domain_offsets, c, h)
    assert (dom == ref).all()


def test_reversed_range_fails_at_task_start_up(user):
    class ReversedStairs(user.Stairs):
        name = "reversed_stairs_user"
        train_range = [0.15, 0.05]  # [hard, easy]: wrong way round for harder_when_larger = True

    try:
        cfg = quiet_cfg(user.TASK, n=1)
        cfg.obstacles.proportions = {"reversed_stairs_user": 1.0}
        with pytest.raises(ValueError, match="reversed"):
            task_registry.make_env(user.TASK, cfg, verbose=False)
        cfg.obstacles.proportions = {"stairs": 1.0}
        cfg.obstacles.overrides = {"stairs": {"test_range": [0.15, 0.10]}}
        with pytest.raises(ValueError, match="reversed"):
            task_registry.make_env(user.TASK, cfg, verbose=False)
    finally:
        OBSTACLE_TYPES.pop("reversed_stairs_user", None)


class Hurdle(Obstacle):
    """A user's hurdle: two posts and a 4 cm bar across the path, its top at the difficulty value."""

    name = "hurdle_user"
    num_boxes = 3
    train_range = [0.15, 0.25]
    test_range = [0.20, 0.25]
    measures = "height of the bar's top [m]"
    bar = 0.04  # [m] thick along x and z: thinner than the 0.05 m collision-domain grid
    width = 1.0  # [m] between the posts

    def boxes(self, value: torch.Tensor, side: torch.Tensor, start_x: float):
        x, post = start_x + self.bar / 2, 0.05
        posts = [
            (vec3(value, x, s * self.width / 2, value / 2), vec3(value, post / 2, post / 2, value / 2)) for s in (-1, 1)
        ]
        bar = (vec3(value, x, 0.0, value - self.bar / 2), vec3(value, self.bar / 2, self.width / 2, self.bar / 2))
        return stack_boxes(*posts, bar)


def test_built_in_obstacles_are_thick_enough_for_the_grid():
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    cfg.obstacles.num_levels = 10
    for use_test in (False, True):
        cfg.obstacles.use_test_ranges = use_test
        course = ObstacleCourse(cfg.obstacles, 2, "cpu")
        assert thin_obstacle_lines(course, float(cfg.collision_domain.resolution)) == []


def test_the_thin_box_check_reads_the_course_table():
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    course = ObstacleCourse(cfg.obstacles, 2, "cpu")
    side = torch.tensor([-1.0, 1.0]).repeat(course.num_levels)  # the table's rows: level-major, side-minor
    for k, obstacle in enumerate(course.obstacles):
        values, centers, halves = course.type_boxes(k)
        torch.testing.assert_close(values, course.values[k].repeat_interleave(2))
        c, h = obstacle.boxes(values, side, float(cfg.obstacles.start_x))
        torch.testing.assert_close((centers, halves), (c, h))
    assert len(thin_obstacle_lines(course, 1.0)) == len(course.obstacles)  # every box is thinner than 1 m somewhere


def test_an_obstacle_thinner_than_the_grid_warns_at_start_up(user):
    cfg = quiet_cfg(user.TASK)
    spacing = float(cfg.collision_domain.resolution)
    offsets = grid_offsets(tuple(cfg.collision_domain.size), spacing)
    base = torch.tensor([[1.0, 0.0, 0.30]])  # 20 cm before the bar, the grid's rows at z = 0.075, 0.125, ...
    seen = {}
    for top in (0.22, 0.23):  # why it warns: a bar between two rows of points is invisible, one on a row is not
        c, h = Hurdle().boxes(torch.tensor([top]), torch.ones(1), 1.2)
        seen[top] = int(occupancy(base, torch.zeros(1), offsets, c[:, 2:], h[:, 2:]).sum())
    assert seen[0.22] == 0 and seen[0.23] > 0, seen
    try:
        cfg.obstacles.proportions = {"hurdle_user": 1.0, "tunnel": 1.0}
        with pytest.warns(ThinObstacleWarning) as record:
            env = task_registry.make_env(user.TASK, cfg, verbose=False)
        lines = [str(w.message) for w in record if issubclass(w.category, ThinObstacleWarning)]
        assert len(lines) == 1, lines  # one line for the type, naming its thinnest box
        assert lines[0].startswith("obstacle 'hurdle_user': box 2 is 0.04 m thick along ")
        assert f"grid spacing collision_domain.resolution = {spacing:g} m" in lines[0]
        assert env.course.names == ["hurdle_user", "tunnel"]
    finally:
        OBSTACLE_TYPES.pop("hurdle_user", None)


def test_compare_layouts_lays_out_the_tasks_own_types(user):
    from legged_traverse.scripts.compare_layouts import compare

    out = compare(num_envs=2, levels=2, steps=2, device="cpu", task=user.TASK)
    assert out["task"] == user.TASK and out["obstacle_types"] == ["stairs", "tunnel"]
    builtin = compare(num_envs=2, levels=2, steps=2, device="cpu", task="go2_traverse")
    # the grid holds each type's boxes at each level: stairs 3 + tunnel 1 against the four built-in types' 1+1+1+2
    assert out["grid_geoms_per_world"] - builtin["grid_geoms_per_world"] == 2 * (3 + 1) - 2 * (1 + 1 + 1 + 2)
