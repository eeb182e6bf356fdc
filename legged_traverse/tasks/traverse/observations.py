"""Observation terms of the traverse task: the collision labels c_t and forces, and the collision domain h_t.

Importing this module registers them (``legged_traverse.tasks.traverse`` does); they read state that only
:class:`~legged_traverse.tasks.traverse.traverse_robot.LeggedTraverse` keeps.
"""

from __future__ import annotations

import torch

from legged_traverse.envs.observations import observation


@observation
def collision_labels(s) -> torch.Tensor:
    """c_t per link, 0/1 (a label)."""
    return s.collision_labels.float()


@observation
def collision_forces(s) -> torch.Tensor:
    """|F| per link against obstacles [N] (a label)."""
    return s.link_obstacle_force


@observation
def collision_domain(s) -> torch.Tensor:
    """h_t, 0/1 per grid point (privileged)."""
    return s.collision_domain.float()
