"""Success rate per obstacle type: ``python -m legged_traverse.scripts.evaluate --task go2_traverse [--load_run RUN]``.

Every env gets one obstacle at a level drawn uniformly over the train (default) or test ranges of Table I, a
forward command of ``--speed`` m/s along the obstacle, no noise and no pushes, and one episode of
``--episode_s`` seconds. An env succeeds when its base passes the obstacle's goal line (past the far edge; on top
of a highland) before it falls. Also reported: the mean displacement towards the goal line, as a fraction (the
paper's "average displacement"), how many envs ended before the time-out (``fall_rate``: fell, or left the lane), and
of those how many by a termination contact (e.g. the base on the floor) and how many by leaving the lane (going around
the obstacle, ``terminations.lane.half_width``), and the success rate per level (``by_level``: the value, e.g.
the step height, with the rate and env count at it). Prints JSON (one line on stdout; the rest goes to stderr).

``--speed_sweep``: on open ground instead (the obstacle out of reach, no lane rule), every command of ``--speeds``
(default 0.2,0.4,0.6,0.8,1.0 m/s; the envs split over them, each held at its command, heading 0) against the mean
forward speed achieved after ``--settle_s`` by the envs that did not fall, its std, the error and the fall rate, and
the largest absolute error (``legged_traverse.eval.speed``); ``docs/guides/speed_sweep.md`` describes every field.

Both outputs name the policy (its run folder's name), the task, the seed, the device, the card, the commit and the
command that made them, so a line can be appended to ``docs/results/`` as it is.
"""

from __future__ import annotations

import json
import os

import legged_traverse.tasks  # noqa: F401
from legged_traverse.eval.obstacle_ranges import evaluate_success
from legged_traverse.eval.protocol import EVAL_EPISODE_S, EVAL_SPEED, EvalProtocol
from legged_traverse.eval.speed import DEFAULT_SPEEDS, evaluate_speed_sweep, parse_speeds
from legged_traverse.utils.cli import default_device, one_line_errors, policy_parser
from legged_traverse.utils.provenance import provenance

MODULE = "legged_traverse.scripts.evaluate"


def made_by(args, checkpoint: str, seed: int) -> dict:
    """Who and what made a result: ``policy`` (the checkpoint's run folder), ``task`` and the provenance fields."""
    record = provenance(MODULE, getattr(args, "argv", None), seed, default_device(args.device))
    record.pop("date")
    return {"policy": os.path.basename(os.path.dirname(os.path.abspath(checkpoint))), "task": args.task, **record}


def evaluate(args) -> dict:
    """Success rate per obstacle type at ``args.ranges``; prints one JSON line and returns the result."""
    result = evaluate_success(EvalProtocol.from_args(args))
    result = {**made_by(args, result["checkpoint"], result["seed"]), **result}
    print(json.dumps(result))
    return result


def sweep(args) -> dict:
    """``--speed_sweep``: commanded against achieved forward speed on open ground; prints one JSON line."""
    speeds = parse_speeds(args.speeds) if args.speeds is not None else list(DEFAULT_SPEEDS)
    result = evaluate_speed_sweep(EvalProtocol.from_args(args), speeds, args.settle_s)
    result = {**made_by(args, result["checkpoint"], result["seed"]), **result}  # seed: in made_by's place
    print(json.dumps(result))
    return result


def build_parser():
    """The arguments of evaluate: the policy to load, the envs, the protocol and the sweep; no training flags."""
    p = policy_parser(
        "Success rate per obstacle type, or with --speed_sweep commanded vs achieved speed.",
        task="go2_traverse",
        num_envs=256,
    )
    p.add_argument("--ranges", choices=("train", "test"), default="train", help="obstacle ranges of Table I")
    p.add_argument("--speed", type=float, default=EVAL_SPEED, help="commanded forward speed [m/s]")
    p.add_argument("--episode_s", type=float, default=EVAL_EPISODE_S, help="seconds of the one episode per env")
    p.add_argument("--speed_sweep", action="store_true", help="commanded vs achieved forward speed on open ground")
    p.add_argument(
        "--speeds",
        default=None,
        help="with --speed_sweep: commands [m/s], e.g. 0.2,0.5 (default: " + ",".join(map(str, DEFAULT_SPEEDS)) + ")",
    )
    p.add_argument("--settle_s", type=float, default=2.0, help="with --speed_sweep: seconds before measuring")
    return p


@one_line_errors
def main(argv: list[str] | None = None) -> dict:
    """Parse ``argv`` and run the evaluation (or, with ``--speed_sweep``, the sweep); returns its result.

    Raises:
        ValueError: ``--speeds`` without ``--speed_sweep``.
    """
    args = build_parser().parse_args(argv)
    args.argv = argv  # the command the result records (None: this process's arguments)
    if not args.speed_sweep and args.speeds is not None:
        raise ValueError("--speeds needs --speed_sweep")
    return sweep(args) if args.speed_sweep else evaluate(args)


if __name__ == "__main__":
    main()
