"""One evaluation at the obstacles, as ``evaluate`` prints it.

Every env runs one episode at a level drawn uniformly over the train or test ranges of Table I; per obstacle type,
the success rate and mean displacement (:func:`~legged_traverse.eval.success.success_rates`).
"""

from __future__ import annotations

import hashlib

import torch

from legged_traverse.eval.loading import evaluation_cfgs, load_env_and_policy
from legged_traverse.eval.success import success_rates

RANGES = ("train", "test")


def at_ranges(which: str):
    """A ``configure`` for ``evaluation_cfgs``: the obstacles' ``which`` ("train" or "test") ranges of Table I."""
    if which not in RANGES:
        raise ValueError(f"ranges must be one of {RANGES}, got {which!r}")

    def configure(env_cfg):
        env_cfg.obstacles.use_test_ranges = which == "test"

    return configure


def ranges_cfgs(args):
    """The evaluation configs of ``args`` (task, envs, speed, episode) at the ``args.ranges`` obstacle ranges."""
    return evaluation_cfgs(args, at_ranges(args.ranges))


def evaluate_success(args) -> dict:
    """Load ``args``' policy and roll out one episode per env at ``args.ranges``.

    Returns:
        ``evaluate``'s result: ``checkpoint``, ``ranges``, ``speed``, ``num_envs``, ``seed`` and ``per_type``
        (success rate, displacement, falls).
    """
    return evaluate_success_on_env(args)[0]


def evaluate_success_on_env(args):
    """:func:`evaluate_success`, and the env it ran on (its course, e.g. for :func:`course_fingerprint`)."""
    env_cfg, train_cfg = ranges_cfgs(args)
    env, policy, path, steps = load_env_and_policy(args, env_cfg, train_cfg)
    course = course_fingerprint(env)  # the course as drawn at the start (a reset may redraw a level)
    result = {
        "checkpoint": path,
        "ranges": args.ranges,
        "speed": args.speed,
        "num_envs": env.num_envs,
        "seed": train_cfg.seed,
        "per_type": success_rates(env, policy, steps),
    }
    return result, env, course


def course_fingerprint(env) -> str:
    """A short hash of each env's obstacle type and level: equal for two envs exactly when their courses are."""
    course = env.course
    data = torch.stack([course.type_idx, course.level]).cpu().numpy().tobytes()
    return hashlib.sha1(data).hexdigest()[:12]
