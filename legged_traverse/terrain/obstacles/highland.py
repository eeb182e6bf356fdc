"""Highland: a climbable step (a raised platform) straight ahead."""

from __future__ import annotations

import torch

from legged_traverse.terrain.obstacles.base import Obstacle, stack_boxes, vec3


class Highland(Obstacle):
    """A platform across the path to climb onto; its difficulty is the step height."""

    name = "highland"
    num_boxes = 1
    train_range = [0.05, 0.55]
    test_range = [0.25, 0.55]
    measures = "step height: top of the platform above the ground [m]"
    length = 3.0  # [m] along x: long enough that the robot must climb, not jump over
    width = 3.0  # [m] along y: too wide to walk around

    def goal_x(self, start_x: float) -> float:
        """Traversed once the whole body is up on the platform."""
        return start_x + 0.6

    def boxes(self, value: torch.Tensor, side: torch.Tensor, start_x: float):
        """Place a platform ``value`` high (at least 1 mm); ``side`` is unused (see :meth:`Obstacle.boxes`)."""
        h = value.clamp(min=1e-3)
        return stack_boxes(
            (vec3(value, start_x + self.length / 2, 0.0, h / 2), vec3(value, self.length / 2, self.width / 2, h / 2))
        )
