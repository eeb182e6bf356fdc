"""Run a trained policy: ``python play.py --task=go2_flat [--load_run RUN --checkpoint IT --rerun]``.

Loads the latest run by default, exports the policy as TorchScript and ONNX to ``logs/<experiment>/exported/``,
rolls it out (noise and pushes off) and prints a JSON summary (velocity tracking error, episode reward). With
``--rerun`` a ``.rrd`` recording of a few envs is written next to the exports.
"""

from __future__ import annotations

import json
import os

import torch

import legged_traverse
import legged_traverse.envs  # noqa: F401
from legged_traverse.registry import task_registry
from legged_traverse.utils.cli import apply_overrides, base_parser, default_device, one_line_errors, seed_everything
from legged_traverse.utils.deploy import onnx_module, policy_metadata
from legged_traverse.utils.io import save_yaml_or_json
from legged_traverse.utils.runner_factory import make_runner
from legged_traverse.utils.runs import resolve_checkpoint


def configure_for_play(env_cfg) -> None:
    """Evaluation settings: no sensor noise, no pushes, nominal physics."""
    env_cfg.noise.add_noise = False
    env_cfg.domain_rand.push_robots = False


def policy_steps(env, policy, steps: int):
    """Step ``env`` under ``policy`` ``steps`` times, yielding ``(t, rewards, dones, extras)`` after each step; a
    recurrent policy's memory resets with its env. Iterate it under ``torch.inference_mode()``."""
    obs = env.get_observations()
    recurrent = getattr(policy, "is_recurrent", False)
    if recurrent:
        policy.reset()
    for t in range(steps):
        obs, rew, dones, extras = env.step(policy(obs))
        if recurrent:
            policy.reset(dones)  # the hidden state resets with the env
        yield t, rew, dones, extras


@torch.inference_mode()
def rollout(env, policy, steps: int, recorder=None) -> dict:
    """Roll ``policy`` out for ``steps`` env steps and summarise velocity tracking.

    Returns:
        ``lin_vel_error``: mean |v_xy − v_cmd,xy| [m/s] over all envs and steps (commanded v in the task's range),
        ``mean_reward_per_step``, ``terminations`` (non-time-out resets), ``nonfinite_resets``.
    """
    err_sum, rew_sum, terms = 0.0, 0.0, 0
    for t, rew, dones, extras in policy_steps(env, policy, steps):
        err_sum += float(extras["log"]["/metrics/lin_vel_error"])
        rew_sum += float(rew.mean())
        terms += int((dones & ~extras["time_outs"]).sum())
        if recorder is not None:
            recorder.log_step(env, t)
    return {
        "lin_vel_error": err_sum / steps,
        "mean_reward_per_step": rew_sum / steps,
        "terminations": terms,
        "nonfinite_resets": int(env.nonfinite_total),
    }


def play(args) -> dict:
    env_cfg, train_cfg = task_registry.make_cfgs(args.task)
    if args.num_envs is None:
        args.num_envs = 16
    apply_overrides(env_cfg, train_cfg, args)
    configure_for_play(env_cfg)
    device = default_device(args.device)
    seed_everything(train_cfg.seed)
    logs_root = args.logs_root or legged_traverse.LOGS_DIR
    r = train_cfg.runner
    path = resolve_checkpoint(
        logs_root,
        r.experiment_name,
        r.load_run if r.load_run is not None else -1,
        r.checkpoint if r.checkpoint is not None else -1,
    )

    env = task_registry.make_env(args.task, env_cfg, device=device, verbose=False)
    runner = make_runner(env, train_cfg, log_dir=None, device=device)
    runner.load(path, map_location=device)
    print(f"loaded {path}")
    policy = runner.get_inference_policy(device=device)

    export_dir = os.path.join(logs_root, r.experiment_name, "exported")
    runner.export_policy_to_jit(export_dir, "policy.pt")
    runner.export_policy_to_onnx(export_dir, "policy.onnx")
    inputs = list(getattr(onnx_module(policy), "input_names", ["obs"]))
    save_yaml_or_json(policy_metadata(env, inputs), os.path.join(export_dir, "policy.json"))
    print(f"exported TorchScript and ONNX policies (+ policy.json) to {export_dir}")

    recorder = None
    if args.rerun:
        from legged_traverse.recording.rerun_recorder import RerunRecorder

        recorder = RerunRecorder(os.path.join(export_dir, "play.rrd"), env, num_envs=min(4, env.num_envs))
    summary = {"checkpoint": path, **rollout(env, policy, args.steps, recorder)}
    if recorder is not None:
        summary["recording"] = recorder.close()
    print(json.dumps(summary))
    return summary


@one_line_errors
def main(argv: list[str] | None = None) -> None:
    p = base_parser("Play and export a trained legged_traverse policy.")
    p.add_argument("--steps", type=int, default=250, help="env steps to roll out")
    p.add_argument("--rerun", action="store_true", help="write a rerun .rrd recording of a few envs")
    play(p.parse_args(argv))


if __name__ == "__main__":
    main()
