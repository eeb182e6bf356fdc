"""The benchmark script prints one line of JSON with the speed figures (no timing is asserted)."""

from __future__ import annotations

import json

from legged_traverse.scripts import benchmark


def test_benchmark_prints_one_json_line(capsys):
    benchmark.main(["--task", "go2_flat", "--num_envs", "2", "--device", "cpu", "--steps", "2", "--iterations", "1"])
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1
    figures = json.loads(out[0])
    assert figures["task"] == "go2_flat" and figures["num_envs"] == 2 and figures["card"] == "cpu"
    assert figures["physics_steps_per_s"] > 0 and figures["env_steps_per_s_ppo"] > 0
    assert figures["nonfinite_resets"] == 0
