"""The penetrable-wall stage (cfg.obstacles.penetrable): the box signed distance and sphere penetration, the solid
ramp, parked slot geoms with the course boxes kept, the wall_penetration term against the contact labels, the off
switch bit-identical to no stage, no host syncs, and the step counter carried on by a resume (CPU Warp)."""

from __future__ import annotations

import io
import math
import sys
from types import SimpleNamespace

import pytest
import torch

from legged_traverse.envs.rewards import REWARDS
from legged_traverse.registry import task_registry
from legged_traverse.terrain.course import PARKED_CENTER, PARKED_HALF
from legged_traverse.terrain.penetrable_walls import PenetrableWalls, penetrable_settings, solid_probability
from legged_traverse.terrain.penetration import box_signed_distance, sphere_penetration
from legged_traverse.utils.config import class_to_dict
from legged_traverse.utils.host_syncs import count_host_syncs

WIDTH = 0.30  # [m] every crack's free width, at every level
SOLID_FROM, SOLID_FULL = 100, 200  # policy steps
UNIT_BOX = (torch.zeros(1, 1, 3), torch.ones(1, 1, 3))  # centre 0, half size 1: the cube [-1, 1]^3


# --------------------------------------------------------------------------- geometry
@pytest.mark.parametrize(
    "point, distance",
    [
        ((3.0, 0.0, 0.0), 2.0),  # outside, in front of a face
        ((1.0, 0.5, -0.2), 0.0),  # on a face
        ((0.25, 0.0, 0.0), -0.75),  # inside: minus the distance to the nearest face
        ((0.0, 0.0, 0.0), -1.0),  # the centre
        ((2.0, 2.0, 2.0), math.sqrt(3.0)),  # beyond a corner: the distance to the corner
        ((1.0, 1.0, 1.0), 0.0),  # on the corner
        ((2.0, -3.0, 0.0), math.sqrt(5.0)),  # beyond an edge
    ],
)
def test_box_signed_distance_known_answers(point, distance):
    d = box_signed_distance(torch.tensor([[point]]), *UNIT_BOX)
    assert d.shape == (1, 1, 1)
    assert float(d) == pytest.approx(distance, abs=1e-6)


def test_box_signed_distance_batched_over_envs_points_and_boxes():
    points = torch.tensor([[[0.0, 0.0, 0.0], [5.0, 0.0, 0.0]], [[0.0, 2.5, 0.0], [0.0, 0.0, 0.0]]])  # (2 envs, 2, 3)
    centers = torch.tensor([[[0.0, 0.0, 0.0], [5.0, 0.0, 0.0]], [[0.0, 2.0, 0.0], [0.0, -4.0, 0.0]]])  # (2, 2 boxes)
    halves = torch.tensor([[[1.0, 1.0, 1.0], [0.5, 0.5, 0.5]], [[0.1, 0.1, 0.1], [1.0, 1.0, 1.0]]])
    d = box_signed_distance(points, centers, halves)
    assert d.shape == (2, 2, 2)  # (envs, points, boxes)
    expected = torch.tensor([[[-1.0, 4.5], [4.0, -0.5]], [[0.4, 5.5], [1.9, 3.0]]])
    torch.testing.assert_close(d, expected)


def test_sphere_penetration_sums_the_depth_over_spheres_and_boxes():
    centers = torch.tensor([[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]]])
    halves = torch.ones(1, 2, 3)
    touching, on_face, inside = [2.1, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.7]  # inside: 0.3 from the top face
    depth = sphere_penetration(torch.tensor([[touching, on_face, inside]]), 0.1, centers, halves)
    assert depth.shape == (1,)
    assert float(depth) == pytest.approx(0.0 + 0.1 + 0.4, abs=1e-6)
    assert float(sphere_penetration(torch.tensor([[[3.0, 0.0, 0.0]]]), 0.1, centers, halves)) == 0.0  # free


def test_bad_shapes_are_one_line_errors():
    with pytest.raises(ValueError, match="expected points"):
        box_signed_distance(torch.zeros(1, 2, 2), *UNIT_BOX)


# --------------------------------------------------------------------------- settings and the ramp
def obstacles_cfg(**penetrable) -> SimpleNamespace:
    return SimpleNamespace(curriculum=True, penetrable=SimpleNamespace(**penetrable))


@pytest.mark.parametrize(
    "step, probability", [(0, 0.0), (SOLID_FROM, 0.0), (150, 0.5), (175, 0.75), (SOLID_FULL, 1.0), (10**6, 1.0)]
)
def test_the_solid_probability_ramps_linearly(step, probability):
    assert solid_probability(step, SOLID_FROM, SOLID_FULL) == pytest.approx(probability)


def test_equal_ends_switch_at_once():
    assert solid_probability(49, 50, 50) == 0.0 and solid_probability(50, 50, 50) == 1.0


