"""The obstacle trace: one obstacle at one value in every env, rows of the first episode, first contacts in order."""

from __future__ import annotations

import pytest
import torch

import legged_traverse.tasks  # noqa: F401
from legged_traverse.registry import task_registry
from legged_traverse.scripts import trace_obstacle
from legged_traverse.scripts.trace_obstacle import one_obstacle, placement, trace


def make_env(name: str, value: float, n: int = 4):
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    cfg.env.num_envs = n
    cfg.observations.add_noise = False
    cfg.events.push = None
    cfg.obstacles.curriculum = False
    one_obstacle(name, value)(cfg)
    return task_registry.make_env("go2_traverse", cfg, verbose=False)


def test_every_env_gets_the_one_obstacle_at_its_value():
    env = make_env("highland", 0.22)
    assert env.course.names == ["highland"]
    assert torch.allclose(env.course.difficulty(), torch.full((env.num_envs,), 0.22))
    top = env.course.centers[:, 0, 2] + env.course.halves[:, 0, 2]
    assert torch.allclose(top, torch.full((env.num_envs,), 0.22), atol=1e-5)


def test_a_robot_put_into_the_riser_touches_it_and_one_put_past_the_goal_passes():
    env = make_env("highland", 0.22)
    start = float(env.cfg.obstacles.start_x)
    goal = env.course.obstacles[0].goal_x(start)

    def place_then_stand(obs):
        if int(env.episode_length_buf[0]) == 0:
            env.sim.qpos[0, 0] = start - 0.05  # base straddling the riser: its front is inside the step
            env.sim.qpos[1, 0] = goal + 0.2  # on the platform, past the goal line
            env.sim.qpos[1, 2] = 0.22 + 0.34
        return torch.zeros(env.num_envs, env.num_actions)

    out = trace(env, place_then_stand, steps=10, every=5)
    assert placement(env) == {"front_edge_x": start, "far_edge_x": start + 3.0, "goal_x": round(goal, 3)}
    assert all(r["from_front_edge"] == pytest.approx(r["base_x"] - start, abs=2e-3) for r in out["rows"])
    assert [r["t"] for r in out["rows"]] == [round(5 * env.policy_dt, 2), round(10 * env.policy_dt, 2)]
    assert all(0.0 <= r["roll_deg"] < 30.0 for r in out["rows"])  # the bases stay near level here
    assert out["first_contacts"][0], "the robot pushed into the riser touched nothing"
    assert len(set(out["first_contacts"][0])) == len(out["first_contacts"][0])  # each link once, in order
    assert out["first_contacts"][2] == [] and out["first_contacts"][3] == []  # standing in front of it
    assert out["summary"]["passed"] == 0.25
    assert out["summary"]["fell"] == out["summary"]["left_lane"] == 0.0  # nobody fell or walked away


def test_bad_input_is_one_line(capsys):
    with pytest.raises(SystemExit):
        trace_obstacle.main(["--obstacle", "no_such_type", "--value", "0.1", "--device", "cpu", "--load_run", "x"])
    assert "unknown obstacle type" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        trace_obstacle.main(["--obstacle", "highland", "--value", "-0.1", "--device", "cpu", "--load_run", "x"])
    assert "--value = -0.1 is outside its range: [0.025, 1.1] (obstacle 'highland'" in capsys.readouterr().err
    with pytest.raises(SystemExit):  # a 5 m crack: far outside its 0.28-0.38 m, run without a word before
        trace_obstacle.main(["--obstacle", "crack", "--value", "5", "--device", "cpu", "--load_run", "x"])
    err = capsys.readouterr().err
    assert err.startswith("error: --value = 5 is outside its range: [0.14, 0.76] (obstacle 'crack'"), err
