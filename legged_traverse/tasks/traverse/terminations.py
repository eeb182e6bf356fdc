"""Termination terms of the traverse task: leaving the lane and stalling before the obstacle's goal line.

Importing this module registers them (``legged_traverse.tasks.traverse`` does). Their thresholds are their parameters
(``terminations.lane.half_width``, ``terminations.stall.timeout_s``); the goal line is the course's
(``course.goal_x``) and the stall clock the env's (``stall_time``, restarted by ``terminations.stall.progress`` of
progress: a setting of the stall rule that the env reads, not a parameter of the function).
"""

from __future__ import annotations

import torch

from legged_traverse.envs.terminations import termination


def _before_goal(s) -> torch.Tensor:
    return s.base_pos[:, 0] < s.course.goal_x


@termination(episode_key="left_lane")
def lane(s, half_width: float) -> torch.Tensor:
    """The base more than ``half_width`` [m] sideways from its start before the obstacle's goal line.

    That is, going around the obstacle instead of over, under or through it. Past the line the lane no longer
    holds: a blind robot drifts sideways over a long episode.
    """
    sideways = (s.base_pos[:, 1] - s.start_pos[:, 1]).abs()
    return _before_goal(s) & (sideways > float(half_width))


@termination(episode_key="stalled", settings=("progress",))
def stall(s, timeout_s: float) -> torch.Tensor:
    """With ``timeout_s`` > 0 [s]: standing still before the goal line while commanded to walk.

    Fires after ``timeout_s`` of walk command (``stall_time``, kept by the env) without the base getting
    ``terminations.stall.progress`` further along x.
    """
    timeout = float(timeout_s)
    if timeout <= 0.0:
        return torch.zeros_like(s.stall_time, dtype=torch.bool)
    return _before_goal(s) & (s.stall_time > timeout)