@pytest.mark.parametrize(
    "settings, error, message",
    [
        (dict(types=["crak"]), KeyError, "unknown obstacle type"),
        (dict(types="crack"), ValueError, "must be a list"),
        (dict(types=["crack"], solid_from_step=5, solid_full_step=4), ValueError, "must not exceed"),
        (dict(types=["crack"], solid_from_step=-1), ValueError, "solid_from_step must be >= 0"),
        (dict(types=["crack"], penetration_link_radius=-0.01), ValueError, "penetration_link_radius must be >= 0"),
    ],
)
def test_bad_settings_fail_with_one_line_errors(settings, error, message):
    with pytest.raises(error, match=message):
        penetrable_settings(obstacles_cfg(**settings))


def test_settings_default_to_off_without_the_group():
    assert penetrable_settings(SimpleNamespace())[0] == []


def test_draws_follow_the_ramp_and_keep_the_envs_not_reset():
    n = 4000
    type_idx = torch.arange(n) % 2  # even envs: crack (listed), odd: tunnel
    walls = PenetrableWalls(
        obstacles_cfg(types=["crack"], solid_from_step=SOLID_FROM, solid_full_step=SOLID_FULL),
        type_idx,
        ["crack", "tunnel"],
        torch.zeros(1, dtype=torch.long),
    )
    crack = type_idx == 0
    walls.redraw(torch.ones(n, dtype=torch.bool), 0)
    assert (walls.penetrable == crack).all()  # the ramp at 0: every crack penetrable, other types never
    torch.manual_seed(0)
    walls.redraw(torch.ones(n, dtype=torch.bool), 150)
    solid = float(walls.solid_fraction_per_type()["crack"])
    assert 0.45 < solid < 0.55 and not walls.penetrable[~crack].any()
    before = walls.penetrable.clone()
    first_half = torch.arange(n) < n // 2
    walls.redraw(first_half, SOLID_FULL)
    assert not walls.penetrable[first_half].any()
    assert (walls.penetrable[~first_half] == before[~first_half]).all()


def test_without_the_curriculum_every_wall_is_solid():
    cfg = obstacles_cfg(types=["crack"], solid_from_step=SOLID_FROM, solid_full_step=SOLID_FULL)
    cfg.curriculum = False  # as evaluation sets it
    walls = PenetrableWalls(cfg, torch.zeros(4, dtype=torch.long), ["crack"], torch.zeros(1, dtype=torch.long))
    walls.redraw(torch.ones(4, dtype=torch.bool), 0)
    assert not walls.penetrable.any()
    assert float(walls.solid_fraction_per_type()["crack"]) == 1.0


# --------------------------------------------------------------------------- the stage in the env
def make_cfg(n: int = 4, **penetrable):
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    cfg.env.num_envs = n
    cfg.observations.add_noise = False
    cfg.events.push = None
    cfg.obstacles.proportions = {"crack": 1.0, "tunnel": 1.0}
    cfg.obstacles.overrides = {"crack": {"train_range": [WIDTH, WIDTH]}}  # one width at every level
    for key, value in penetrable.items():
        setattr(cfg.obstacles.penetrable, key, value)
    return cfg


def test_the_env_checks_the_settings_at_start_up():
    with pytest.raises(ValueError, match="must not exceed"):
        task_registry.make_env("go2_traverse", make_cfg(types=["crack"], solid_from_step=9, solid_full_step=1))


@pytest.fixture(scope="module")
def env():
    cfg = make_cfg(types=["crack"], solid_from_step=SOLID_FROM, solid_full_step=SOLID_FULL)
    cfg.rewards.wall_penetration.weight = -10.0
    torch.manual_seed(0)
    return task_registry.make_env("go2_traverse", cfg, verbose=False)


def reset_at(env, step: int) -> None:
    env.common_step_counter = step
    env.reset_idx(torch.arange(env.num_envs))


def slot_boxes(env) -> tuple[torch.Tensor, torch.Tensor]:
    cols = env.slot_geoms
    return env.sim.model_view("geom_pos")[:, cols], env.sim.model_view("geom_size")[:, cols]


def crack_envs(env) -> torch.Tensor:
    return env.course.type_idx == env.course.names.index("crack")


def place_in_the_wall(env, envs: torch.Tensor) -> None:
    """The base on the left wall's inner face, halfway along the crack: the left legs are inside the wall."""
    x = float(env.cfg.obstacles.start_x) + 0.75
    env.place_robot(envs, [x, WIDTH / 2, 0.32])


