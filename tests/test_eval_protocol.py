"""The evaluation library from Python, as a notebook calls it: an ``EvalProtocol`` and no argparse.Namespace, giving
what the ``evaluate`` CLI gives for the same settings (issue 30, item 6). CPU Warp, the shipped teacher, 4 robots."""

from __future__ import annotations

import dataclasses
import json

import pytest

from legged_traverse.eval import EvalProtocol, evaluate_success
from legged_traverse.eval.policies import resolve_policy
from legged_traverse.registry import task_registry
from legged_traverse.scripts import evaluate

TEACHER = "go2_traverse_teacher"
SMALL = {"num_envs": 4, "episode_s": 0.5, "seed": 3, "device": "cpu", "ranges": "test"}


@pytest.fixture(scope="module")
def from_python():
    protocol = EvalProtocol.for_policy(TEACHER, **SMALL)
    return protocol, evaluate_success(protocol)


def test_a_notebook_evaluates_the_shipped_teacher_with_the_dataclass_alone(from_python):
    protocol, result = from_python
    assert protocol.task == "go2_traverse" and protocol.load_run == resolve_policy(TEACHER).run_dir
    assert result["checkpoint"].endswith("model_6176.pt")
    assert (result["ranges"], result["num_envs"], result["seed"], result["speed"]) == ("test", 4, 3, 0.8)
    types = list(task_registry.make_cfgs("go2_traverse")[0].obstacles.proportions)
    assert list(result["per_type"]) == types  # the task's configured obstacle types
    assert sum(v["envs"] for v in result["per_type"].values()) == 4
    for stats in result["per_type"].values():
        assert 0.0 <= stats["success_rate"] <= 1.0 and 0.0 <= stats["fall_rate"] <= 1.0


def test_the_cli_builds_the_same_protocol_and_gets_the_same_result(from_python, capsys):
    protocol, result = from_python
    argv = ["--load_run", protocol.load_run, "--task", "go2_traverse", "--num_envs", "4", "--episode_s", "0.5"]
    printed = evaluate.main([*argv, "--seed", "3", "--device", "cpu", "--ranges", "test"])
    assert json.loads(capsys.readouterr().out.strip().splitlines()[-1]) == printed
    assert {k: printed[k] for k in result} == result  # the CLI adds its provenance, nothing else differs
    args = evaluate.build_parser().parse_args([*argv, "--seed", "3", "--device", "cpu", "--ranges", "test"])
    assert EvalProtocol.from_args(args) == protocol


def test_bad_protocols_are_one_line_errors():
    with pytest.raises(ValueError, match="ranges must be one of"):
        EvalProtocol(task="go2_traverse", ranges="hard")
    with pytest.raises(ValueError, match="names no task"):
        evaluate_success(EvalProtocol(num_envs=2, device="cpu"))
    with pytest.raises(ValueError, match="--speed = 9 is outside its range"):
        evaluate_success(dataclasses.replace(EvalProtocol.for_policy(TEACHER), speed=9.0, device="cpu"))
    with pytest.raises(KeyError, match="unknown task"):
        evaluate_success(EvalProtocol(task="no_such_task", device="cpu"))
