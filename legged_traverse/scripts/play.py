"""Run a trained policy: ``python play.py --task=go2_flat [--load_run RUN --checkpoint IT --rerun]``.

Loads the latest run by default, exports the policy to ``logs/<experiment>/exported/`` (``policy.pt``, TorchScript;
``policy.onnx`` and its weights ``policy.onnx.data``, which must stay beside it; ``policy.json``), rolls it out (noise
and pushes off) and prints a JSON summary (velocity tracking error, episode reward). With ``--rerun`` a recording of
4 envs is written next to the exports, ``play.rrd`` (the summary's ``recording``; open it with ``rerun``).
Quiet by default: ``--verbose`` also prints the networks rsl-rl builds.
"""

from __future__ import annotations

import json
import os

import legged_traverse.tasks  # noqa: F401
from legged_traverse.eval.export import onnx_module, policy_metadata
from legged_traverse.eval.loading import configure_for_play, load_env_and_runner, logs_root
from legged_traverse.eval.protocol import EvalProtocol
from legged_traverse.eval.rollout import rollout
from legged_traverse.registry import task_registry
from legged_traverse.utils.cli import apply_overrides, one_line_errors, policy_parser
from legged_traverse.utils.io import save_yaml_or_json
from legged_traverse.utils.known_warnings import quiet_export

PLAY_NUM_ENVS = 16


def play(args) -> dict:
    """Load a checkpoint, export it (TorchScript, ONNX and ``policy.json``) and roll it out.

    Args:
        args: Parsed :func:`~legged_traverse.utils.cli.base_parser` arguments plus ``--steps`` and ``--rerun``;
            ``num_envs`` defaults to :data:`PLAY_NUM_ENVS`.

    Returns:
        The rollout summary (also printed as JSON), with the checkpoint path and any recording.
    """
    env_cfg, train_cfg = task_registry.make_cfgs(args.task)
    if args.num_envs is None:
        args.num_envs = PLAY_NUM_ENVS
    apply_overrides(env_cfg, train_cfg, args)
    configure_for_play(env_cfg)
    protocol = EvalProtocol.from_args(args)  # the run, device and settings to load with
    env, runner, path, device = load_env_and_runner(protocol, env_cfg, train_cfg)
    print(f"loaded {path}")
    policy = runner.get_inference_policy(device=device)

    export_dir = os.path.join(logs_root(protocol), train_cfg.runner.experiment_name, "exported")
    with quiet_export():  # torch's known-harmless export warnings, each named with its reason there
        runner.export_policy_to_jit(export_dir, "policy.pt")
        runner.export_policy_to_onnx(export_dir, "policy.onnx")
    inputs = list(getattr(onnx_module(policy), "input_names", ["obs"]))
    meta = policy_metadata(env, inputs, onnx_path=os.path.join(export_dir, "policy.onnx"))
    save_yaml_or_json(meta, os.path.join(export_dir, "policy.json"))
    print(
        f"exported policy.pt (TorchScript), policy.onnx with its weights policy.onnx.data (keep the two together) "
        f"and policy.json to {export_dir}"
    )

    recorder = None
    if args.rerun:
        from legged_traverse.recording.rerun_recorder import RerunRecorder

        recorder = RerunRecorder(os.path.join(export_dir, "play.rrd"), env, num_envs=min(4, env.num_envs))
    summary = {"checkpoint": path, **rollout(env, policy, args.steps, recorder)}
    if recorder is not None:
        summary["recording"] = recorder.close()
        print(f"wrote recording {summary['recording']} (view: rerun {summary['recording']})")
    print(json.dumps(summary))
    return summary


def build_parser():
    """play.py's arguments: the policy to load, the envs, ``--steps`` and ``--rerun``; no training flags."""
    p = policy_parser("Play and export a trained legged_traverse policy.", task="go2_flat", num_envs=PLAY_NUM_ENVS)
    p.add_argument("--steps", type=int, default=250, help="env steps to roll out")
    p.add_argument(
        "--rerun",
        action="store_true",
        help="write a rerun recording of 4 envs to logs/<experiment>/exported/play.rrd",
    )
    return p


@one_line_errors
def main(argv: list[str] | None = None) -> None:
    """Parse ``argv`` (default: ``sys.argv``) and :func:`play`."""
    play(build_parser().parse_args(argv))


if __name__ == "__main__":
    main()
