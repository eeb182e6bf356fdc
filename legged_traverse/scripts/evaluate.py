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

import contextlib
import json
import sys

import torch

import legged_traverse
import legged_traverse.envs  # noqa: F401
from legged_traverse.registry import task_registry
from legged_traverse.scripts.play import configure_for_play, policy_steps
from legged_traverse.utils.cli import apply_overrides, base_parser, default_device, one_line_errors, seed_everything
from legged_traverse.utils.runner_factory import make_runner
from legged_traverse.utils.runs import resolve_checkpoint


class FirstEpisodes:
    """How each env's first episode ends, booked step by step: it passed its obstacle's goal line, or it fell
    (a termination contact, a tilt, or leaving the lane) before the time-out."""

    def __init__(self, env) -> None:
        self.env = env
        self.alive = torch.ones(env.num_envs, dtype=torch.bool, device=env.device)
        self.passed = torch.zeros_like(self.alive)
        self.fell = torch.zeros_like(self.alive)
        self.fell_by_contact = torch.zeros_like(self.alive)
        self.left_lane = torch.zeros_like(self.alive)

    def update(self, dones: torch.Tensor, extras: dict) -> torch.Tensor:
        """Book one step; returns ``alive``: the envs whose state is still their first episode's (after a done it is
        the next episode's start)."""
        env = self.env
        live = self.alive & ~dones
        self.passed |= live & (env.base_pos[:, 0] >= env.course.goal_x)
        falls = self.alive & dones & ~extras["time_outs"]
        self.fell |= falls
        self.fell_by_contact |= falls & env.contact_fall_buf
        self.left_lane |= falls & env.left_lane_buf
        self.alive = live
        return live


@torch.inference_mode()
def success_rates(env, policy, steps: int) -> dict:
    """Roll out one episode per env; per obstacle type, the success rate and mean normalised displacement."""
    course = env.course
    goal = course.goal_x
    x0 = env.base_pos[:, 0].clone()
    level = course.level.clone()  # each env's level in its first episode (resets may redraw it)
    best = x0.clone()
    episodes = FirstEpisodes(env)
    for _, _, dones, extras in policy_steps(env, policy, steps):
        alive = episodes.update(dones, extras)
        best = torch.where(alive, torch.maximum(best, env.base_pos[:, 0]), best)
    passed, fell = episodes.passed, episodes.fell
    frac = ((best - x0) / (goal - x0)).clamp(0.0, 1.0)
    out = {}
    for k, name in enumerate(course.names):
        mine = course.type_idx == k
        out[name] = {
            "success_rate": round(float(passed[mine].float().mean()), 4),
            "mean_displacement": round(float(frac[mine].mean()), 4),
            "fall_rate": round(float(fell[mine].float().mean()), 4),
            "fell_by_contact": round(float(episodes.fell_by_contact[mine].float().mean()), 4),
            "left_lane": round(float(episodes.left_lane[mine].float().mean()), 4),
            "envs": int(mine.sum()),
            "by_level": per_level(passed, mine, level, course.values[k]),
        }
    return out


def per_level(passed: torch.Tensor, mine: torch.Tensor, level: torch.Tensor, values: torch.Tensor) -> list[dict]:
    """Success per curriculum level of one obstacle type: its value (e.g. the step height), rate and env count."""
    rows = []
    for lv, value in enumerate(values.tolist()):
        here = mine & (level == lv)
        if here.any():
            rows.append(
                {
                    "value": round(value, 4),
                    "success_rate": round(float(passed[here].float().mean()), 4),
                    "envs": int(here.sum()),
                }
            )
    return rows


def evaluation_cfgs(args, configure=None):
    """The task's configs for one deterministic episode per env at ``args.speed`` for ``args.episode_s``.

    ``configure(env_cfg)``, when given, edits the obstacle settings after the evaluation defaults and before the
    env is made (e.g. one obstacle type at one value)."""
    env_cfg, train_cfg = task_registry.make_cfgs(args.task)
    apply_overrides(env_cfg, train_cfg, args)
    configure_for_play(env_cfg)
    if not hasattr(env_cfg, "obstacles"):
        raise ValueError(f"task {args.task!r} has no obstacles to evaluate")
    if args.speed <= 0.0:
        raise ValueError(f"--speed must be positive, got {args.speed}")
    env_cfg.obstacles.curriculum = False
    env_cfg.obstacles.stall_timeout_s = 0.0  # a training rule: a stop is judged by the time-out, as in every run before
    env_cfg.obstacles.max_init_level = env_cfg.obstacles.num_levels - 1  # levels uniform over the whole range
    env_cfg.commands.ranges.lin_vel_x = [args.speed, args.speed]
    env_cfg.commands.resampling_time = args.episode_s + 1.0
    env_cfg.env.episode_length_s = args.episode_s
    if configure is not None:
        configure(env_cfg)
    return env_cfg, train_cfg


def load_env_and_policy(args, env_cfg, train_cfg):
    """Make the env and load ``--load_run``'s checkpoint; returns (env, policy, checkpoint path, episode steps)."""
    device = default_device(args.device)
    seed_everything(train_cfg.seed)
    logs_root = args.logs_root or legged_traverse.LOGS_DIR
    r = train_cfg.runner
    path = resolve_checkpoint(logs_root, r.experiment_name, r.load_run, r.checkpoint)
    with contextlib.redirect_stdout(sys.stderr):  # rsl-rl prints its networks: keep stdout for the JSON
        env = task_registry.make_env(args.task, env_cfg, device=device, verbose=False)
        runner = make_runner(env, train_cfg, log_dir=None, device=device)
        runner.load(path, map_location=device)
        policy = runner.get_inference_policy(device=device)
    return env, policy, path, int(args.episode_s / env.policy_dt) - 1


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
def main(argv: list[str] | None = None) -> None:
    p = base_parser("Success rate per obstacle type.")
    p.add_argument("--ranges", choices=("train", "test"), default="train")
    p.add_argument("--speed", type=float, default=0.8, help="commanded forward speed [m/s]")
    p.add_argument("--episode_s", type=float, default=10.0)
    p.set_defaults(task="go2_traverse", num_envs=256)
    evaluate(p.parse_args(argv))


if __name__ == "__main__":
    main()
