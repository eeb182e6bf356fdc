"""A resume says which learning settings differ from the run's: the termination rules too, in old keys or new."""

from __future__ import annotations

import copy
import json

import pytest

import legged_traverse.tasks  # noqa: F401
from legged_traverse.registry import task_registry
from legged_traverse.scripts.train import warn_config_drift
from legged_traverse.utils.config import class_to_dict


def drift_notes(tmp_path, saved_env: dict, capsys) -> list[str]:
    env_cfg, train_cfg = task_registry.make_cfgs("go2_traverse")
    (tmp_path / "env_cfg.json").write_text(json.dumps(saved_env))
    (tmp_path / "train_cfg.json").write_text(json.dumps(class_to_dict(train_cfg)))
    warn_config_drift(str(tmp_path), env_cfg, train_cfg)
    return [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("note: resuming")]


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
