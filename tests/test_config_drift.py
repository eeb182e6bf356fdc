"""A resume says which learning settings differ from the run's (the termination rules too, in old keys or new), and
``--recipe run`` takes them from the run."""

from __future__ import annotations

import copy
import json

import pytest

import legged_traverse.tasks  # noqa: F401
from legged_traverse.registry import task_registry
from legged_traverse.scripts.train import build_parser, warn_config_drift
from legged_traverse.utils.config import class_to_dict
from legged_traverse.utils.trained_physics import apply_trained_recipe


def drift_notes(tmp_path, saved_env: dict, capsys) -> list[str]:
    """The notes of a resume on today's defaults from a run that recorded ``saved_env`` and today's train config."""
    env_cfg, train_cfg = task_registry.make_cfgs("go2_traverse")
    write_run(tmp_path, saved_env, json.loads(json.dumps(class_to_dict(train_cfg), default=str)))
    return drift_notes_of(tmp_path, env_cfg, train_cfg, capsys)


@pytest.fixture
def today() -> dict:
    env_cfg, _ = task_registry.make_cfgs("go2_traverse")
    return json.loads(json.dumps(class_to_dict(env_cfg), default=str))


def test_the_same_config_gives_no_note(tmp_path, today, capsys):
    assert drift_notes(tmp_path, today, capsys) == []


def test_a_stall_rule_the_run_had_is_named(tmp_path, today, capsys):
    saved = copy.deepcopy(today)
    saved["terminations"]["stall"]["timeout_s"] = 3.0
    notes = drift_notes(tmp_path, saved, capsys)
    assert len(notes) == 1 and notes[0].endswith("terminations.stall.timeout_s: 3.0 -> 0.0"), notes


def test_a_stall_rule_in_the_keys_of_its_day_is_named_at_its_place_of_today(tmp_path, today, capsys):
    # the shipped teacher 6176's run: the stall rule was obstacles.stall_timeout_s / stall_progress
    saved = copy.deepcopy(today)
    del saved["terminations"]["stall"]
    saved["obstacles"].update(stall_timeout_s=3.0, stall_progress=0.1)
    notes = drift_notes(tmp_path, saved, capsys)
    assert len(notes) == 1 and notes[0].endswith("terminations.stall.timeout_s: 3.0 -> 0.0"), notes


def write_run(tmp_path, env: dict, train: dict) -> str:
    (tmp_path / "env_cfg.json").write_text(json.dumps(env))
    (tmp_path / "train_cfg.json").write_text(json.dumps(train))
    return str(tmp_path / "model_10.pt")  # the recipe is read beside it; the file itself is not needed


def test_recipe_run_takes_the_runs_rewards_rules_course_and_ppo_and_set_still_wins(tmp_path, today, capsys):
    _, train_cfg = task_registry.make_cfgs("go2_traverse")
    saved_train = json.loads(json.dumps(class_to_dict(train_cfg), default=str))
    saved_train["algorithm"]["entropy_coef"] = 0.003
    saved = copy.deepcopy(today)
    del saved["terminations"]["stall"]
    saved["obstacles"].update(stall_timeout_s=3.0, stall_progress=0.1)  # 6176's keys of its day
    saved["obstacles"]["proportions"] = {"highland": 2.0, "barrier": 1.0, "tunnel": 1.0, "crack": 1.0}
    saved["rewards"]["goal_reached"]["weight"] = 500.0
    saved["rewards"]["feet_air_time"]["weight"] = 2.5
    saved["rewards"]["overspeed"] = None  # a term the run had off
    del saved["rewards"]["feet_stumble"]  # a term of later days: the run was trained without it
    checkpoint = write_run(tmp_path, saved, saved_train)

    env_cfg, train_cfg = task_registry.make_cfgs("go2_traverse")
    lines = apply_trained_recipe(env_cfg, train_cfg, checkpoint, ["env.rewards.feet_air_time.weight=1.5"])
    assert env_cfg.terminations.stall.timeout_s == 3.0 and env_cfg.terminations.stall.progress == 0.1
    assert env_cfg.obstacles.proportions == {"highland": 2.0, "barrier": 1.0, "tunnel": 1.0, "crack": 1.0}
    assert env_cfg.rewards.goal_reached.weight == 500.0
    assert env_cfg.rewards.feet_air_time.weight == 1.0  # named by --set: apply_trained_recipe leaves it to --set
    assert env_cfg.rewards.overspeed is None
    assert env_cfg.rewards.feet_stumble.weight == 0.0
    assert "rewards.feet_stumble.weight = 0.0: the run was trained without this term" in lines
    assert train_cfg.algorithm.entropy_coef == 0.003
    assert any(
        ln.startswith("terminations.stall.timeout_s = 3.0: the setting this policy was trained with") for ln in lines
    )
    assert env_cfg.env.num_envs == task_registry.make_cfgs("go2_traverse")[0].env.num_envs  # not a learning setting

    capsys.readouterr()
    env_cfg.rewards.feet_air_time.weight = 1.5  # as --set writes it
    notes = drift_notes_of(tmp_path, env_cfg, train_cfg, capsys)
    assert notes == [
        "note: resuming with a setting that differs from the run's env_cfg.json: "
        "rewards.feet_air_time.weight: 2.5 -> 1.5"
    ], notes


def drift_notes_of(tmp_path, env_cfg, train_cfg, capsys) -> list[str]:
    warn_config_drift(str(tmp_path), env_cfg, train_cfg)
    return [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("note: resuming")]


def test_recipe_is_task_unless_asked():
    p = build_parser()
    assert p.parse_args(["--task", "go2_traverse"]).recipe == "task"
    assert p.parse_args(["--task", "go2_traverse", "--resume", "--recipe", "run"]).recipe == "run"


def test_the_penalised_links_are_part_of_the_recipe_and_the_model_path_is_not(tmp_path, today, capsys):
    _, train_cfg = task_registry.make_cfgs("go2_traverse")
    saved = copy.deepcopy(today)
    saved["asset"]["penalize_contacts_on"] = ["base", "thigh", "calf"]  # a collision A/B's arm
    saved["asset"]["file"] = "/another/machine/resources/robots/go2/go2.xml"
    checkpoint = write_run(tmp_path, saved, json.loads(json.dumps(class_to_dict(train_cfg), default=str)))

    env_cfg, train_cfg = task_registry.make_cfgs("go2_traverse")
    notes = drift_notes_of(tmp_path, env_cfg, train_cfg, capsys)
    assert notes == [
        "note: resuming with a setting that differs from the run's env_cfg.json: "
        "asset.penalize_contacts_on: ['base', 'thigh', 'calf'] -> ['thigh', 'calf']"
    ], notes
    model = env_cfg.asset.file
    apply_trained_recipe(env_cfg, train_cfg, checkpoint)
    assert list(env_cfg.asset.penalize_contacts_on) == ["base", "thigh", "calf"] and env_cfg.asset.file == model
    assert drift_notes_of(tmp_path, env_cfg, train_cfg, capsys) == []
