"""Barrier: a wall on the left or the right of the path, reaching towards its centre line."""

from __future__ import annotations

import torch

from legged_traverse.terrain.obstacles.base import Obstacle, stack_boxes, vec3


class Barrier(Obstacle):
    """One wall beside the path, on the env's side; its difficulty is the gap left to the centre line."""

    name = "barrier"
    num_boxes = 1
    train_range = [0.31, 0.00]
    test_range = [0.16, 0.00]
    measures = "lateral gap between the path's centre line and the wall's inner face [m]"
    harder_when_larger = False
    length = 1.0  # [m] along x
    depth = 1.5  # [m] the wall's extent away from the path
    height = 0.6  # [m]

    def boxes(self, value: torch.Tensor, side: torch.Tensor, start_x: float):
        """Place the wall on ``side``, its inner face ``value`` from the centre line (see :meth:`Obstacle.boxes`)."""
        y = side * (value + self.depth / 2)
        return stack_boxes(
            (
                vec3(value, start_x + self.length / 2, y, self.height / 2),
                vec3(value, self.length / 2, self.depth / 2, self.height / 2),
            )
        )
