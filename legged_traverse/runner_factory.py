"""Builds the rsl-rl runner a train config names, in one place for train.py, play.py and the benchmark."""

from __future__ import annotations

import contextlib
import io

from rsl_rl.utils import resolve_callable

from legged_traverse.utils.declared_ranges import check_train_cfg
from legged_traverse.utils.train_cfg import to_rsl_rl_dict


def runner_class(train_cfg) -> type:
    """The runner class the config names (its ``checkpoint_key`` says which checkpoints it reads)."""
    return resolve_callable(train_cfg.runner.class_name)


def rerun_recorder(path: str, env, num_envs: int):
    """A rerun recording of ``num_envs`` envs (ImportError without rerun-sdk): what runners record rollouts with."""
    from legged_traverse.recording.rerun_recorder import RerunRecorder

    return RerunRecorder(path, env, num_envs=num_envs)


def make_runner(env, train_cfg, log_dir: str | None, device: str, verbose: bool = False):
    """Build the runner ``train_cfg`` names on ``env``, with the config's wall-clock limit.

    Runners that record rollouts (``recorder_factory``) get :func:`rerun_recorder`.

    Args:
        env: The env to train or play on.
        train_cfg: A nested train-config instance.
        log_dir: Where the runner logs and saves (``None``: nowhere, as on ranks other than 0 or when evaluating).
        device: Torch device of the runner.
        verbose: Let through what rsl-rl prints while it builds the algorithm (the resolved observation sets and
            every network, 60-130 lines); off, that text is dropped (the scripts' ``--verbose``).

    Raises:
        ValueError: a setting outside its declared range (one line).
    """
    check_train_cfg(train_cfg)  # every setting in its range (the CLI checked it already; a caller may not have)
    quiet = contextlib.nullcontext() if verbose else contextlib.redirect_stdout(io.StringIO())
    with quiet:
        runner = runner_class(train_cfg)(env, to_rsl_rl_dict(train_cfg), log_dir=log_dir, device=device)
    if hasattr(runner, "recorder_factory"):
        runner.recorder_factory = rerun_recorder
    runner.time_limit_s = getattr(train_cfg.runner, "time_limit_s", None)
    return runner
