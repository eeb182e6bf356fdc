"""Command-line arguments shared by train.py and play.py (legged_gym's names), and the one-line error guard."""

from __future__ import annotations

import argparse
import ast
import functools
import os
import random
import sys

import numpy as np
import torch

from legged_traverse.utils.config import set_dotted
from legged_traverse.utils.declared_ranges import check_options, check_train_cfg

# Error classes of other packages that are the user's to fix, as "module:Class". They are looked up in sys.modules
# when an error is caught, so this module imports neither package (an error of a module never imported cannot have
# been raised); tests/test_cli.py checks that every name still resolves.
USER_ERROR_CLASSES = (
    "rsl_ext.runners.on_policy_runner:CheckpointError",
    "legged_traverse.sim.warp_sim:SimOverflowError",
)
BUILTIN_USER_ERRORS = (KeyError, ValueError, FileNotFoundError)


def user_error_types() -> tuple[type[BaseException], ...]:
    """Errors that are the user's to fix: printed as one line, exit status 1, no traceback."""
    found = []
    for name in USER_ERROR_CLASSES:
        module, _, cls = name.partition(":")
        if module in sys.modules:
            found.append(getattr(sys.modules[module], cls))
    return BUILTIN_USER_ERRORS + tuple(found)


def base_parser(description: str) -> argparse.ArgumentParser:
    """Return a parser with the arguments train.py and play.py share (legged_gym's names, plus ``--set``)."""
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--task", default="go2_flat", help="registered task name")
    p.add_argument("--num_envs", type=int, default=None, help="number of parallel envs (default: the task's)")
    p.add_argument("--headless", action="store_true", help="accepted for legged_gym compatibility (no viewer)")
    p.add_argument("--resume", action="store_true", help="resume training from a checkpoint")
    p.add_argument("--load_run", default=None, help="run folder name or path (default: the latest run)")
    p.add_argument("--checkpoint", type=int, default=None, help="checkpoint iteration (default: the latest)")
    p.add_argument("--experiment_name", default=None)
    p.add_argument("--run_name", default=None)
    p.add_argument("--max_iterations", type=int, default=None)
    p.add_argument(
        "--time_limit",
        type=float,
        default=None,
        help="train: seconds of wall clock; the iteration that ends past it is saved and training stops",
    )
    p.add_argument("--seed", type=int, default=None)
    p.add_argument("--device", default=None, help="cuda:0 or cpu (default: cuda:0 when available)")
    p.add_argument("--logs_root", default=None, help="where logs/ lives (default: the repository's logs/)")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one config setting, repeatable: env.<path> or train.<path>, e.g. "
        "env.rewards.scales.feet_air_time=1.0 or train.algorithm.entropy_coef=0.005 (a Python literal, else a "
        "string). Saved in the run's env_cfg.json / train_cfg.json; give it again with --resume",
    )
    return p


def parse_setting(text: str) -> tuple[str, str, object]:
    """``env.rewards.x.weight=1.0`` -> ("env", "rewards.x.weight", 1.0). The value is a Python literal or a string."""
    key, sep, raw = text.partition("=")
    target, dot, path = key.strip().partition(".")
    if not sep or target not in ("env", "train") or not dot or not path:
        raise ValueError(f"--set {text!r}: expected env.<path>=<value> or train.<path>=<value>")
    try:
        value = ast.literal_eval(raw.strip())
    except (ValueError, SyntaxError):
        value = raw.strip()
    return target, path, value


def default_device(requested: str | None) -> str:
    """Return ``requested``, or ``cuda:0`` when torch sees a CUDA device and ``cpu`` otherwise.

    Raises:
        ValueError: A CUDA device is requested but torch sees none.
    """
    if requested:
        if requested.startswith("cuda") and not torch.cuda.is_available():
            raise ValueError(f"--device {requested}: torch sees no CUDA device on this machine; use --device cpu")
        return requested
    return "cuda:0" if torch.cuda.is_available() else "cpu"


def apply_overrides(env_cfg, train_cfg, args) -> None:
    """Apply the CLI's values to fresh config instances (never to the registered classes).

    The numeric options and the train config are then held to their declared ranges
    (:mod:`legged_traverse.utils.declared_ranges`); the env config is, when the env binds it.
    """
    if args.num_envs is not None:
        if args.num_envs < 1:
            raise ValueError(f"--num_envs must be at least 1, got {args.num_envs}")
        env_cfg.env.num_envs = args.num_envs
    r = train_cfg.runner
    if args.seed is not None:
        train_cfg.seed = args.seed
    if args.max_iterations is not None:
        if args.max_iterations < 1:  # 0 would save an untrained model under a trained model's name
            raise ValueError(f"--max_iterations must be at least 1, got {args.max_iterations}")
        r.max_iterations = args.max_iterations
    if getattr(args, "time_limit", None) is not None:
        if args.time_limit <= 0:
            raise ValueError(f"--time_limit must be positive seconds, got {args.time_limit}")
        r.time_limit_s = args.time_limit
    if args.experiment_name:
        r.experiment_name = args.experiment_name
    if args.run_name:
        r.run_name = args.run_name
    if args.resume:
        r.resume = True
    if args.load_run is not None:
        r.load_run = args.load_run
    if args.checkpoint is not None:
        r.checkpoint = args.checkpoint
    for text in getattr(args, "set", None) or []:
        target, path, value = parse_setting(text)
        note = set_dotted(env_cfg if target == "env" else train_cfg, path, value, prefix=f"{target}.")
        if note:
            print(f"note: {note}", file=sys.stderr)  # an old key, set at its place of today
    check_options(args)
    check_train_cfg(train_cfg)


def seed_everything(seed: int) -> None:
    """Seed Python's, NumPy's and torch's random generators with ``seed``."""
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


def one_line_errors(main):
    """Run ``main``; a user error becomes ``error: <message>`` on stderr and exit status 1.

    Set ``LEGGED_TRAVERSE_TRACEBACK=1`` to see the full traceback instead.
    """

    @functools.wraps(main)
    def wrapper(*a, **kw):
        if os.environ.get("LEGGED_TRAVERSE_TRACEBACK"):
            return main(*a, **kw)
        try:
            return main(*a, **kw)
        except user_error_types() as e:  # evaluated when an error is caught
            msg = str(e.args[0]) if isinstance(e, KeyError) and e.args else str(e)
            print(f"error: {msg}", file=sys.stderr)
            sys.exit(1)

    return wrapper
