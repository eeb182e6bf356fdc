"""Penetration of spheres into axis-aligned boxes: the geometry of the penetrable-wall curriculum stage.

Pure tensor functions, batched over envs: no state, no host syncs. The course's boxes are axis-aligned (centres and
half sizes, as in :class:`~legged_traverse.terrain.course.ObstacleCourse`), so a box's signed distance needs no
rotation.
"""

from __future__ import annotations

import torch


def box_signed_distance(points: torch.Tensor, centers: torch.Tensor, halves: torch.Tensor) -> torch.Tensor:
    """Signed distance [m] from each point to each axis-aligned box.

    Positive outside, 0 on a face, negative inside (minus the distance to the nearest face).

    Args:
        points: Query points. Shape: (..., P, 3).
        centers: Box centres. Shape: (..., B, 3), the same leading dims as ``points``.
        halves: Box half sizes (non-negative). Shape: (..., B, 3).

    Returns:
        Distances. Shape: (..., P, B).
    """
    if points.shape[-1] != 3 or centers.shape[-1] != 3 or halves.shape != centers.shape:
        raise ValueError(
            f"box_signed_distance: expected points (..., P, 3) and centers/halves (..., B, 3), got "
            f"{tuple(points.shape)}, {tuple(centers.shape)}, {tuple(halves.shape)}"
        )
    # per axis: how far the point is beyond the box's face (negative: inside the slab)
    beyond = (points.unsqueeze(-2) - centers.unsqueeze(-3)).abs() - halves.unsqueeze(-3)  # (..., P, B, 3)
    outside = torch.linalg.vector_norm(beyond.clamp(min=0.0), dim=-1)
    inside = beyond.amax(dim=-1).clamp(max=0.0)
    return outside + inside


def sphere_penetration(
    points: torch.Tensor, radius: float, centers: torch.Tensor, halves: torch.Tensor
) -> torch.Tensor:
    """Summed depth [m] by which spheres of ``radius`` around ``points`` reach into the boxes.

    For each sphere and box ``max(radius - d, 0)``, ``d`` the signed distance of the centre, summed over spheres and
    boxes. A sphere touching a face gives 0; one centred on a face gives ``radius``; one whose centre is ``e`` inside
    gives ``radius + e``.

    Args:
        points: Sphere centres. Shape: (..., P, 3).
        radius: Sphere radius [m], >= 0.
        centers: Box centres. Shape: (..., B, 3).
        halves: Box half sizes. Shape: (..., B, 3).

    Returns:
        Summed depth per leading index. Shape: (...).
    """
    depth = (float(radius) - box_signed_distance(points, centers, halves)).clamp(min=0.0)
    return depth.sum(dim=(-2, -1))
