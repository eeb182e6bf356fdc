"""Builds the rsl-rl runner a train config names, in one place for train.py, play.py and the benchmark."""

from __future__ import annotations

from rsl_rl.utils import resolve_callable

from legged_traverse.utils.train_cfg import to_rsl_rl_dict


def make_runner(env, train_cfg, log_dir: str | None, device: str):
    runner_class = resolve_callable(train_cfg.runner.class_name)
    runner = runner_class(env, to_rsl_rl_dict(train_cfg), log_dir=log_dir, device=device)
    runner.time_limit_s = getattr(train_cfg.runner, "time_limit_s", None)
    return runner
