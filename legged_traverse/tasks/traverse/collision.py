"""Collision labels and the collision domain (pure functions of the robot state and the obstacle boxes)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch

if TYPE_CHECKING:
    from legged_traverse.terrain.course import ObstacleCourse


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


def grid_points(base_pos: torch.Tensor, yaw: torch.Tensor, offsets: torch.Tensor) -> torch.Tensor:
    """World coordinates of the grid points: offsets turned by the yaw only, around the base. Shape: (n, p, 3)."""
    c, s = torch.cos(yaw), torch.sin(yaw)
    zero, one = torch.zeros_like(c).expand(3, -1), torch.ones_like(c)  # one kernel each
    turn_t = torch.stack([c, s, zero[0], -s, c, zero[1], zero[2], zero[2], one], dim=1).view(-1, 3, 3)  # R_z^T
    return torch.baddbmm(base_pos.unsqueeze(1), offsets.expand(c.shape[0], -1, -1), turn_t)  # base + offsets R^T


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
    points = grid_points(base_pos, yaw, offsets).unsqueeze(1)  # (n, 1, p, 3)
    inside = (points - centers.unsqueeze(2)).abs() <= halves.unsqueeze(2)  # (n, b, p, 3): per box and axis
    return inside.all(dim=3).any(dim=1)


class ThinObstacleWarning(UserWarning):
    """An obstacle box thinner than the collision-domain grid spacing: h_t can miss it."""


def thin_obstacle_lines(course: ObstacleCourse, resolution: float) -> list[str]:
    """One line per obstacle type of ``course`` that has a box thinner than the grid spacing at one of its levels.

    A box at least ``resolution`` thick along every axis always holds a grid point once it is inside the domain; a
    thinner one can fall between two rows of points, so the collision domain h_t shows none of it at some robot
    positions (a 4 cm hurdle bar on a 5 cm grid). Each line names the type, its thinnest box and axis, the thickness,
    the difficulty value it has there (the first level, either side, where it is that thin) and the spacing. The
    boxes are the course's own table (``ObstacleCourse.type_boxes``): every level of the ranges in use, both sides.

    Args:
        course: The obstacle course, built.
        resolution: The collision domain's grid spacing [m].

    Returns:
        The lines, empty when every box is at least ``resolution`` thick.
    """
    lines = []
    for k, obstacle in enumerate(course.obstacles):
        value, _, halves = course.type_boxes(k)  # (levels * 2,), (levels * 2, boxes, 3): both sides
        thickness = 2.0 * halves
        flat = int(thickness.argmin())
        row, box, axis = flat // thickness[0].numel(), flat // 3 % thickness.shape[1], flat % 3
        thinnest = float(thickness.flatten()[flat])
        if thinnest < resolution - 1e-6:
            lines.append(
                f"obstacle {obstacle.name!r}: box {box} is {thinnest:.3g} m thick along {'xyz'[axis]} (at difficulty "
                f"{float(value[row]):.3g}), thinner than the collision-domain grid spacing "
                f"collision_domain.resolution = {resolution:g} m: the collision domain h_t can miss it (no grid point "
                f"inside) at some robot positions; make the box at least {resolution:g} m thick or the grid finer"
            )
    return lines


def link_collisions(
    force: torch.Tensor,
    threshold: float,
    is_foot: torch.Tensor,
    feet_support_is_ground: bool = True,
    magnitude: torch.Tensor | None = None,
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
        magnitude: ``|force|`` per link if the caller has it already. Shape: (n, links).

    Returns:
        Shape: (n, links), boolean.
    """
    hit = (torch.norm(force, dim=-1) if magnitude is None else magnitude) > threshold
    if feet_support_is_ground:
        pushed_sideways = torch.norm(force[..., :2], dim=-1) > force[..., 2].abs()
        hit = hit & (pushed_sideways | ~is_foot)  # a foot counts only when not mostly supported
    return hit
