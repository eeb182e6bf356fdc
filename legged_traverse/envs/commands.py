"""Velocity / heading commands: sampling and the heading-to-yaw-rate law (pure functions)."""

from __future__ import annotations

import torch

from legged_traverse.utils.math import wrap_to_pi


def uniform(lo: float, hi: float, n: int, device) -> torch.Tensor:
    """Shape: (n,). Samples U(lo, hi)."""
    return lo + (hi - lo) * torch.rand(n, device=device)


def sample_commands(ranges, n: int, small_threshold: float, device) -> torch.Tensor:
    """Draw n commands [v_x, v_y, ω_z, heading]; planar speeds below ``small_threshold`` become 0 (stand still).

    Shape: (n, 4).
    """
    cmd = torch.stack(
        [
            uniform(*ranges.lin_vel_x, n, device),
            uniform(*ranges.lin_vel_y, n, device),
            uniform(*ranges.ang_vel_yaw, n, device),
            uniform(*ranges.heading, n, device),
        ],
        dim=1,
    )
    small = torch.norm(cmd[:, :2], dim=1) < small_threshold
    cmd[:, :2] = torch.where(small.unsqueeze(1), 0.0, cmd[:, :2])  # not cmd[small] = 0: a mask index syncs the host
    return cmd


def heading_to_yaw_rate(heading: torch.Tensor, yaw: torch.Tensor, stiffness: float, limits) -> torch.Tensor:
    """ω_cmd = clip(k · wrap(heading − yaw), ω_min, ω_max). Shape: (n,)."""
    return torch.clip(stiffness * wrap_to_pi(heading - yaw), limits[0], limits[1])


def validate_ranges(ranges) -> None:
    """Raise ValueError for a range whose low end exceeds its high end."""
    for name in ("lin_vel_x", "lin_vel_y", "ang_vel_yaw", "heading"):
        lo, hi = getattr(ranges, name)
        if lo > hi:
            raise ValueError(f"commands.ranges.{name} = [{lo}, {hi}] is reversed (low > high)")
