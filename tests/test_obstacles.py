"""Obstacle types (Table I ranges, geometry), the course curriculum, and start-up errors for bad obstacle configs."""

from __future__ import annotations

import types

import pytest
import torch

import legged_traverse.tasks  # noqa: F401
from legged_traverse.registry import task_registry
from legged_traverse.terrain.course import ObstacleCourse, make_obstacles
from legged_traverse.terrain.obstacles import OBSTACLE_TYPES, Barrier, Crack, Highland, Tunnel, level_values


def course_cfg(**kw):
    base = dict(
        proportions={"highland": 1.0, "barrier": 1.0, "tunnel": 1.0, "crack": 1.0},
        overrides={},
        num_levels=10,
        max_init_level=0,
        use_test_ranges=False,
        start_x=1.0,
        curriculum=True,
        travel_fraction_up=0.5,
    )
    base.update(kw)
    return types.SimpleNamespace(**base)


def test_table_one_ranges():
    assert (Highland.train_range, Highland.test_range) == ([0.05, 0.55], [0.25, 0.55])
    assert (Barrier.train_range, Barrier.test_range) == ([0.31, 0.00], [0.16, 0.00])
    assert (Tunnel.train_range, Tunnel.test_range) == ([0.40, 0.25], [0.38, 0.25])
    assert (Crack.train_range, Crack.test_range) == ([0.38, 0.28], [0.32, 0.28])
    v = level_values(Tunnel.train_range, 4)
    torch.testing.assert_close(v, torch.tensor([0.40, 0.35, 0.30, 0.25]))


def _one(obstacle, value, side=1.0, start_x=1.0):
    c, h = obstacle.boxes(torch.tensor([value]), torch.tensor([side]), start_x)
    return c[0], h[0]


def test_geometry_measures_what_the_docs_say():
    c, h = _one(Highland(), 0.3)
    assert float(c[0, 2] + h[0, 2]) == pytest.approx(0.3)  # platform top at the step height
    assert float(c[0, 0] - h[0, 0]) == pytest.approx(1.0)  # front edge at start_x
    c, h = _one(Tunnel(), 0.27)
    assert float(c[0, 2] - h[0, 2]) == pytest.approx(0.27)  # ceiling underside at the clearance
    c, h = _one(Crack(), 0.30)
    inner = sorted([float(c[0, 1] - h[0, 1]), float(c[1, 1] + h[1, 1])])
    assert inner == pytest.approx([-0.15, 0.15])  # free width between the walls
    for side in (1.0, -1.0):
        c, h = _one(Barrier(), 0.10, side=side)
        face = float(c[0, 1] - side * h[0, 1])
        assert face == pytest.approx(side * 0.10)  # inner face at the gap from the centre line, on that side


def test_course_assigns_types_by_proportion_and_parks_unused_slots():
    course = ObstacleCourse(course_cfg(proportions={"highland": 3.0, "crack": 1.0}), 8, "cpu")
    assert course.num_slots == 2
    assert course.type_idx.tolist() == [0] * 6 + [1] * 2
    highland_envs = course.type_idx == 0
    assert (course.centers[highland_envs, 1, 2] < -5).all()  # the second slot is parked below the floor
    assert (course.level == 0).all()
    torch.testing.assert_close(course.difficulty(), torch.tensor([0.05] * 6 + [0.38] * 2))


def test_test_ranges_are_used_for_evaluation():
    course = ObstacleCourse(course_cfg(proportions={"tunnel": 1.0}, use_test_ranges=True), 2, "cpu")
    assert float(course.difficulty()[0]) == pytest.approx(0.38)


def test_velocity_travel_curriculum():
    course = ObstacleCourse(course_cfg(proportions={"tunnel": 1.0}, max_init_level=0), 4, "cpu")
    course.level[:] = torch.tensor([2, 2, 0, 5])
    ids = torch.arange(4)
    travelled = torch.tensor([3.0, 1.0, 1.0, 0.0])
    commanded = torch.tensor([4.0, 4.0, 4.0, 0.0])  # env 3 was told to stand: unchanged
    course.update_levels(ids, travelled, commanded)
    assert course.level.tolist() == [3, 1, 0, 5]
    course.level[0] = 9
    course.update_levels(ids[:1], torch.tensor([4.0]), torch.tensor([4.0]))
    assert 0 <= int(course.level[0]) < 10  # past the hardest level: a random level


