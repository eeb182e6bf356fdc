"""Collision labels and the collision domain (pure functions of the robot state and the obstacle boxes)."""

from __future__ import annotations

import torch


def grid_offsets(size: tuple[float, float, float], resolution: float, device=None) -> torch.Tensor:
    """Cell-centre offsets of the collision-domain grid in the robot's yaw frame, x fastest... z slowest.

    Args:
        size: Box extent (length x, width y, height z) [m], centred on the robot.
        resolution: Cell edge [m]; must divide every extent.
        device: Torch device of the result (default: torch's default device).

    Returns:
        Shape: (nx * ny * nz, 3), ordered with x varying fastest, then y, then z.

    Raises:
        ValueError: if the resolution does not divide the box or is not positive.
    """
    if resolution <= 0.0:
        raise ValueError(f"collision_domain.resolution must be positive, got {resolution}")
    counts = []
    for extent in size:
        n = extent / resolution
        if extent <= 0.0 or abs(n - round(n)) > 1e-6:
            raise ValueError(
                f"collision_domain.resolution {resolution} does not divide the box {tuple(size)} (extent {extent})"
            )
        counts.append(int(round(n)))
    axes = [
        (torch.arange(n, dtype=torch.float, device=device) + 0.5) * resolution - e / 2
        for n, e in zip(counts, size, strict=True)
    ]
    z, y, x = torch.meshgrid(axes[2], axes[1], axes[0], indexing="ij")
    return torch.stack([x.flatten(), y.flatten(), z.flatten()], dim=1)


def grid_points(base_pos: torch.Tensor, yaw: torch.Tensor, offsets: torch.Tensor) -> tuple[torch.Tensor, ...]:
    """World coordinates (px, py, pz) of the grid points, each of shape (n, p): offsets turned by the yaw only."""
    c, s = torch.cos(yaw).unsqueeze(1), torch.sin(yaw).unsqueeze(1)
    ox, oy, oz = offsets[:, 0].unsqueeze(0), offsets[:, 1].unsqueeze(0), offsets[:, 2].unsqueeze(0)
    return base_pos[:, 0:1] + c * ox - s * oy, base_pos[:, 1:2] + s * ox + c * oy, base_pos[:, 2:3] + oz


def occupancy(
    base_pos: torch.Tensor, yaw: torch.Tensor, offsets: torch.Tensor, centers: torch.Tensor, halves: torch.Tensor
) -> torch.Tensor:
    """Which grid points lie inside an obstacle box.

    Args:
        base_pos: Robot base positions. Shape: (n, 3).
        yaw: Robot headings [rad]. Shape: (n,).
        offsets: Grid points in the yaw frame (from :func:`grid_offsets`). Shape: (p, 3).
        centers: Axis-aligned obstacle boxes, centres. Shape: (n, b, 3).
        halves: Their half extents. Shape: (n, b, 3).

    Returns:
        Shape: (n, p), boolean.
    """
    px, py, pz = grid_points(base_pos, yaw, offsets)
    inside = torch.zeros(px.shape, dtype=torch.bool, device=px.device)
    for b in range(centers.shape[1]):  # a handful of boxes: a loop keeps memory at (n, p)
        cb, hb = centers[:, b], halves[:, b]
        inside |= (
            ((px - cb[:, 0:1]).abs() <= hb[:, 0:1])
            & ((py - cb[:, 1:2]).abs() <= hb[:, 1:2])
            & ((pz - cb[:, 2:3]).abs() <= hb[:, 2:3])
        )
    return inside


def link_collisions(
    force: torch.Tensor, threshold: float, is_foot: torch.Tensor, feet_support_is_ground: bool = True
) -> torch.Tensor:
    """Per-link collision flags c_t from link–obstacle net contact forces.

    A link collides when its obstacle contact force exceeds ``threshold``. A foot standing on top of an obstacle
    (force mostly vertical) is support, like the ground, not a collision; a foot against a riser or wall (force
    mostly horizontal) is a collision.

    Args:
        force: Net obstacle contact force per link, world frame. Shape: (n, links, 3).
        threshold: [N].
        is_foot: Which links are feet. Shape: (links,), boolean.
        feet_support_is_ground: Whether a foot whose force is mostly vertical counts as support, not collision.

    Returns:
        Shape: (n, links), boolean.
    """
    magnitude = torch.norm(force, dim=-1)
    hit = magnitude > threshold
    if feet_support_is_ground:
        horizontal = torch.norm(force[..., :2], dim=-1)
        support = horizontal <= force[..., 2].abs()
        hit = hit & ~(support & is_foot.unsqueeze(0))
    return hit
