"""Reward terms of the traverse task (paper Table III) that :mod:`legged_traverse.envs.rewards` does not have.

Importing this module registers the terms below with the shared :data:`~legged_traverse.envs.rewards.REWARDS`
registry (via the same ``@reward`` decorator; a name taken is refused), so a config group ``rewards.<name>`` can
use them: its ``weight`` and its parameters. The
Table III terms that already exist there (``lin_vel_z``, ``ang_vel_xy``, ``dof_acc``, ``torques``,
``dof_pos_limits``, …) are not redefined.

Like every reward term, each function is pure: it reads the state ``s`` (the env, or a namespace in tests), its
keyword parameters and ``s.cfg.commands.small_command_threshold`` (what counts as a standing command, shared with the
command sampler) and returns a fresh tensor of shape (num_envs,). Penalties
are returned positive; the sign lives in the config weight (e.g. Table III's −0.5 for Hip Position).

State read here, beyond that of the base terms:
    ``base_yaw`` (n,) the heading of ``base_quat`` [rad]; ``hip_dofs`` the 4 hip joints in the order FL, FR, RL,
    RR (``hip_dof_idx`` as a slice where evenly spaced, else a LongTensor);
    ``collision_labels`` (n, links) bool; ``last_torques`` (n, 12); ``feet_force`` (n, 4, 3) world-frame total
    contact force per foot; ``goal_crossed`` (n,) bool, the base crossed its obstacle's goal line this step;
    ``reset_buf`` / ``time_out_buf`` (n,) bool, the episode ends this step / by its time limit;
    ``heading_speed`` (n,) the base speed along the commanded heading (:func:`heading_speed`, which the env keeps once
    per step for the two terms that read it); ``course`` the obstacle course (``cfg.start_x``, each env's ``goal_x``).

Parameters (``rewards.<term>.<parameter>``): ``goal_velocity.k_positive`` / ``k_negative`` (paper: 1, −3),
``yaw_tracking.k`` (4), ``hip_position.guide_weight`` / ``natural_weight`` (W1 = W2 = 0.5).
"""

from __future__ import annotations

import torch

from legged_traverse.envs.rewards import orientation, reward, termination

__all__ = [
    "action_rate_norm",
    "collision_links",
    "delta_torques",
    "dof_error",
    "feet_stumble",
    "goal_reached",
    "goal_velocity",
    "heading_speed",
    "hip_position",
    "lean_away_from_obstacle",
    "overspeed",
    "wall_penetration",
    "yaw_tracking",
]

FEET_STUMBLE_RATIO = 4.0  # Table III: |F_hor| > 4 |F_ver|


# --------------------------------------------------------------------------- task
def heading_speed(s) -> torch.Tensor:
    """``p = v · cos(θ_cmd − θ_yaw)``: the forward base speed projected onto the commanded heading. Shape: (n,).

    The env keeps it as ``s.heading_speed`` at every step, after the commands of the step are drawn.
    """
    return s.base_lin_vel[:, 0] * torch.cos(s.commands[:, 3] - s.base_yaw)


def _speed_along_heading(s) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """The commanded speed, the base speed along the commanded heading and whether the command is to walk.

    Returns:
        ``(v_cmd, p, moving)``: the commanded speed, ``s.heading_speed`` (:func:`heading_speed`), and whether the
        command is to walk (at least ``cfg.commands.small_command_threshold``). Each shape: (n,).
    """
    v_cmd = s.commands[:, 0]
    return v_cmd, s.heading_speed, v_cmd >= s.cfg.commands.small_command_threshold


