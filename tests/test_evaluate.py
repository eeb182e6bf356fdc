"""The success criterion of the evaluation: standing robots pass nothing; a robot put past the goal line passes; bad
input is one error line."""

from __future__ import annotations

import pytest
import torch

import legged_traverse.tasks  # noqa: F401
from legged_traverse.eval.success import success_rates
from legged_traverse.registry import task_registry
from legged_traverse.scripts import evaluate


def make_env(n: int = 8):
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    cfg.env.num_envs = n
    cfg.observations.add_noise = False
    cfg.events.push = None
    cfg.obstacles.curriculum = False
    return task_registry.make_env("go2_traverse", cfg, verbose=False)


def test_standing_robots_pass_nothing():
    env = make_env()
    out = success_rates(env, lambda obs: torch.zeros(env.num_envs, env.num_actions), steps=10)
    assert sum(v["envs"] for v in out.values()) == env.num_envs
    assert all(v["success_rate"] == 0.0 and v["mean_displacement"] < 0.05 for v in out.values())
    assert all(v["fall_rate"] == 0.0 for v in out.values())  # standing is no fall


def test_a_robot_dropped_on_its_back_counts_as_a_fall():
    env = make_env()
    tunnel = env.course.names.index("tunnel")
    first = int((env.course.type_idx == tunnel).nonzero()[0])

    def flip_then_stand(obs):
        if int(env.episode_length_buf[first]) == 0 and not flipped:
            env.sim.qpos[first, 3:7] = torch.tensor([0.0, 1.0, 0.0, 0.0])  # rolled by pi: tilted past 60 degrees
            flipped.append(True)
        return torch.zeros(env.num_envs, env.num_actions)

    flipped = []
    out = success_rates(env, flip_then_stand, steps=5)
    assert out["tunnel"]["fall_rate"] == round(1.0 / out["tunnel"]["envs"], 4)
    assert sum(v["fall_rate"] for k, v in out.items() if k != "tunnel") == 0.0


def test_a_robot_beyond_the_goal_line_passes():
    env = make_env()
    highland = env.course.names.index("highland")
    first = int((env.course.type_idx == highland).nonzero()[0])
    goal = env.course.obstacles[highland].goal_x(float(env.cfg.obstacles.start_x))
    height = float(env.course.centers[first, 0, 2] + env.course.halves[first, 0, 2])

    def teleport_then_stand(obs):
        if int(env.episode_length_buf[first]) == 0:  # first step: put robot `first` on the platform, past the line
            env.sim.qpos[first, 0] = goal + 0.2
            env.sim.qpos[first, 2] = height + 0.34
        return torch.zeros(env.num_envs, env.num_actions)

    out = success_rates(env, teleport_then_stand, steps=15)
    n_highland = out["highland"]["envs"]
    assert out["highland"]["success_rate"] == round(1.0 / n_highland, 4)
    assert out["tunnel"]["success_rate"] == 0.0
    rows = out["highland"]["by_level"]  # the one success sits at the height of the step it was put on
    assert sum(r["envs"] for r in rows) == n_highland
    hit = [r for r in rows if r["success_rate"] > 0.0]
    assert len(hit) == 1 and abs(hit[0]["value"] - height) < 1e-3
    assert hit[0]["success_rate"] == round(1.0 / hit[0]["envs"], 4)


def test_travel_ratio_counts_only_episodes_commanded_to_move():
    env = make_env(2)
    env.start_pos[:, 0] = env.sim.qpos[:, 0] - torch.tensor([0.05, 0.5])  # a drift, and half a metre made good
    env.commanded_distance[:] = torch.tensor([0.0, 1.0])
    env.running_log.book(1)  # what the start-up reset logged
    env._end_episodes(torch.ones(2, dtype=torch.bool))
    assert abs(float(env._book_log()["travel_ratio"]) - 0.5) < 1e-5

    env.commanded_distance[:] = 0.0  # nobody was told to move: no new ratio (not drift / 0), the last one is kept
    env._end_episodes(torch.ones(2, dtype=torch.bool))
    assert abs(float(env._book_log()["travel_ratio"]) - 0.5) < 1e-5


def test_a_robot_that_went_around_the_obstacle_does_not_pass():
    env = make_env()
    highland = env.course.names.index("highland")
    first = int((env.course.type_idx == highland).nonzero()[0])
    goal = env.course.obstacles[highland].goal_x(float(env.cfg.obstacles.start_x))

    def beside_then_stand(obs):
        if int(env.episode_length_buf[first]) == 0:  # first step: on the floor beside the platform, short of the line
            env.sim.qpos[first, 0] = goal - 0.2
            env.sim.qpos[first, 1] = 2.0
        return torch.zeros(env.num_envs, env.num_actions)

    out = success_rates(env, beside_then_stand, steps=5)
    one = round(1.0 / out["highland"]["envs"], 4)
    assert out["highland"]["success_rate"] == 0.0
    assert out["highland"]["left_lane"] == one and out["highland"]["fall_rate"] == one


@pytest.mark.parametrize(
    "args, text",
    [
        (["--episode_s", "0"], "--episode_s = 0 is outside its range: (0, 3600] s"),
        (["--episode_s", "-2"], "--episode_s = -2 is outside its range"),
        (["--episode_s", "inf"], "--episode_s = inf is outside its range"),  # was an OverflowError traceback
        (["--episode_s", "0.01"], "shorter than two policy steps"),
        (["--num_envs", "0"], "--num_envs = 0 is outside its range: whole numbers in [1, inf)"),
        (["--speed", "-0.5"], "--speed = -0.5 is outside its range: (0, 5] m/s"),
        (["--speed", "nan"], "--speed = nan is outside its range"),  # every env "fell by contact" before
        (["--speeds", "0.2"], "--speeds needs --speed_sweep"),
        (["--speed_sweep", "--episode_s", "0"], "--episode_s = 0 is outside its range"),
        (["--speed_sweep", "--speeds", "0.2,fast"], "comma-separated numbers"),
        (["--speed_sweep", "--speeds", "0.2,-0.4"], "--speeds = [0.2, -0.4] is outside its range"),
        (["--speed_sweep", "--speeds", "nan,0.5"], "--speeds = [nan, 0.5] is outside its range"),  # printed NaN
        (["--speed_sweep", "--num_envs", "2", "--speeds", "0.2,0.4,0.6"], "fewer than the 3 speeds"),
        (["--speed_sweep", "--episode_s", "2", "--settle_s", "2"], "--settle_s must be in"),
    ],
)
def test_bad_input_is_one_line(capsys, args, text):
    with pytest.raises(SystemExit) as e:  # a run that got past the check would fail on the missing run instead
        evaluate.main([*args, "--device", "cpu", "--load_run", "nope"])
    assert e.value.code == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "\n" not in err and text in err, err