def test_penetrable_envs_park_their_slot_geoms_but_keep_their_course_boxes(env):
    reset_at(env, 0)
    crack = crack_envs(env)
    assert crack.any() and (~crack).any()
    assert (env.penetrable_walls.penetrable == crack).all()
    pos, size = slot_boxes(env)
    parked_center, parked_half = torch.tensor(PARKED_CENTER), torch.tensor(PARKED_HALF)
    assert (pos[crack] == parked_center).all() and (size[crack] == parked_half).all()
    assert (env.course.centers[crack, :, 2] > 0.0).all()  # the course still has the walls (h_t, goal line)
    torch.testing.assert_close(env.course.halves[crack, 0], torch.tensor([0.75, 0.5, 0.3]).expand(int(crack.sum()), 3))
    torch.testing.assert_close(pos[~crack], env.course.centers[~crack])  # other types are solid
    torch.testing.assert_close(size[~crack], env.course.halves[~crack])


def test_a_robot_in_a_penetrable_wall_gets_no_label_but_a_penetration_and_in_a_solid_one_the_reverse(env):
    crack = crack_envs(env).nonzero().flatten()
    reset_at(env, 0)
    place_in_the_wall(env, crack)
    assert not env.collision_labels[crack].any()
    depth = REWARDS["wall_penetration"].fn(env)
    assert (depth[crack] > 0.01).all()
    assert env.collision_domain[crack].any()  # the critic still sees the walls

    reset_at(env, SOLID_FULL)
    assert not env.penetrable_walls.penetrable.any()
    place_in_the_wall(env, crack)
    assert env.collision_labels[crack].any(dim=1).all()
    assert (REWARDS["wall_penetration"].fn(env) == 0.0).all()


def test_steps_make_no_host_syncs_and_log_the_solid_fraction(env):
    reset_at(env, 0)
    actions = torch.zeros(env.num_envs, env.num_actions)
    env.step(actions)
    env.check_health()
    with count_host_syncs() as syncs:
        for _ in range(3):
            env.step(actions)
    assert syncs.total == 0, dict(syncs.calls)
    assert float(env.extras["log"]["/curriculum/solid_fraction_crack"]) == 0.0
    assert "/curriculum/solid_fraction_tunnel" not in env.extras["log"]
    assert "wall_penetration" in env.reward_terms


def test_a_resume_carries_the_step_counter_and_the_stage_on(env):
    reset_at(env, 0)
    env.common_step_counter = SOLID_FULL + 7
    saved = io.BytesIO()
    torch.save({"curriculum": env.curriculum_state()}, saved)  # as the runner's checkpoint holds it
    saved.seek(0)
    state = torch.load(saved, weights_only=False)["curriculum"]
    assert state["common_step_counter"] == SOLID_FULL + 7

    env.common_step_counter = 0  # a fresh process
    env.load_curriculum_state(state)
    assert env.common_step_counter == SOLID_FULL + 7
    assert not env.penetrable_walls.penetrable.any()  # redrawn at the resumed step: past the ramp, all solid
    pos, _ = slot_boxes(env)
    torch.testing.assert_close(pos, env.course.centers)

    env.load_curriculum_state({"obstacle_course": state["obstacle_course"]})  # a checkpoint from before the counter
    assert env.common_step_counter == SOLID_FULL + 7


class NoStage:
    """Stands in for PenetrableWalls: the env as it was before the stage (nothing drawn, parked or logged)."""

    def __init__(self, *args) -> None:
        pass

    def set_step(self, step) -> None:
        pass

    def redraw(self, envs, step=None) -> None:
        pass

    def physical_boxes(self, centers, halves):
        return centers, halves

    def depth(self, body_pos, centers, halves) -> torch.Tensor:
        return torch.zeros(body_pos.shape[0])

    def solid_fraction_per_type(self) -> dict:
        return {}


def test_off_is_bit_identical_to_no_stage(monkeypatch):
    def rollout(cfg) -> list[torch.Tensor]:
        torch.manual_seed(3)
        e = task_registry.make_env("go2_traverse", cfg, verbose=False)
        out = []
        for _ in range(4):
            obs, rew, done, extras = e.step(0.3 * torch.ones(e.num_envs, e.num_actions))
            out += [obs["policy"].clone(), rew.clone(), done.clone(), e.sim.qpos.clone(), torch.rand(2)]
        assert not any(k.startswith("/curriculum/solid_fraction") for k in extras["log"])
        return out

    off = rollout(make_cfg(types=[], solid_from_step=SOLID_FROM, solid_full_step=SOLID_FULL))
    without = make_cfg()
    settings = {k: v for k, v in class_to_dict(without.obstacles).items() if k != "penetrable"}
    without.obstacles = SimpleNamespace(**settings)  # the obstacles group as it was before the stage
    env_class = task_registry.spec("go2_traverse").env_class
    owner = next(c for c in env_class.__mro__ if "_write_slot_geometry" in vars(c))
    monkeypatch.setattr(sys.modules[owner.__module__], "PenetrableWalls", NoStage)
    for a, b in zip(off, rollout(without), strict=True):
        assert torch.equal(a, b)
