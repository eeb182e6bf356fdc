"""Crack: a narrow passage between two walls."""

from __future__ import annotations

import torch

from legged_traverse.terrain.obstacles.base import Obstacle, stack_boxes, vec3


class Crack(Obstacle):
    """Two walls either side of the path; its difficulty is the free width between them."""

    name = "crack"
    num_boxes = 2
    train_range = [0.38, 0.28]
    test_range = [0.32, 0.28]
    measures = "free width between the two walls [m]"
    harder_when_larger = False
    length = 1.5  # [m] along x
    depth = 1.0  # [m] each wall's extent away from the passage
    height = 0.6  # [m]

    def boxes(self, value: torch.Tensor, side: torch.Tensor, start_x: float):
        """Place the two walls ``value`` apart, centred on the path; ``side`` is unused (see :meth:`Obstacle.boxes`)."""
        cx = start_x + self.length / 2
        half = vec3(value, self.length / 2, self.depth / 2, self.height / 2)
        off = value / 2 + self.depth / 2
        return stack_boxes(
            (vec3(value, cx, off, self.height / 2), half), (vec3(value, cx, -off, self.height / 2), half.clone())
        )
