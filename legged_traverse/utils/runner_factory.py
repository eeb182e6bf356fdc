"""Builds the rsl-rl runner a train config names, in one place for train.py, play.py and the benchmark."""

from __future__ import annotations

from rsl_rl.utils import resolve_callable

from legged_traverse.utils.train_cfg import to_rsl_rl_dict


def make_runner(env, train_cfg, log_dir: str | None, device: str):
    runner_class = resolve_callable(train_cfg.runner.class_name)
    return runner_class(env, to_rsl_rl_dict(train_cfg), log_dir=log_dir, device=device)
