"""Success rate per obstacle type and per level: one episode per env."""

from __future__ import annotations

import torch

from legged_traverse.eval.episodes import FirstEpisodes
from legged_traverse.eval.rollout import policy_steps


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
