"""Reward terms: each a pure function of the env state, registered under the name used in the config.

A term reads the env's state buffers (``base_lin_vel``, ``dof_pos``, ``commands``, …) and its own keyword
parameters; it never mutates state (state such as air time is updated once per step by the env). Its config is the
group ``rewards.<name>``: its ``weight`` (the term is multiplied by ``weight * dt``; 0, or ``None`` for the group,
turns it off) and its parameters (e.g. ``rewards.tracking_lin_vel.sigma``), bound once at start-up
(:func:`resolve_reward_terms`). An unknown name, or a parameter missing or unknown, is an error there.

Every function takes ``s`` (anything with the attributes it reads — the env, or a namespace in tests) and its
parameters, and returns a tensor of shape (num_envs,).
"""

from __future__ import annotations

from typing import Any, Callable

import torch

from legged_traverse.envs.terms import TermRegistry

RewardFn = Callable[..., torch.Tensor]
REWARDS: TermRegistry = TermRegistry("reward", settings=("weight",))
reward = REWARDS.register  # ``@reward``: register the function as the reward term of its name
REWARD_SETTINGS = ("only_positive_rewards", "soft_dof_pos_limit")  # the group's own settings; the rest are terms


def reward_terms(rewards: dict[str, Any]) -> dict[str, dict | None]:
    """The term groups of the ``rewards`` config group (as a dict): every entry but :data:`REWARD_SETTINGS`."""
    return {name: value for name, value in rewards.items() if name not in REWARD_SETTINGS}


def resolve_reward_terms(rewards: dict[str, Any], dt: float) -> dict[str, tuple[Callable, float]]:
    """Map each term that is on to (term with its parameters bound, weight * dt), in the config's order.

    A term of weight 0 is off like one set to ``None``: its parameters are not bound (it may lack them).

    Args:
        rewards: The ``rewards`` group as a dict: its settings and one group per term (``None``: off).
        dt: The policy step [s].

    Raises:
        KeyError: an unknown term, a term without a weight, or parameters missing or unknown.
        ValueError: a term whose config is not a group.
    """
    terms = reward_terms(rewards)
    if {"scales", "params"} & set(terms):  # a config class written for the layout before one group per term
        old = "rewards.scales / rewards.params: each reward is now its own group, rewards.<name>"
        raise KeyError(f"{old}, holding its weight and its parameters (docs/guides/tasks_and_policies.md)")
    REWARDS.lookup(terms, "rewards")
    on = {}
    for name, cfg in terms.items():
        if cfg is None:
            continue
        if not isinstance(cfg, dict):
            raise ValueError(f"rewards.{name} = {cfg!r}: a reward term's config is a group of its weight and params")
        if "weight" not in cfg:
            raise KeyError(f"rewards.{name}: missing 'weight' (0 keeps the term off)")
        if float(cfg["weight"]) != 0.0:
            on[name] = cfg
    return {name: (b.fn, float(b.settings["weight"]) * dt) for name, b in REWARDS.resolve(on, "rewards").items()}


def format_reward_table(terms: dict[str, tuple[RewardFn, float]], dt: float) -> str:
    """The resolved reward table printed at start-up."""
    lines = [f"{'reward term':<24}{'weight':>12}{'weight*dt':>14}"]
    for name, (_, scaled) in terms.items():
        lines.append(f"{name:<24}{scaled / dt:>12.4g}{scaled:>14.4g}")
    return "\n".join(lines)


# --------------------------------------------------------------------------- task
@reward
def tracking_lin_vel(s, sigma: float) -> torch.Tensor:
    """exp(-|v_xy - v_cmd|² / σ) in the base frame, σ = ``sigma``."""
    err = torch.sum(torch.square(s.commands[:, :2] - s.base_lin_vel[:, :2]), dim=1)
    return torch.exp(-err / sigma)


@reward
def tracking_ang_vel(s, sigma: float) -> torch.Tensor:
    """exp(-(ω_z - ω_cmd)² / σ), σ = ``sigma``."""
    err = torch.square(s.commands[:, 2] - s.base_ang_vel[:, 2])
    return torch.exp(-err / sigma)


@reward
def feet_air_time(s, target: float) -> torch.Tensor:
    """Σ (air time − ``target`` [s]) over feet touching down this step; zero when the command is to stand."""
    air = torch.sum((s.feet_air_time_at_touchdown - target) * s.feet_first_contact, dim=1)
    moving = torch.norm(s.commands[:, :2], dim=1) > s.cfg.commands.small_command_threshold
    return air * moving