@reward
def goal_velocity(s, k_positive: float, k_negative: float) -> torch.Tensor:
    """Linear-velocity tracking with a heading constraint (paper eq. 4–5).

    ``p = v · cos(θ_cmd − θ_yaw)`` is the forward base speed ``v = base_lin_vel[:, 0]`` projected onto the
    commanded heading ``θ_cmd = commands[:, 3]`` (``θ_yaw = base_yaw``, the base heading), and

        r = L · |min(p, v_cmd) / v_cmd|,   L = k_positive if p > 0, k_negative if p < 0, 0 if p == 0,

    with ``v_cmd = commands[:, 0]``. The reward is capped at ``K_positive`` (1 in the paper) at and above the
    commanded speed and is a penalty ``K_negative · |p| / v_cmd`` (K_negative = −3) when moving backwards along the
    heading, which discourages the "bounce back and run at it again" policy the paper describes.

    Standing commands: where ``v_cmd`` is below ``cfg.commands.small_command_threshold`` (the command is to
    stand) the term is 0 — eq. 4 is undefined at ``v_cmd = 0`` and is not evaluated there (no division by ~0).
    The formula assumes a forward command (``v_cmd > 0``, as in the traverse task's ``lin_vel_x`` range), so
    negative ``v_cmd`` counts as standing too. The lateral command and lateral velocity are ignored.
    """
    v_cmd, p, moving = _speed_along_heading(s)
    safe_cmd = v_cmd.clamp(min=max(float(s.cfg.commands.small_command_threshold), 1e-6))  # v_cmd where moving
    # L · |min(p, v_cmd) / v_cmd| as one signed product: the ratio is negative exactly where p < 0, and 0 at p = 0
    gain = torch.full_like(p, -k_negative).masked_fill_(p > 0, k_positive)
    return gain * (torch.minimum(p, safe_cmd) / safe_cmd) * moving


@reward
def overspeed(s) -> torch.Tensor:
    """``max(p - v_cmd, 0)²``, ``p`` the forward speed along the commanded heading as in :func:`goal_velocity`.

    Not in Table III. The goal-velocity reward is capped at the commanded speed and nothing else minds a faster gait,
    so a policy trained on it alone runs at ~1.6 m/s whatever it is told; this term makes the command an upper bound
    too. Zero for standing commands.
    """
    v_cmd, p, moving = _speed_along_heading(s)
    return torch.square(torch.clamp(p - v_cmd, min=0.0)) * moving


@reward
def goal_reached(s) -> torch.Tensor:
    """1 on the one step of an episode where the base first crosses its obstacle's goal line (``goal_crossed``).

    Not paid if that step ends the episode as a failure (``reset_buf`` and not ``time_out_buf``): as in ``evaluate``, a
    crossing while falling is no success, and a lunge over the line must not cancel the fall penalty.

    Not in Table III. Getting over an obstacle pays, on its own, only the goal-velocity reward of walking on
    afterwards, while the risk of trying (collisions, the fall penalty) comes first; a one-off bonus for the crossing
    weighs against that (docs/experiments/2026-12-14_highland.md). Scale 0 by default.
    """
    return s.goal_crossed.float() * (1.0 - termination(s))


@reward
def yaw_tracking(s, k: float) -> torch.Tensor:
    """Yaw-rate tracking, Table III "Yaw Angular Velocity": ``exp(−k · |ω_cmd − ω_z|)``."""
    err = torch.abs(s.commands[:, 2] - s.base_ang_vel[:, 2])
    return torch.exp(-k * err)


