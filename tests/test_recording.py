"""The rerun recording of a rollout is a valid .rrd with the robot, command and contact entities."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
import torch

import legged_traverse.tasks  # noqa: F401
from legged_traverse.registry import task_registry

rr = pytest.importorskip("rerun")


def test_rollout_recording_is_valid(tmp_path):
    from legged_traverse.recording.rerun_recorder import RerunRecorder

    cfg, _ = task_registry.make_cfgs("go2_flat")
    cfg.env.num_envs = 3
    env = task_registry.make_env("go2_flat", cfg, verbose=False)
    rec = RerunRecorder(str(tmp_path / "roll.rrd"), env, num_envs=2)
    for t in range(3):
        env.step(torch.zeros(3, env.num_actions))
        rec.log_step(env, t)
    path = rec.close()
    assert os.path.getsize(path) > 0
    cli = os.path.join(os.path.dirname(sys.executable), "rerun")
    if not os.path.exists(cli):
        pytest.skip("rerun command-line tool not installed next to python")
    assert subprocess.run([cli, "rrd", "verify", path], capture_output=True, timeout=120).returncode == 0
    printed = subprocess.run([cli, "rrd", "print", path], capture_output=True, text=True, timeout=120).stdout
    for entity in ("world/env0/links", "world/env1/trunk", "world/env0/command", "world/env0/contacts"):
        assert entity in printed
    assert "world/env2" not in printed  # only the requested envs
