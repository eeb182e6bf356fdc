"""Termination terms of the traverse task: leaving the lane and stalling before the obstacle's goal line.

Importing this module registers them (``legged_traverse.tasks.traverse`` does). Their thresholds are settings of the
obstacle course (``obstacles.lane_half_width``, ``obstacles.stall_timeout_s``, ``obstacles.stall_progress``): the
same values size the obstacles, the evaluation and the exported episode rules.
"""

from __future__ import annotations

import torch

from legged_traverse.envs.terminations import termination


def _before_goal(s) -> torch.Tensor:
    return s.base_pos[:, 0] < s.course.goal_x


@termination("left_lane", "left_lane_buf")
def lane(s) -> torch.Tensor:
    """The base more than ``obstacles.lane_half_width`` sideways from its start before the obstacle's goal line.

    That is, going around the obstacle instead of over, under or through it. Past the line the lane no longer
    holds: a blind robot drifts sideways over a long episode.
    """
    sideways = (s.base_pos[:, 1] - s.start_pos[:, 1]).abs()
    return _before_goal(s) & (sideways > float(s.cfg.obstacles.lane_half_width))


@termination("stalled", "stalled_buf")
def stall(s) -> torch.Tensor:
    """With ``obstacles.stall_timeout_s`` > 0: standing still before the goal line while commanded to walk.

    Fires after ``stall_timeout_s`` of walk command (``stall_time``, kept by the env) without the base getting
    ``obstacles.stall_progress`` further along x.
    """
    timeout = float(s.cfg.obstacles.stall_timeout_s)
    return _before_goal(s) & (s.stall_time > timeout) & (timeout > 0)
