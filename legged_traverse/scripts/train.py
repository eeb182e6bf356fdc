"""Train a task: ``python train.py --task=go2_flat [--num_envs N --max_iterations K --device cuda:0 ...]``."""

from __future__ import annotations

import os

import legged_traverse
import legged_traverse.envs  # noqa: F401  (registers the built-in tasks)
from legged_traverse.registry import task_registry
from legged_traverse.utils.cli import apply_overrides, base_parser, default_device, one_line_errors, seed_everything
from legged_traverse.utils.config import class_to_dict
from legged_traverse.utils.io import save_yaml_or_json
from legged_traverse.utils.runner_factory import make_runner
from legged_traverse.utils.runs import new_run_dir, resolve_checkpoint
from rsl_ext.runners.on_policy_runner import load_checkpoint_file


def train(args) -> str:
    """Train and return the run directory."""
    env_cfg, train_cfg = task_registry.make_cfgs(args.task)
    apply_overrides(env_cfg, train_cfg, args)
    device = default_device(args.device)
    seed_everything(train_cfg.seed)
    logs_root = args.logs_root or legged_traverse.LOGS_DIR
    r = train_cfg.runner

    resume_path = None
    if r.resume:  # resolve and read before creating anything, so a missing or corrupt checkpoint fails fast
        resume_path = resolve_checkpoint(logs_root, r.experiment_name, r.load_run, r.checkpoint)
        load_checkpoint_file(resume_path)

    env = task_registry.make_env(args.task, env_cfg, device=device)
    log_dir = new_run_dir(logs_root, r.experiment_name, r.run_name)
    save_yaml_or_json({"task": args.task, **class_to_dict(env_cfg)}, os.path.join(log_dir, "env_cfg.json"))
    save_yaml_or_json(class_to_dict(train_cfg), os.path.join(log_dir, "train_cfg.json"))

    runner = make_runner(env, train_cfg, log_dir, device)
    if resume_path:
        print(f"resuming from {resume_path}")
        runner.load(resume_path)
    print(f"training {args.task} on {device} with {env.num_envs} envs -> {log_dir}")
    runner.learn(num_learning_iterations=int(r.max_iterations), init_at_random_ep_len=True)
    return log_dir


@one_line_errors
def main(argv: list[str] | None = None) -> None:
    args = base_parser("Train a legged_traverse task with rsl-rl-lib.").parse_args(argv)
    train(args)


if __name__ == "__main__":
    main()
