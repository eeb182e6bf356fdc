"""Tunnel: a low ceiling the robot must pass under by lowering its body."""

from __future__ import annotations

import torch

from legged_traverse.terrain.obstacles.base import Obstacle, stack_boxes, vec3


class Tunnel(Obstacle):
    """A ceiling slab over the path; its difficulty is the clearance beneath it."""

    name = "tunnel"
    num_boxes = 1
    train_range = [0.40, 0.25]
    test_range = [0.38, 0.25]
    measures = "clearance: height of the ceiling's underside above the ground [m]"
    harder_when_larger = False
    length = 2.0  # [m] along x
    width = 2.0  # [m] along y
    thickness = 0.2  # [m] of the ceiling slab

    def boxes(self, value: torch.Tensor, side: torch.Tensor, start_x: float):
        """Place the ceiling's underside ``value`` above the ground; ``side`` is unused (see :meth:`Obstacle.boxes`)."""
        t = self.thickness
        return stack_boxes(
            (
                vec3(value, start_x + self.length / 2, 0.0, value + t / 2),
                vec3(value, self.length / 2, self.width / 2, t / 2),
            )
        )