@reward
def feet_clearance(s, target: float) -> torch.Tensor:
    """Σ over feet of max(target − z, 0)² · |v_xy|: a foot moving forward or sideways below the target height.

    ``z`` is the height of the foot centre above the floor (``feet_pos[..., 2]``, world frame), ``v_xy`` its horizontal
    speed (``feet_vel``), ``target`` [m] the height wanted. A foot in stance barely moves, so only
    swinging feet count, and a foot above the target (or up on an obstacle) costs nothing. Returned positive; zero when
    the command is to stand. Not in legged_gym's defaults (weight 0).
    """
    below = torch.clamp(target - s.feet_pos[..., 2], min=0.0)
    speed = torch.linalg.vector_norm(s.feet_vel[..., :2], dim=-1)
    moving = torch.norm(s.commands[:, :2], dim=1) > s.cfg.commands.small_command_threshold
    return torch.sum(torch.square(below) * speed, dim=1) * moving


# --------------------------------------------------------------------------- regularisation
@reward
def lin_vel_z(s) -> torch.Tensor:
    """Squared vertical base speed [m²/s²]."""
    return torch.square(s.base_lin_vel[:, 2])


@reward
def ang_vel_xy(s) -> torch.Tensor:
    """Squared roll and pitch rates of the base, summed [rad²/s²]."""
    return torch.sum(torch.square(s.base_ang_vel[:, :2]), dim=1)


@reward
def orientation(s) -> torch.Tensor:
    """Squared tilt: the horizontal part of gravity in the base frame."""
    return torch.sum(torch.square(s.projected_gravity[:, :2]), dim=1)


@reward
def base_height(s, target: float) -> torch.Tensor:
    """(z − ``target``)² of the base [m²]."""
    return torch.square(s.base_pos[:, 2] - target)


@reward
def torques(s) -> torch.Tensor:
    """Squared joint torques, summed [N²m²]."""
    return torch.sum(torch.square(s.torques), dim=1)


@reward
def dof_vel(s) -> torch.Tensor:
    """Squared joint speeds, summed [rad²/s²]."""
    return torch.sum(torch.square(s.dof_vel), dim=1)


@reward
def dof_acc(s) -> torch.Tensor:
    """Squared joint accelerations over one policy step, summed [rad²/s⁴]."""
    return torch.sum(torch.square((s.last_dof_vel - s.dof_vel) / s.policy_dt), dim=1)


@reward
def action_rate(s) -> torch.Tensor:
    """Squared change of the actions since the last policy step, summed."""
    return torch.sum(torch.square(s.last_actions - s.actions), dim=1)


@reward
def collision(s) -> torch.Tensor:
    """Number of penalised links (thighs, calves, …) in contact with force above the threshold."""
    return torch.sum((s.penalized_contact_force > s.cfg.asset.contact_force_threshold).float(), dim=1)


@reward
def collision_force(s, saturation: float) -> torch.Tensor:
    """Contact force on the penalised links, each link's share saturating at one.

    ``sum_i min(|F_i| / F_sat, 1)`` with ``F_sat = saturation`` [N].

    Table III's collision term is "the forces applied to each link" (eq. 7). In newtons it would outweigh every other
    term at the first knock; saturated at ``F_sat`` a hard contact costs as much as in legged_gym's count of links in
    contact, a graze of a few newtons a fraction of it.
    """
    return torch.clamp(s.penalized_contact_force / float(saturation), max=1.0).sum(dim=1)


@reward
def termination(s) -> torch.Tensor:
    """1 for a terminal (non-time-out) step."""
    return (s.reset_buf & ~s.time_out_buf).float()


@reward
def dof_pos_limits(s) -> torch.Tensor:
    """How far joints are past the soft limits [rad]."""
    inside = torch.clamp(s.dof_pos, s.dof_pos_soft_limits[:, 0], s.dof_pos_soft_limits[:, 1])
    return torch.sum(torch.abs(s.dof_pos - inside), dim=1)  # below the lower limit plus above the upper one


@reward
def stand_still(s) -> torch.Tensor:
    """Joint deviation from the default pose while commanded to stand."""
    still = torch.norm(s.commands[:, :2], dim=1) < s.cfg.commands.small_command_threshold
    return torch.sum(torch.abs(s.dof_pos - s.default_dof_pos), dim=1) * still
