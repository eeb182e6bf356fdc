"""What a policy does at one obstacle.

``python -m legged_traverse.scripts.trace_obstacle --load_run RUN --obstacle highland --value 0.22``.

Every env gets the same obstacle at the same value (e.g. a 0.22 m step), a forward command of ``--speed`` m/s, no
noise and no pushes, and one episode of ``--episode_s`` seconds, as in ``evaluate``. Prints JSON lines:
- a header: the checkpoint, the obstacle, its value, the speed, and where the obstacle is along x (the robots start
  at x = 0 facing +x): ``front_edge_x`` and ``far_edge_x`` of its boxes, and ``goal_x``, the goal line;
- every ``--every_s`` seconds, the envs still in their first episode (``alive``), their mean base x, that x from the
  obstacle's front edge (``from_front_edge``: negative before it, past ``far_edge_x - front_edge_x`` beyond it) and
  their mean base height, the mean absolute base roll in degrees (``roll_deg``: how far the body tilts, e.g. to pass
  a narrow crack), and for each link in collision with the obstacle the share of those envs where it is;
- per env, the links in the order they first touched the obstacle (``first_contacts``);
- a summary: the share that passed the goal line, the share that fell (or left the lane), of those by a termination
  contact and by leaving the lane, and the mean final base x.
"""

from __future__ import annotations

import json

import torch

import legged_traverse.tasks  # noqa: F401
from legged_traverse.eval.episodes import FirstEpisodes
from legged_traverse.eval.loading import evaluation_cfgs, load_env_and_policy
from legged_traverse.eval.protocol import EVAL_EPISODE_S, EVAL_SPEED, EvalProtocol
from legged_traverse.eval.rollout import policy_steps
from legged_traverse.terrain.course import make_obstacles
from legged_traverse.terrain.obstacles import OBSTACLE_TYPES
from legged_traverse.utils.cli import one_line_errors, policy_parser
from legged_traverse.utils.declared_ranges import check_options
from legged_traverse.utils.math import roll_from_gravity


def placement(env) -> dict:
    """Where the obstacle of env 0 lies along x: its front edge, its far edge and its goal line [m]."""
    obstacle = env.course.obstacles[int(env.course.type_idx[0])]
    front = float(env.course.cfg.start_x)
    return {
        "front_edge_x": round(front, 3),
        "far_edge_x": round(front + float(obstacle.length), 3),
        "goal_x": round(float(env.course.goal_x[0]), 3),
    }


@torch.inference_mode()
def trace(env, policy, steps: int, every: int) -> dict:
    """Roll out one episode per env; returns ``rows`` (every ``every`` steps), ``first_contacts`` and ``summary``."""
    names = list(env.link_names)
    front = placement(env)["front_edge_x"]
    episodes = FirstEpisodes(env)
    touched = torch.zeros(env.num_envs, len(names), dtype=torch.bool, device=env.device)
    first_contacts: list[list[str]] = [[] for _ in range(env.num_envs)]
    rows = []
    for t, _, dones, extras in policy_steps(env, policy, steps):
        alive = episodes.update(dones, extras)
        new = env.collision_labels & alive.unsqueeze(1) & ~touched
        for e, j in new.nonzero().tolist():  # rare: a link's first touch in an env
            first_contacts[e].append(names[j])
        touched |= new
        if (t + 1) % every == 0 and alive.any():
            share = env.collision_labels[alive].float().mean(dim=0)
            roll = torch.rad2deg(roll_from_gravity(env.projected_gravity))
            base_x = float(env.base_pos[alive, 0].mean())
            rows.append(
                {
                    "t": round((t + 1) * env.policy_dt, 2),
                    "alive": int(alive.sum()),
                    "base_x": round(base_x, 3),
                    "from_front_edge": round(base_x - front, 3),
                    "base_z": round(float(env.base_pos[alive, 2].mean()), 3),
                    "roll_deg": round(float(roll[alive].abs().mean()), 1),  # mean |base roll|: tilting through a crack
                    "in_collision": {names[j]: round(float(share[j]), 3) for j in share.nonzero().flatten().tolist()},
                }
            )
    summary = {
        "passed": round(float(episodes.passed.float().mean()), 4),
        "fell": round(float(episodes.fell.float().mean()), 4),
        "fell_by_contact": round(float(episodes.fell_by_contact.float().mean()), 4),
        "left_lane": round(float(episodes.left_lane.float().mean()), 4),
        "final_base_x": round(float(env.base_pos[:, 0].mean()), 3),
    }
    return {"rows": rows, "first_contacts": first_contacts, "summary": summary}


def one_obstacle(name: str, value: float):
    """A ``configure`` for ``evaluation_cfgs``: every env gets obstacle ``name`` at ``value``.

    Raises:
        ValueError: ``value`` outside the type's range (:meth:`~legged_traverse.terrain.obstacles.base.Obstacle.
            value_bounds`), named as ``--value``.
    """
    if name in OBSTACLE_TYPES:  # an unknown name: the course says which are known
        OBSTACLE_TYPES[name].check_value(value, "--value")

    def configure(env_cfg):
        env_cfg.obstacles.proportions = {name: 1.0}
        overrides = dict(env_cfg.obstacles.overrides or {})
        overrides[name] = {**overrides.get(name, {}), "train_range": [value, value]}
        env_cfg.obstacles.overrides = overrides
        env_cfg.obstacles.use_test_ranges = False
        make_obstacles(env_cfg.obstacles)  # an unknown type or an impossible value fails here, before any loading

    return configure


def build_parser():
    """trace_obstacle's arguments: the policy to load, the envs, the obstacle and its value; no training flags."""
    p = policy_parser("What a policy does at one obstacle type and value.", task="go2_traverse", num_envs=16)
    p.add_argument("--obstacle", required=True, help="obstacle type, e.g. highland")
    p.add_argument("--value", type=float, required=True, help="its difficulty value, e.g. the step height [m]")
    p.add_argument("--speed", type=float, default=EVAL_SPEED, help="commanded forward speed [m/s]")
    p.add_argument("--episode_s", type=float, default=EVAL_EPISODE_S, help="seconds of the one episode per env")
    p.add_argument("--every_s", type=float, default=0.5, help="seconds between printed rows")
    return p


@one_line_errors
def main(argv: list[str] | None = None) -> None:
    """Parse ``argv`` (default: ``sys.argv``), trace the policy at the obstacle and print the JSON lines."""
    args = build_parser().parse_args(argv)
    protocol = EvalProtocol.from_args(args)  # --speed, --episode_s, ...: held to their ranges by evaluation_cfgs
    env_cfg, train_cfg = evaluation_cfgs(protocol, one_obstacle(args.obstacle, args.value))
    check_options(args)  # and trace_obstacle's own, --every_s
    env, policy, path, steps = load_env_and_policy(protocol, env_cfg, train_cfg)
    out = trace(env, policy, steps, every=max(1, round(args.every_s / env.policy_dt)))
    header = {"checkpoint": path, "obstacle": args.obstacle, "value": args.value, "speed": args.speed}
    print(json.dumps({**header, **placement(env)}))
    for row in out["rows"]:
        print(json.dumps(row))
    print(json.dumps({"first_contacts": out["first_contacts"]}))
    print(json.dumps(out["summary"]))


if __name__ == "__main__":
    main()
