"""One evaluation at the obstacles, as ``evaluate`` prints it, under an :class:`EvalProtocol`.

Every env runs one episode at a level drawn uniformly over the protocol's train or test ranges of Table I; per
obstacle type, the success rate and mean displacement (:func:`~legged_traverse.eval.success.success_rates`).
"""

from __future__ import annotations

import hashlib

import torch

from legged_traverse.eval.loading import evaluation_cfgs, load_env_and_policy
from legged_traverse.eval.protocol import RANGES, EvalProtocol
from legged_traverse.eval.success import success_rates


def at_ranges(which: str):
    """A ``configure`` for ``evaluation_cfgs``: the obstacles' ``which`` ("train" or "test") ranges of Table I."""
    if which not in RANGES:
        raise ValueError(f"ranges must be one of {RANGES}, got {which!r}")

    def configure(env_cfg):
        env_cfg.obstacles.use_test_ranges = which == "test"

    return configure


def ranges_cfgs(protocol: EvalProtocol):
    """The evaluation configs of ``protocol`` (task, envs, speed, episode) at its obstacle ranges."""
    return evaluation_cfgs(protocol, at_ranges(protocol.ranges))


def evaluate_success(protocol: EvalProtocol) -> dict:
    """Load the protocol's policy and roll out one episode per env at its obstacle ranges.

    Returns:
        ``evaluate``'s result: ``checkpoint``, ``ranges``, ``speed``, ``num_envs``, ``seed`` and ``per_type``
        (success rate, displacement, falls).
    """
    return evaluate_success_on_env(protocol)[0]


def evaluate_success_on_env(protocol: EvalProtocol):
    """:func:`evaluate_success`, and the env it ran on (its course, e.g. for :func:`course_fingerprint`)."""
    env_cfg, train_cfg = ranges_cfgs(protocol)
    env, policy, path, steps = load_env_and_policy(protocol, env_cfg, train_cfg)
    course = course_fingerprint(env)  # the course as drawn at the start (a reset may redraw a level)
    result = {
        "checkpoint": path,
        "ranges": protocol.ranges,
        "speed": protocol.speed,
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
