"""What code outside a task (runners, recorders, exports, benchmarks, evaluation) may ask of a task env or its config.

Callers test a capability with ``isinstance(env, CollisionTask)`` instead of probing attributes one by one: the
protocols are ``runtime_checkable``, so any env that has the members qualifies, without inheriting from anything.
This is the one module that names the members a task may or may not have.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import torch

from legged_traverse.terrain.course import ObstacleCourse


@runtime_checkable
class ObstacleTask(Protocol):
    """A task env with an obstacle course: one obstacle per env, its type, level and boxes (``course``)."""

    course: ObstacleCourse


@runtime_checkable
class CollisionTask(ObstacleTask, Protocol):
    """An obstacle task env that senses collisions with its obstacles.

    The collision domain comes from the course's boxes.

    Attributes:
        collision_domain: h_t, which grid points around the base lie inside an obstacle. Shape: (n, points), bool.
        collision_labels: c_t, which links collide with an obstacle. Shape: (n, links), bool.
        domain_offsets: The grid points in the base's yaw frame [m]. Shape: (points, 3).
        link_names: The body of each link, in ``collision_labels`` order.
    """

    collision_domain: torch.Tensor
    collision_labels: torch.Tensor
    domain_offsets: torch.Tensor
    link_names: list[str]


@runtime_checkable
class ObstacleTaskCfg(Protocol):
    """An env config with an ``obstacles`` section (what an obstacle task reads), checked before any env is made."""

    obstacles: object