@pytest.mark.parametrize(
    "kw, error, match",
    [
        (dict(proportions={"lava": 1.0}), KeyError, "unknown obstacle type"),
        (dict(proportions={"tunnel": 0.0, "crack": 0.0}), ValueError, "sum to a positive"),
        (dict(proportions={"tunnel": -1.0, "crack": 2.0}), ValueError, "non-negative"),
        (dict(overrides={"tunnel": {"train_range": [0.25, 0.40]}}), ValueError, "reversed"),
        (dict(overrides={"highland": {"train_range": [0.55, 0.05]}}), ValueError, "reversed"),
        (dict(overrides={"crack": {"test_range": [-0.1, -0.2]}}), ValueError, "negative"),
        (dict(overrides={"crack": {"colour": "red"}}), KeyError, "no setting"),
    ],
)
def test_bad_obstacle_configs_fail_at_start_up(kw, error, match):
    with pytest.raises(error, match=match):
        make_obstacles(course_cfg(**kw))


def test_bad_configs_fail_when_the_task_starts():
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    cfg.env.num_envs = 1
    cfg.collision_domain.resolution = 0.07
    with pytest.raises(ValueError, match="does not divide"):
        task_registry.make_env("go2_traverse", cfg, verbose=False)
    cfg.collision_domain.resolution = 0.05
    cfg.obstacles.proportions = {"lava": 1.0}
    with pytest.raises(KeyError, match="lava"):
        task_registry.make_env("go2_traverse", cfg, verbose=False)
    cfg.obstacles.proportions = {"tunnel": 1.0}
    cfg.terminations.lane.half_width = 0.0
    with pytest.raises(ValueError, match="terminations.lane.half_width must be positive"):
        task_registry.make_env("go2_traverse", cfg, verbose=False)
    cfg.terminations.lane.half_width = 0.75
    cfg.terminations.stall.timeout_s = -1.0
    with pytest.raises(ValueError, match="terminations.stall.timeout_s must be >= 0"):
        task_registry.make_env("go2_traverse", cfg, verbose=False)
    cfg.terminations.stall.timeout_s, cfg.terminations.stall.progress = 2.0, 0.0
    with pytest.raises(ValueError, match="terminations.stall.progress positive"):
        task_registry.make_env("go2_traverse", cfg, verbose=False)


ROBOT_HALF_WIDTH = 0.2  # [m] the Go2 from its centre line to the outside of a foot, with some margin


@pytest.mark.parametrize("cls", [Highland, Tunnel, Crack])
def test_the_lane_does_not_reach_around_obstacles_that_span_it(cls):
    """Highland, tunnel and crack reach farther sideways than a robot whose base stays in the lane: at every end of
    their train and test ranges, going around them means leaving the lane."""
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    lane = float(cfg.terminations.lane.half_width)
    obstacle = cls(None)
    for value in obstacle.train_range + obstacle.test_range:
        centers, halves = obstacle.boxes(torch.tensor([float(value)]), torch.ones(1), 1.0)
        reach = float((centers[0, :, 1].abs() + halves[0, :, 1]).max())
        assert reach >= lane + ROBOT_HALF_WIDTH, (cls.name, value, reach)


def test_the_lane_leaves_room_to_sidestep_a_barrier():
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    lane = float(cfg.terminations.lane.half_width)
    barrier = Barrier(None)
    for value in barrier.train_range + barrier.test_range:  # the wall's inner face is `value` from the centre line
        assert ROBOT_HALF_WIDTH - float(value) < lane - 0.3  # the needed sidestep, with 0.3 m to spare


def test_going_around_the_obstacle_ends_the_episode_and_costs_a_fall():
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    cfg.env.num_envs = 2
    env = task_registry.make_env("go2_traverse", cfg, verbose=False)
    lane = float(cfg.terminations.lane.half_width)
    env.sim.qpos[0, 1] = env.start_pos[0, 1] + lane + 0.1  # env 0 is beyond the lane; env 1 just inside it
    env.sim.qpos[1, 1] = env.start_pos[1, 1] - lane + 0.1
    _, rew, dones, extras = env.step(torch.zeros(2, env.num_actions))
    assert dones.tolist() == [True, False]
    assert not bool(extras["time_outs"][0])
    assert float(extras["log"]["left_lane"]) == 1.0 and float(extras["log"]["fell_by_tilt"]) == 0.0
    assert float(extras["log"]["rew_termination"]) * env.max_episode_length_s == pytest.approx(-10.0)
    assert abs(float(env.base_pos[0, 1] - env.start_pos[0, 1])) < 0.05  # env 0 starts again in its lane


def test_past_the_goal_line_the_lane_no_longer_holds():
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    cfg.env.num_envs = 2
    env = task_registry.make_env("go2_traverse", cfg, verbose=False)
    lane = float(cfg.terminations.lane.half_width)
    env.sim.qpos[:, 0] = env.course.goal_x + 1.0  # both past the line, on the floor (a highland's line is on top)
    env.sim.qpos[:, 1] = env.start_pos[:, 1] + lane + 0.5
    env.course.centers[:] = 50.0  # no obstacle under them
    env._write_slot_geometry(torch.arange(2))
    _, _, dones, _ = env.step(torch.zeros(2, env.num_actions))
    assert dones.tolist() == [False, False]


