"""The benchmark and profile scripts print their figures (no timing is asserted)."""

from __future__ import annotations

import json

import pytest

from legged_traverse.scripts import benchmark, profile_step


def test_benchmark_prints_one_json_line_per_env_count(capsys):
    argv = ["--task", "go2_flat", "--num_envs", "2,3", "--device", "cpu", "--steps", "2", "--iterations", "1"]
    benchmark.main(argv)
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 2
    for line, n in zip(out, (2, 3), strict=True):
        figures = json.loads(line)
        assert figures["task"] == "go2_flat" and figures["num_envs"] == n and figures["card"] == "cpu"
        for key in ("physics_steps_per_s", "env_steps_per_s_physics", "bare_physics_steps_per_s"):
            assert figures[key] > 0, key
        assert figures["env_steps_per_s_step"] > 0 and figures["env_steps_per_s_ppo"] > 0
        assert figures["nonfinite_resets"] == 0


def test_benchmark_rejects_a_bad_env_count_list():
    with pytest.raises(SystemExit):
        benchmark.main(["--num_envs", "4096,lots"])


BAD_COUNTS = [
    (["--steps", "0"], "--steps = 0 is outside its range: whole numbers in [1, inf)"),
    (["--steps", "-3"], "--steps = -3 is outside its range: whole numbers in [1, inf)"),
    (["--iterations", "0"], "--iterations = 0 is outside its range: whole numbers in [1, inf)"),
    (["--iterations", "-1"], "--iterations = -1 is outside its range: whole numbers in [1, inf)"),
    (["--num_envs", "0"], "--num_envs = 0 is outside its range: whole numbers in [1, inf)"),
]


@pytest.mark.parametrize("script", [benchmark, profile_step], ids=["benchmark", "profile_step"])
@pytest.mark.parametrize(("argv", "line"), BAD_COUNTS, ids=[" ".join(c[0]) for c in BAD_COUNTS])
def test_a_count_below_one_is_a_one_line_error(script, argv, line, capsys):
    if script is benchmark and argv[0] == "--num_envs":
        argv = ["--num_envs", "8,0"]  # benchmark's counts are a list: each is held to the range
    with pytest.raises(SystemExit) as e:
        script.main(["--device", "cpu", *argv])
    assert e.value.code == 1
    err = capsys.readouterr().err
    assert err == f"error: {line}\n", err  # one line, before any env is built


def test_profile_times_every_part_of_a_step_and_an_iteration(capsys):
    argv = ["--task", "go2_traverse", "--num_envs", "4", "--device", "cpu", "--steps", "3", "--iterations", "2"]
    profile_step.main(argv)
    result = json.loads(capsys.readouterr().out)
    assert result["host_syncs_per_step"] == 0, result["host_sync_calls"]
    step = result["env_step"]
    for name in ("env.step", "physics", "observations", "collision domain", "collision labels", "rewards", "resets"):
        assert step[name]["calls"] > 0, name
    assert {"terminations", "course rebuild", "curriculum", "history"} <= set(step)
    assert step["env.step"]["ms"] >= step["physics"]["ms"] and step["env.step"]["calls"] == 1.0
    iteration = result["ppo_iteration"]
    for name in ("rollout inference", "update", "aux estimator pass", "env.step"):
        assert iteration[name]["ms"] > 0, name
    assert result["update_ops"] > 0
    assert "| physics |" in profile_step.markdown(result)


def test_profile_takes_settings_the_fused_estimator_pass_costs_the_update_more_ops(capsys):
    from legged_traverse.tasks.traverse.go2_traverse_config import Go2TraverseCfgPPO

    argv = ["--task", "go2_traverse", "--num_envs", "4", "--device", "cpu", "--steps", "1", "--iterations", "1"]
    fused = {**Go2TraverseCfgPPO.algorithm.aux_cfg, "fused": True}
    results = []
    for extra in ([], ["--set", f"train.algorithm.aux_cfg={fused!r}"]):
        profile_step.main(argv + extra)
        results.append(json.loads(capsys.readouterr().out))
    separate, folded = results
    assert "aux estimator pass" in separate["ppo_iteration"] and "aux estimator pass" not in folded["ppo_iteration"]
    # folded, the estimators' loss is back-propagated at each of PPO's 20 mini-batches, not in 4 of its own
    assert folded["update_ops"] > separate["update_ops"]
