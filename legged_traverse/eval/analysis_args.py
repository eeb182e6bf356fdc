"""Options and output places shared by the analysis CLIs (``table2``, ``estimator_accuracy``, ``tsne_latent``).

Every policy is evaluated under the same protocol: ``--num_envs`` robots (default 4096 on CUDA, as the paper's
Table II; 64 on the CPU), one ``--episode_s`` episode each (default 10 s) at ``--speed`` m/s, the ``--ranges``
obstacle ranges (default the test ranges) and one ``--seed`` (default 1) for every policy, so all see one course.
"""

from __future__ import annotations

import argparse

import torch

from legged_traverse.eval.policies import SHIPPED_TRAVERSE
from legged_traverse.eval.protocol import EVAL_EPISODE_S, EVAL_SPEED, RANGES, EvalProtocol
from legged_traverse.eval.report_files import Outputs
from legged_traverse.paths import LOGS_DIR
from legged_traverse.utils.cli import add_logs_root_arg, add_run_args, default_device, new_parser
from legged_traverse.utils.provenance import provenance, provenance_line

PAPER_NUM_ENVS = 4096  # Table II: "a total of 4096 robots"
CPU_NUM_ENVS = 64


def analysis_parser(description: str, policies: tuple[str, ...] | None = SHIPPED_TRAVERSE) -> argparse.ArgumentParser:
    """The analysis options: ``--policies`` (default ``policies``; None: no such flag), the protocol, ``--out_dir``.

    The protocol is ``--num_envs``, ``--episode_s``, ``--speed``, ``--ranges`` and ``--seed``; the run's
    ``--device``, ``--set``, ``--verbose`` and ``--logs_root`` (under which the default output folder lies).
    """
    p = new_parser(description)
    if policies is not None:
        p.add_argument(
            "--policies",
            nargs="+",
            default=list(policies),
            help=f"run folders or shipped policy names (default: {' '.join(policies)})",
        )
    p.add_argument(
        "--num_envs",
        type=int,
        default=None,
        help=f"robots per policy (default: {PAPER_NUM_ENVS} on CUDA as in the paper, {CPU_NUM_ENVS} on the CPU)",
    )
    p.add_argument("--episode_s", type=float, default=EVAL_EPISODE_S, help="seconds of the one episode per robot")
    p.add_argument("--speed", type=float, default=EVAL_SPEED, help="commanded forward speed [m/s]")
    p.add_argument("--ranges", choices=RANGES, default="test", help="obstacle ranges of Table I")
    add_run_args(p, seed_help="1, the same for every policy")
    p.add_argument(
        "--out_dir",
        default=None,
        help="where every output goes (default: a new <logs_root>/analysis/<date>_<script>/; "
        "docs/results refreshes the project's own files)",
    )
    add_logs_root_arg(p)
    p.set_defaults(seed=1)
    return p


def finish_args(args: argparse.Namespace) -> argparse.Namespace:
    """Resolve the device and the default env count (4096 on CUDA, 64 on the CPU) in place; returns ``args``."""
    args.device = default_device(args.device)
    if args.num_envs is None:
        args.num_envs = PAPER_NUM_ENVS if args.device.startswith("cuda") else CPU_NUM_ENVS
    return args


def analysis_protocol(args: argparse.Namespace) -> EvalProtocol:
    """:func:`finish_args`, then the parsed ``args``' :class:`EvalProtocol` (each policy's task and run: per policy).

    The analyses give it each policy with ``EvalProtocol.with_policy``.
    """
    return EvalProtocol.from_args(finish_args(args))


def outputs(args: argparse.Namespace, script: str, argv: list[str] | None) -> Outputs:
    """The output folder of ``script`` (``--out_dir``, else a new one under logs/analysis/) with the run's provenance.

    ``argv`` is what ``main`` was given (None: the process's arguments): the recorded command.
    """
    record = provenance(f"legged_traverse.scripts.{script}", argv, args.seed, args.device)
    return Outputs.for_run(args.out_dir, args.logs_root or LOGS_DIR, script, record)


def protocol_lines(protocol: EvalProtocol, policies: str = "per policy", record: dict | None = None) -> list[str]:
    """Markdown lines stating the run's protocol, and whether it is the paper's (4096 robots on the GPU).

    ``protocol`` has its device and env count resolved (:func:`analysis_protocol`). ``policies`` says whose robots
    they are (e.g. "of the student"); ``record``, the run's provenance, adds its line.
    """
    p = protocol
    device = "CPU" if p.device == "cpu" else f"GPU ({p.device}: {torch.cuda.get_device_name(p.device)})"
    lines = [
        f"- {p.num_envs} robots {policies} on the {device}, seed {p.seed}, one {p.episode_s:g} s episode each "
        f"at {p.speed:g} m/s, the {p.ranges} ranges of Table I"
        + (", the same course for every policy." if policies == "per policy" else "."),
    ]
    if p.num_envs < PAPER_NUM_ENVS or p.device == "cpu":
        lines.append(
            f"- The paper's protocol is {PAPER_NUM_ENVS} robots on the GPU (`--num_envs` defaults to it on CUDA): "
            "this run is smaller or on the CPU."
        )
    if record is not None:
        lines.append(provenance_line(record))
    return lines