def test_the_goal_bonus_is_paid_once_per_episode_on_crossing_the_line():
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    cfg.env.num_envs = 2
    cfg.rewards.goal_reached.weight = 500.0  # +10 per crossing
    env = task_registry.make_env("go2_traverse", cfg, verbose=False)
    env.course.centers[:] = 50.0  # open ground: nothing to stumble on
    env._write_slot_geometry(torch.arange(2))
    zero = torch.zeros(2, env.num_actions)
    env.step(zero)
    assert env.goal_crossed.tolist() == [False, False]
    env.sim.qpos[0, 0] = env.course.goal_x[0] + 0.05  # env 0 put just past its line
    env.step(zero)
    assert env.goal_crossed.tolist() == [True, False]
    assert float(env.episode_sums["goal_reached"][0]) == pytest.approx(10.0)
    for _ in range(3):  # staying past the line pays no more
        env.step(zero)
    assert not bool(env.goal_crossed[0]) and bool(env.passed_goal[0])
    assert float(env.episode_sums["goal_reached"][0]) == pytest.approx(10.0)
    env.reset_idx(torch.tensor([0]))
    assert not bool(env.passed_goal[0])


def stall_env(timeout_s: float):
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    cfg.env.num_envs = 2
    cfg.commands.ranges.lin_vel_x = [0.8, 0.8]  # always commanded to walk
    cfg.terminations.stall.timeout_s = timeout_s
    cfg.init_state.base_vel_reset = 0.0  # a random start velocity could carry the robot 0.1 m: no progress by chance
    cfg.init_state.dof_pos_reset_scale = [1.0, 1.0]
    cfg.events.push = None
    return task_registry.make_env("go2_traverse", cfg, verbose=False)


def test_standing_still_before_the_obstacle_ends_the_episode_when_the_stall_rule_is_on():
    env = stall_env(1.0)
    steps = int(round(1.0 / env.policy_dt))
    ended_at = None
    for t in range(steps + 5):
        env.commands[1, :2] = 0.0  # env 1 is told to stand: standing is no stall
        _, _, dones, extras = env.step(torch.zeros(2, env.num_actions))
        if bool(dones[0]):
            ended_at = t + 1
            assert not bool(extras["time_outs"][0]) and float(extras["log"]["stalled"]) == 1.0
            assert float(extras["log"]["rew_termination"]) * env.max_episode_length_s == pytest.approx(-10.0)
            break
        assert not bool(dones[1])
    assert ended_at is not None and abs(ended_at - steps) <= 2  # after about 1 s commanded to walk


def test_progress_along_x_restarts_the_stall_clock():
    env = stall_env(1.0)
    for _ in range(10):
        env.step(torch.zeros(2, env.num_actions))
    assert (env.stall_time > 0.15).all()
    env.sim.qpos[0, 0] = env.stall_anchor_x[0] + 0.15  # env 0 got 15 cm further; env 1 5 cm, less than the progress
    env.sim.qpos[1, 0] = env.stall_anchor_x[1] + 0.05
    x0 = float(env.sim.qpos[0, 0])
    env._read_physics_state()
    env._update_state()
    assert float(env.stall_time[0]) == pytest.approx(env.policy_dt)  # restarted, this step counted
    assert float(env.stall_anchor_x[0]) == pytest.approx(x0)
    assert float(env.stall_time[1]) > 0.15


def test_with_the_stall_rule_off_standing_still_is_no_failure():
    env = stall_env(0.0)
    for _ in range(int(round(2.0 / env.policy_dt))):
        _, _, dones, _ = env.step(torch.zeros(2, env.num_actions))
        assert not dones.any()


def test_builtin_types_are_registered():
    assert {"highland", "barrier", "tunnel", "crack"} <= set(OBSTACLE_TYPES)


