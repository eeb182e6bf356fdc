"""Options and output places shared by the analysis CLIs (``table2``, ``estimator_accuracy``, ``tsne_latent``).

Every policy is evaluated under the same protocol: ``--num_envs`` robots (default 4096 on CUDA, as the paper's
Table II; 64 on the CPU), one ``--episode_s`` episode each (default 10 s) at ``--speed`` m/s, the ``--ranges``
obstacle ranges (default the test ranges) and one ``--seed`` (default 1) for every policy, so all see one course.
"""

from __future__ import annotations

import argparse
import os

import torch

from legged_traverse.eval.loading import EVAL_EPISODE_S, EVAL_SPEED
from legged_traverse.eval.obstacle_ranges import RANGES
from legged_traverse.paths import FIGURES_DIR, RESULTS_DIR
from legged_traverse.utils.cli import base_parser, default_device

PAPER_NUM_ENVS = 4096  # Table II: "a total of 4096 robots"
CPU_NUM_ENVS = 64


def analysis_parser(description: str) -> argparse.ArgumentParser:
    """Build ``base_parser`` extended with the analysis options.

    The options: ``--policies``, ``--episode_s``, ``--speed``, ``--ranges`` and ``--out_dir``.
    """
    p = base_parser(description)
    p.add_argument(
        "--policies",
        nargs="+",
        default=None,
        help="run folders or shipped policy names (default: go2_traverse_teacher go2_traverse_student)",
    )
    p.add_argument("--episode_s", type=float, default=EVAL_EPISODE_S, help="seconds of the one episode per robot")
    p.add_argument("--speed", type=float, default=EVAL_SPEED, help="commanded forward speed [m/s]")
    p.add_argument("--ranges", choices=RANGES, default="test", help="obstacle ranges of Table I")
    p.add_argument(
        "--out_dir",
        default=None,
        help="where every output goes (default: tables in docs/results, figures in docs/figures)",
    )
    p.set_defaults(seed=1)
    return p


def finish_args(args: argparse.Namespace) -> argparse.Namespace:
    """Resolve the device and the default env count (4096 on CUDA, 64 on the CPU) in place; returns ``args``."""
    args.device = default_device(args.device)
    if args.num_envs is None:
        args.num_envs = PAPER_NUM_ENVS if args.device.startswith("cuda") else CPU_NUM_ENVS
    return args


def output_path(args: argparse.Namespace, filename: str) -> str:
    """Where ``filename`` goes: ``--out_dir``, else docs/figures for a .png and docs/results for the rest."""
    folder = args.out_dir or (FIGURES_DIR if filename.endswith(".png") else RESULTS_DIR)
    os.makedirs(folder, exist_ok=True)
    return os.path.join(folder, filename)


def protocol_lines(args: argparse.Namespace, policies: str = "per policy") -> list[str]:
    """Markdown lines stating the run's protocol, and that the paper's 4096-robot GPU run is owed if this is not it.

    ``policies`` says whose robots they are (e.g. "of the student").
    """
    device = "CPU" if args.device == "cpu" else f"GPU ({args.device}: {torch.cuda.get_device_name(args.device)})"
    lines = [
        f"- {args.num_envs} robots {policies} on the {device}, seed {args.seed}, one {args.episode_s:g} s episode each "
        f"at {args.speed:g} m/s, the {args.ranges} ranges of Table I"
        + (", the same course for every policy." if policies == "per policy" else "."),
    ]
    if args.num_envs < PAPER_NUM_ENVS or args.device == "cpu":
        lines.append(
            f"- The paper's protocol is {PAPER_NUM_ENVS} robots on the GPU: that run is still owed "
            "(`--num_envs` defaults to 4096 on CUDA)."
        )
    return lines
