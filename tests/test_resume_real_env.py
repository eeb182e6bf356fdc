"""A resume of the real env equals continuous training (issue 28).

go2_traverse on the CPU, 4 envs, seed 7: 6 iterations in one run against 3, ``--resume``, 3 more, through ``train.py``'s
own path (``learn(init_at_random_ep_len=True)`` included), with 4 steps per iteration, small networks and one torch
thread (the test's whole cost is then the 48 env steps of each case). Episodes of 0.2 s make envs reset, change level
and draw new domain randomisation inside the run; with reward normalisation the penetrable-wall stage is on too, its
ramp inside the run. Every tensor of the two final checkpoints (weights, optimizers, observation and reward normalisers,
curriculum, random generators) and of the env states beside them (physics, episode lengths, commands, history, draws,
the obstacle course) must be bit-identical: max |Δ| = 0. The file names count updates, so the resumed run's checkpoint
is ``model_6.pt``, as the continuous run's, and no iteration number repeats.
"""

from __future__ import annotations

import argparse
import os

import pytest
import torch

from legged_traverse.scripts.train import train
from legged_traverse.utils.cli import base_parser
from legged_traverse.utils.runs import checkpoints

STEPS_PER_ITERATION = 4  # rsl-rl's rollout length; 24 in the task, fewer keep the test short
SETTINGS = [
    f"train.runner.num_steps_per_env={STEPS_PER_ITERATION}",
    "train.runner.save_interval=100",  # only the last iteration's checkpoint
    "env.env.episode_length_s=0.2",  # 10 policy steps: resets, new levels and new draws inside the 24 steps
    # the teacher's networks, small: the updates take most of a CPU iteration otherwise
    "train.actor.hidden_dims=[32]",
    "train.actor.domain_encoder_dims=[32]",
    "train.actor.privileged_encoder_dims=[16]",
    "train.actor.velocity_dims=[16]",
    "train.critic.hidden_dims=[32]",
    "train.algorithm.num_learning_epochs=2",
]
PENETRABLE = [  # the penetrable-wall stage, solid with a probability ramped over policy steps 0..24
    "env.obstacles.penetrable.types=['crack', 'tunnel']",
    "env.obstacles.penetrable.solid_full_step=24",
    "env.rewards.wall_penetration.weight=-5.0",
]
SKIPPED = {"time_s"}  # wall-clock totals, the one thing that may differ


def args_for(logs: str, iterations: int, extra: list[str], resume: bool) -> argparse.Namespace:
    argv = ["--task", "go2_traverse", "--num_envs", "4", "--seed", "7", "--device", "cpu", "--logs_root", logs]
    argv += ["--max_iterations", str(iterations), "--run_name", "ci"]
    for s in SETTINGS + extra:
        argv += ["--set", s]
    if resume:
        argv += ["--resume"]
    return base_parser("test").parse_args(argv)


def tensors(tree, prefix: str = "") -> dict[str, torch.Tensor]:
    """Every tensor (and number) of a nested checkpoint, by its path."""
    out: dict[str, torch.Tensor] = {}
    if isinstance(tree, dict):
        for k, v in tree.items():
            if k not in SKIPPED:
                out.update(tensors(v, f"{prefix}.{k}"))
    elif isinstance(tree, (list, tuple)):
        for i, v in enumerate(tree):
            out.update(tensors(v, f"{prefix}[{i}]"))
    elif isinstance(tree, torch.Tensor):
        out[prefix] = tree
    elif isinstance(tree, (bool, int, float)):
        out[prefix] = torch.tensor(tree)
    elif hasattr(tree, "__array__"):  # numpy's generator state
        out[prefix] = torch.as_tensor(tree.__array__())
    return out


def max_abs_diff(a: dict, b: dict) -> tuple[float, str]:
    ta, tb = tensors(a), tensors(b)
    assert ta.keys() == tb.keys(), sorted(set(ta) ^ set(tb))[:5]
    worst, where = 0.0, ""
    for k in ta:
        x, y = ta[k], tb[k]
        assert x.shape == y.shape and x.dtype == y.dtype, k
        if x.dtype == torch.bool:
            x, y = x.int(), y.int()
        d = float((x.double() - y.double()).abs().max()) if x.numel() else 0.0
        if d > worst or (d != d):
            worst, where = d, k
    return worst, where


def load(run_dir: str, name: str) -> dict:
    return torch.load(os.path.join(run_dir, name), weights_only=False, map_location="cpu")


@pytest.fixture(autouse=True)
def one_torch_thread():
    """The updates of tiny batches run ~20x faster on one thread than on two that share a busy CI machine's cores."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@pytest.mark.parametrize("reward_normalization", [False, True], ids=["plain", "reward_norm"])
def test_resume_of_the_real_env_equals_continuous(tmp_path, reward_normalization, capsys):
    extra = [f"train.algorithm.reward_normalization={reward_normalization}"]
    if reward_normalization:
        extra += PENETRABLE
    continuous, _ = train(args_for(str(tmp_path / "a"), 6, extra, resume=False))
    first, _ = train(args_for(str(tmp_path / "b"), 3, extra, resume=False))
    capsys.readouterr()
    resumed, runner = train(args_for(str(tmp_path / "b"), 3, extra, resume=True))
    out = capsys.readouterr().out
    assert "env state resumed from" in out and "starting afresh" not in out, out[-2000:]

    assert checkpoints(continuous) == [6] and checkpoints(first) == [3] and checkpoints(resumed) == [6]
    want, got = load(continuous, "model_6.pt"), load(resumed, "model_6.pt")
    assert want["iter"] == got["iter"] == 6 and got["aux_update_count"] == 6
    assert runner.logger.tot_timesteps == 6 * STEPS_PER_ITERATION * 4
    worst, where = max_abs_diff(want, got)
    assert worst == 0.0, f"checkpoints differ: max |delta| {worst:g} at {where}"
    worst, where = max_abs_diff(load(continuous, "env_state_model_6.pt"), load(resumed, "env_state_model_6.pt"))
    assert worst == 0.0, f"env states differ: max |delta| {worst:g} at {where}"
    print(f"resume vs continuous, reward_normalization={reward_normalization}: max |delta| = {worst:g}")
    assert os.listdir(first).count("env_state_model_3.pt") == 1  # kept beside the newest checkpoint only