@reward
def hip_position(s, guide_weight: float, natural_weight: float) -> torch.Tensor:
    """Hip position penalty (paper eq. 6): ``W1 · r_GuidePos + W2 · r_NaturalPos``, returned positive.

    With the hip angles ``q`` of FL, FR, RL, RR (``dof_pos[:, hip_dof_idx]``):

    * GuidePos = (q_FL + q_FR)² + (q_RL + q_RR)² + (q_FL − q_RL)² + (q_FR − q_RR)²: the left and right hips of each
      axle should sum to zero (mirror-symmetric abduction) and front and rear hips of each side should agree, so
      the legs stay perpendicular to the ground while still allowing sidestepping. It does not pull the hips to
      any particular angle (at the Go2 default, +0.1 left / −0.1 right, it is 0).
    * NaturalPos = Σ over the 4 hips (q_default − q)². Eq. 6 writes ``|q_dof^default − q_dof|²`` without saying
      which joints; since the term is "Hip Position", it is taken over the hip joints only here. Deviation of
      all 12 joints is the separate ``dof_error`` term.

    W1 = ``guide_weight``, W2 = ``natural_weight`` (both 0.5 in the paper); the config weight
    carries Table III's −0.5.
    """
    q = s.dof_pos[:, s.hip_dofs]  # FL, FR, RL, RR (hip_dof_idx; a view where evenly spaced)
    # sums across each axle (FL + FR, RL + RR), differences along each side (FL - RL, FR - RR), and the deviation
    # from the default pose, squared and summed in one kernel: (n, 2), GuidePos and NaturalPos
    parts = torch.cat([q[:, 0::2] + q[:, 1::2], q[:, 0:2] - q[:, 2:4], q - s.default_dof_pos[:, s.hip_dofs]], dim=1)
    guide_natural = torch.square(parts).unflatten(1, (2, 4)).sum(dim=2)
    return torch.add(guide_weight * guide_natural[:, 0], guide_natural[:, 1], alpha=natural_weight)


@reward
def collision_links(s) -> torch.Tensor:
    """Number of links in collision with obstacles (``collision_labels``, the c_t of the collision estimator).

    This stands for the paper's ``r_collision = F_collision`` (eq. 7, the forces on each link): a count rather
    than newtons keeps Table III's weight −10 on a sane scale (a hard knock can reach hundreds of newtons).
    """
    return s.collision_labels.float().sum(dim=1)


@reward
def wall_penetration(s) -> torch.Tensor:
    """``wall_penetration_depth`` (n,): how deep [m] the links reach into penetrable walls.

    The summed depth by which spheres around the link bodies reach into the boxes of envs whose walls are penetrable
    now (the penetrable-wall stage, ``cfg.obstacles.penetrable``); 0 where the walls are solid, whose contacts are the
    collision terms' business instead.
    """
    return s.wall_penetration_depth.clone()


@reward
def lean_away_from_obstacle(s, margin: float) -> torch.Tensor:
    """Squared base tilt away from the obstacle: more than ``margin`` [m] before its front edge or past its goal line.

    The tilt is legged_gym's ``orientation``, the horizontal part of gravity in the base frame; 0 in between. Not in
    Table III. A blind teacher learns to lean all the time (the speed sweep's ``roll_deg``: 15-19 deg on open
    ground for the fine-tune 8544), ready for a crack it cannot see; the paper's robot rolls after its hips touch the
    walls. Near and inside the obstacle the term is silent, so a tilt that the contacts call for costs nothing.
    """
    x = s.base_pos[:, 0]
    away = (x < s.course.cfg.start_x - margin) | (x > s.course.goal_x)
    return orientation(s) * away


# --------------------------------------------------------------------------- regularisation
@reward
def delta_torques(s) -> torch.Tensor:
    """Σ (τ_t − τ_{t−1})² over the joints."""
    return torch.sum(torch.square(s.torques - s.last_torques), dim=1)


@reward
def action_rate_norm(s) -> torch.Tensor:
    """sqrt(Σ (a_t − a_{t−1})²): Table III's action rate uses the Euclidean norm (``action_rate`` is the square)."""
    return torch.linalg.vector_norm(s.actions - s.last_actions, dim=1)


@reward
def dof_error(s) -> torch.Tensor:
    """Σ (q − q_default)² over all joints."""
    return torch.sum(torch.square(s.dof_pos - s.default_dof_pos), dim=1)


@reward
def feet_stumble(s) -> torch.Tensor:
    """1 if any foot's horizontal contact force exceeds 4 × its vertical force (pushing against a riser), else 0.

    ``feet_force`` is the world-frame total contact force on each foot; a foot with no contact (zero force) does
    not count.
    """
    f = s.feet_force
    horizontal = torch.linalg.vector_norm(f[..., :2], dim=-1)
    vertical = torch.abs(f[..., 2])
    return torch.any(horizontal > FEET_STUMBLE_RATIO * vertical, dim=1).float()
