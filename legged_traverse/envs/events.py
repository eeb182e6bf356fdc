"""Domain randomisation and pushes: draws per env, written into the batched model fields in place.

Pushes run on per-env timers (one countdown per env, drawn at its reset), so the envs are not all pushed in the same
step.

The draws are kept by the env (``dr_*`` buffers) and exposed as the ``privileged`` observation group.
"""

from __future__ import annotations

import torch

from legged_traverse.envs.commands import uniform


def check_range(name: str, r, low_bound: float | None = None) -> None:
    """Raise ValueError for a reversed range or one below a physical bound."""
    lo, hi = float(r[0]), float(r[1])
    if lo > hi:
        raise ValueError(f"domain_rand.{name} = [{lo}, {hi}] is reversed (low > high)")
    if low_bound is not None and lo < low_bound:
        raise ValueError(f"domain_rand.{name} = [{lo}, {hi}] goes below {low_bound}")


def draw_physics(dr, n: int, num_actions: int, device) -> dict[str, torch.Tensor]:
    """Sample friction (n,), added base mass (n,), CoM displacement (n, 3) and motor strength (n, num_actions).

    Disabled randomisations give the nominal value (friction 1 x nominal, 0 kg, 0 m, strength 1).
    """
    ones, zeros = torch.ones(n, device=device), torch.zeros(n, device=device)
    friction = uniform(*dr.friction_range, n, device) if dr.randomize_friction else ones
    mass = uniform(*dr.added_mass_range, n, device) if dr.randomize_base_mass else zeros
    if dr.randomize_com:
        lo, hi = dr.com_displacement_range
        com = lo + (hi - lo) * torch.rand(n, 3, device=device)
    else:
        com = torch.zeros(n, 3, device=device)
    if dr.randomize_motor_strength:
        lo, hi = dr.motor_strength_range
        strength = lo + (hi - lo) * torch.rand(n, num_actions, device=device)
    else:
        strength = torch.ones(n, num_actions, device=device)
    return {"friction": friction, "added_mass": mass, "com_displacement": com, "motor_strength": strength}


def draw_push_countdown(interval: int, n: int, device) -> torch.Tensor:
    """Policy steps to each env's first push, uniform over 1..``interval``. Shape: (n,), long."""
    return torch.randint(1, interval + 1, (n,), device=device)


def advance_push_timers(countdown: torch.Tensor, interval: int) -> tuple[torch.Tensor, torch.Tensor]:
    """One policy step of the per-env push timers: ``(new countdown, envs pushed now)``, each of shape (n,).

    A pushed env's timer starts again at ``interval``.
    """
    left = countdown - 1
    due = left <= 0
    return torch.where(due, torch.full_like(left, interval), left), due


def push_velocity(n: int, max_push_vel_xy: float, device) -> torch.Tensor:
    """Planar base velocity kicks. Shape: (n, 2)."""
    return (2.0 * torch.rand(n, 2, device=device) - 1.0) * max_push_vel_xy
