"""A policy is played with the joint law it was trained with (its run's env_cfg.json), unless the command line says."""

from __future__ import annotations

import json
import os

import legged_traverse.tasks  # noqa: F401  (registers the tasks)
from legged_traverse.registry import task_registry
from legged_traverse.utils.trained_physics import apply_trained_control

SHIPPED = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "resources", "policies")


def test_shipped_policies_keep_the_clamped_law():
    for name, task in (("go2_flat", "go2_flat"), ("go2_traverse_teacher", "go2_traverse")):
        cfg, _ = task_registry.make_cfgs(task)
        assert cfg.control.clamp_targets_to_joint_range is False  # the task's default: legged_gym's law
        ckpt = next(f for f in os.listdir(os.path.join(SHIPPED, name)) if f.endswith(".pt"))
        lines = apply_trained_control(cfg, os.path.join(SHIPPED, name, ckpt))
        assert cfg.control.clamp_targets_to_joint_range is True
        assert len(lines) == 1 and "trained with" in lines[0]


def test_runs_before_the_option_get_the_clamp_and_the_cli_wins(tmp_path):
    with open(tmp_path / "env_cfg.json", "w") as f:
        json.dump({"control": {"stiffness": 20.0}}, f)
    cfg, _ = task_registry.make_cfgs("go2_flat")
    apply_trained_control(cfg, str(tmp_path / "model_1.pt"))
    assert cfg.control.clamp_targets_to_joint_range is True
    cfg, _ = task_registry.make_cfgs("go2_flat")
    assert (
        apply_trained_control(cfg, str(tmp_path / "model_1.pt"), ["env.control.clamp_targets_to_joint_range=False"])
        == []
    )
    assert cfg.control.clamp_targets_to_joint_range is False


def test_a_run_of_the_new_law_and_a_folder_without_configs_change_nothing(tmp_path):
    with open(tmp_path / "env_cfg.json", "w") as f:
        json.dump({"control": {"clamp_targets_to_joint_range": False}}, f)
    cfg, _ = task_registry.make_cfgs("go2_flat")
    assert apply_trained_control(cfg, str(tmp_path / "model_1.pt")) == []
    assert apply_trained_control(cfg, str(tmp_path / "nowhere" / "model_1.pt")) == []
    assert cfg.control.clamp_targets_to_joint_range is False
