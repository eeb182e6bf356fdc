"""Observation terms of the traverse task: the collision labels c_t and forces, and the collision domain h_t.

Importing this module registers them (``legged_traverse.tasks.traverse`` does); they read state that only
:class:`~legged_traverse.tasks.traverse.traverse_robot.LeggedTraverse` keeps.
"""

from __future__ import annotations

from legged_traverse.envs.observations import observation

observation("collision_labels", lambda s: s.collision_labels.float())  # c_t per link, 0/1 (label)
observation("collision_forces", lambda s: s.link_obstacle_force)  # |F| per link against obstacles [N] (label)
observation("collision_domain", lambda s: s.collision_domain.float())  # h_t, 0/1 per grid point (privileged)
