"""Any term can be switched off with ``None`` (a reward also with weight 0): training, evaluation and the export still
run, and what the term fed is gone (its column of termination_results, its observation columns, its reward)."""

from __future__ import annotations

import contextlib
import io
import json
import os

import pytest
import torch

import legged_traverse.tasks  # noqa: F401
from legged_traverse.paths import POLICIES_DIR
from legged_traverse.registry import task_registry
from legged_traverse.scripts import evaluate, play, train
from legged_traverse.utils.runs import list_runs

TEACHER = os.path.join(POLICIES_DIR, "go2_traverse_teacher")
QUICK = ["--device", "cpu", "--num_envs", "8", "--seed", "3"]
OFF = [  # one term of each kind off: a reward, two terminations and an event
    *("--set", "env.rewards.goal_velocity=None"),
    *("--set", "env.terminations.stall=None"),
    *("--set", "env.terminations.tilt=None"),
    *("--set", "env.events.push=None"),
]


def quietly(fn, *args):
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        return fn(*args)


def test_the_env_keeps_no_result_of_a_term_that_is_off():
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    cfg.env.num_envs = 4
    cfg.terminations.stall = None
    cfg.rewards.goal_velocity = None
    cfg.observations.terms.motor_strength = None
    env = task_registry.make_env("go2_traverse", cfg, verbose=False)
    env.step(torch.zeros(4, env.num_actions))
    assert list(env.termination_results) == ["time_out", "base_contact", "tilt", "lane"]
    assert env.termination_fired.shape == (4, 4)
    assert env.termination_results["lane"].data_ptr() == env.termination_fired[:, 3].data_ptr()  # a view
    assert "goal_velocity" not in env.reward_terms and "rew_goal_velocity" not in env._book_log()
    assert env.get_observations()["privileged"].shape == (4, 5)  # friction, mass, CoM: no motor strengths
    assert set(env.dr) == {"friction", "added_mass", "com_displacement", "motor_strength"}  # the draws stay


def test_evaluate_runs_with_the_stall_lane_and_contact_rules_off():
    args = [*QUICK, "--task", "go2_traverse", "--load_run", TEACHER, "--episode_s", "0.5"]
    off = ["--set", "env.terminations.stall=None", "--set", "env.terminations.lane=None"]
    result = quietly(evaluate.main, [*args, *off, "--set", "env.terminations.base_contact=None"])
    per_type = result["per_type"]
    assert set(per_type) == {"highland", "barrier", "tunnel", "crack"}
    assert all(r["left_lane"] == 0.0 and r["fell_by_contact"] == 0.0 for r in per_type.values())


@pytest.fixture(scope="module")
def run_with_terms_off(tmp_path_factory):
    logs = tmp_path_factory.mktemp("logs")
    args = [*QUICK, "--task", "go2_traverse", "--logs_root", str(logs), *OFF]
    quietly(train.main, [*args, "--max_iterations", "1", "--num_envs", "4"])
    (run,) = list_runs(str(logs / "go2_traverse"))
    return logs, logs / "go2_traverse" / run


def test_training_runs_with_terms_off_and_records_them_off(run_with_terms_off):
    _, run = run_with_terms_off
    env_cfg = json.loads((run / "env_cfg.json").read_text())
    assert env_cfg["rewards"]["goal_velocity"] is None and env_cfg["events"]["push"] is None
    assert env_cfg["terminations"]["stall"] is None and env_cfg["terminations"]["tilt"] is None
    assert (run / "model_1.pt").is_file()


def test_evaluation_and_export_run_on_that_training(run_with_terms_off):
    logs, run = run_with_terms_off
    args = [*QUICK, "--task", "go2_traverse", "--logs_root", str(logs), "--load_run", str(run), *OFF]
    result = quietly(evaluate.main, [*args, "--episode_s", "0.5"])
    assert sum(r["envs"] for r in result["per_type"].values()) == 8
    quietly(play.main, [*args, "--steps", "2", "--num_envs", "2"])
    meta = json.loads((logs / "go2_traverse" / "exported" / "policy.json").read_text())
    assert meta["episode"]["fall"]["tilt"] is None and meta["episode"]["fall_tilt"] == "off"
    assert meta["evaluation"]["physics"]["push"] == "off"


def test_an_observation_term_off_trains_a_smaller_input(tmp_path):
    args = ["--device", "cpu", "--task", "go2_flat", "--logs_root", str(tmp_path), "--num_envs", "4"]
    off = ["--set", "env.observations.terms.motor_strength=None", "--set", "env.rewards.collision.weight=0.0"]
    quietly(train.main, [*args, *off, "--max_iterations", "1"])
    (run,) = list_runs(str(tmp_path / "go2_flat"))
    ckpt = torch.load(tmp_path / "go2_flat" / run / "model_1.pt", weights_only=False, map_location="cpu")
    first = next(v for k, v in ckpt["critic_state_dict"].items() if k.endswith("weight") and v.dim() == 2)
    assert first.shape[1] == 45 + 5 + 3  # policy, privileged without the 12 motor strengths, base velocity
