"""Success rate per obstacle type: ``python -m legged_traverse.scripts.evaluate --task go2_traverse [--load_run RUN]``.

Every env gets one obstacle at a level drawn uniformly over the train (default) or test ranges of Table I, a
forward command of ``--speed`` m/s along the obstacle, no noise and no pushes, and one episode of
``--episode_s`` seconds. An env succeeds when its base passes the obstacle's goal line (past the far edge; on top
of a highland) before it falls. Also reported: the mean displacement towards the goal line, as a fraction (the
paper's "average displacement"), how many envs ended before the time-out (``fall_rate``: fell, or left the lane), and
of those how many by a termination contact (e.g. the base on the floor) and how many by leaving the lane (going around
the obstacle, ``obstacles.lane_half_width``), and the success rate per level (``by_level``: the obstacle's value, e.g.
the step height, with the rate and env count at it). Prints JSON (one line on stdout; the rest goes to stderr).
"""

from __future__ import annotations

import json

import legged_traverse.envs  # noqa: F401
from legged_traverse.eval.loading import evaluation_cfgs, load_env_and_policy
from legged_traverse.eval.success import success_rates
from legged_traverse.utils.cli import base_parser, one_line_errors


def evaluate(args) -> dict:
    def ranges(env_cfg):
        env_cfg.obstacles.use_test_ranges = args.ranges == "test"

    env_cfg, train_cfg = evaluation_cfgs(args, ranges)
    env, policy, path, steps = load_env_and_policy(args, env_cfg, train_cfg)
    result = {
        "checkpoint": path,
        "ranges": args.ranges,
        "speed": args.speed,
        "num_envs": env.num_envs,
        "per_type": success_rates(env, policy, steps),
    }
    print(json.dumps(result))
    return result


@one_line_errors
def main(argv: list[str] | None = None) -> dict:
    p = base_parser("Success rate per obstacle type.")
    p.add_argument("--ranges", choices=("train", "test"), default="train")
    p.add_argument("--speed", type=float, default=0.8, help="commanded forward speed [m/s]")
    p.add_argument("--episode_s", type=float, default=10.0)
    p.set_defaults(task="go2_traverse", num_envs=256)
    return evaluate(p.parse_args(argv))


if __name__ == "__main__":
    main()