def test_a_fall_is_judged_against_the_whole_episode():
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    cfg.env.num_envs = 3
    cfg.obstacles.max_init_level = 0
    env = task_registry.make_env("go2_traverse", cfg, verbose=False)
    ids = torch.arange(3)
    env.course.level[:] = 4
    steps = int(env.max_episode_length)
    # env 0 fell after 1 s having walked 0.9 of its 1 m: judged against 20 s x 1 m/s, it goes down.
    # env 1 timed out having walked 15 of 20 m: up.  env 2 never stepped (start-up reset): unchanged.
    env.episode_length_buf[:] = torch.tensor([steps // 20, steps, 0])
    env.time_out_buf[:] = torch.tensor([False, True, False])
    env.commands[:, :2] = torch.tensor([1.0, 0.0])
    env.commanded_distance[:] = torch.tensor([1.0, 20.0, 0.0])
    env.start_pos[:, 0] = env.sim.qpos[:, 0] - torch.tensor([0.9, 15.0, 0.0])
    env.reset_idx(ids)
    assert env.course.level.tolist() == [3, 5, 4]


def test_a_resumed_run_keeps_its_curriculum(tmp_path):
    from legged_traverse.runner_factory import make_runner

    def env_and_runner(n):
        cfg, train_cfg = task_registry.make_cfgs("go2_traverse")
        cfg.env.num_envs = n
        cfg.obstacles.max_init_level = 0
        env = task_registry.make_env("go2_traverse", cfg, verbose=False)
        return env, make_runner(env, train_cfg, log_dir=None, device="cpu")

    env, runner = env_and_runner(8)
    crack = env.course.names.index("crack")
    env.course.level[:] = torch.where(env.course.type_idx == crack, 7, 2)
    path = str(tmp_path / "model_0.pt")
    runner.save(path)

    env2, runner2 = env_and_runner(12)  # another env count: levels are drawn per type from the saved ones
    assert int(env2.course.level.max()) == 0
    runner2.resume(path)
    is_crack = env2.course.type_idx == crack
    assert is_crack.any() and (~is_crack).any()
    assert (env2.course.level[is_crack] == 7).all() and (env2.course.level[~is_crack] == 2).all()
    # and the obstacles in the worlds were rebuilt at those levels
    top = env2.sim.model_view("geom_size")[:, env2.slot_geoms].clone()
    env2.course.rebuild(torch.arange(12))
    torch.testing.assert_close(top, env2.course.halves)

    _, runner3 = env_and_runner(4)
    runner3.load(path)  # a plain load (play, evaluate) leaves the levels alone
    assert int(runner3.env.course.level.max()) == 0


def test_a_resumed_curriculum_matches_types_by_name():
    saved = ObstacleCourse(course_cfg(), 8, "cpu")
    levels = {"highland": 1, "barrier": 2, "tunnel": 3, "crack": 4}
    saved.level[:] = torch.tensor([levels[saved.names[int(k)]] for k in saved.type_idx])
    other_mix = ObstacleCourse(course_cfg(proportions={"crack": 1.0, "highland": 1.0}), 6, "cpu")
    other_mix.load_state_dict(saved.state_dict())
    for env, k in enumerate(other_mix.type_idx.tolist()):
        assert int(other_mix.level[env]) == levels[other_mix.names[k]]


def test_fall_rate_per_type_counts_finished_episodes_only():
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    cfg.env.num_envs = 4
    cfg.obstacles.proportions = {"tunnel": 1.0, "crack": 1.0}
    env = task_registry.make_env("go2_traverse", cfg, verbose=False)
    assert env.course.type_idx.tolist() == [0, 0, 1, 1]
    env.running_log.book(1)  # what the start-up reset logged (nothing: no env had taken a step)
    env.episode_length_buf[:] = torch.tensor([5, 5, 5, 0])  # env 3: a start-up reset, not an episode
    env.time_out_buf = torch.tensor([False, True, True, False])  # envs 0 and 3 ended early (fell)
    env._end_episodes(env.episode_length_buf > 0)
    log = env._book_log()
    assert float(log["/curriculum/fall_rate_tunnel"]) == pytest.approx(0.5)  # one of two tunnel episodes fell
    assert float(log["/curriculum/fall_rate_crack"]) == pytest.approx(0.0)  # the crack episode that finished did not
    env._end_episodes(torch.zeros(4, dtype=torch.bool))
    log = env._book_log()  # nothing finished: the last rates are held
    assert float(log["/curriculum/fall_rate_tunnel"]) == pytest.approx(0.5)
    assert float(log["/curriculum/fall_rate_crack"]) == pytest.approx(0.0)


def test_a_fall_costs_ten_in_go2_traverse():
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    cfg.env.num_envs = 2
    env = task_registry.make_env("go2_traverse", cfg, verbose=False)
    env.sim.qpos[0, 3:7] = torch.tensor([0.0, 1.0, 0.0, 0.0])  # env 0 upside down: a fall this step
    _, rew, dones, extras = env.step(torch.zeros(2, env.num_actions))
    assert dones.tolist() == [True, False]
    # the finished episode's termination term, per second of the 20 s episode: -500 x 0.02 s dt = -10 per fall
    assert float(extras["log"]["rew_termination"]) * env.max_episode_length_s == pytest.approx(-10.0)
