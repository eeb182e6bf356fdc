"""The open-ground speed sweep: each commanded forward speed against the forward speed the policy achieves.

All commands run in one env batch: env ``i`` is held at ``speeds[i % len(speeds)]`` for its whole first episode
(heading 0, no sideways or turning command). The obstacle is put far out of reach, the lane rule is off (there is
nothing to go around, and a sideways drift is no fall), and as in every evaluation there is no noise, no push and
no curriculum. The achieved speed of an env is its base's world-frame x displacement over the time after the settle
time; it is averaged over the envs of a command that did not fall. Over the same time the sweep also reads how the
robot walks where nothing is in its way: its mean base roll (a policy that leans all the time, e.g. to be ready for a
crack it cannot see, shows it here) and its mean heading error (the command is heading 0).
"""

from __future__ import annotations

import torch

from legged_traverse.eval.episodes import FirstEpisodes
from legged_traverse.eval.loading import evaluation_cfgs, load_env_and_policy
from legged_traverse.eval.protocol import EvalProtocol
from legged_traverse.eval.rollout import policy_steps
from legged_traverse.utils.declared_ranges import RANGES
from legged_traverse.utils.math import roll_from_gravity

DEFAULT_SPEEDS = (0.2, 0.4, 0.6, 0.8, 1.0)  # [m/s]
FAR_AHEAD_X = 100.0  # [m] the obstacle's front edge: far beyond any episode's reach


def parse_speeds(text: str) -> list[float]:
    """``"0.2,0.5"`` -> [0.2, 0.5]; raises ValueError for an empty list, a non-number or a speed outside its range."""
    try:
        speeds = [float(s) for s in text.split(",") if s.strip()]
    except ValueError:
        raise ValueError(f"--speeds {text!r}: expected comma-separated numbers, e.g. 0.2,0.5") from None
    if not speeds:
        raise ValueError(f"--speeds {text!r}: expected at least one speed")
    RANGES.check("--speeds", speeds)  # NaN, inf, negative, beyond the Go2
    return speeds


def open_ground(env_cfg) -> None:
    """A ``configure`` for ``evaluation_cfgs``: the obstacle out of reach, no lane, heading 0."""
    env_cfg.obstacles.start_x = FAR_AHEAD_X
    env_cfg.terminations.lane = None
    env_cfg.commands.ranges.heading = [0.0, 0.0]


def sweep_cfgs(protocol: EvalProtocol, speeds: list[float], settle_s: float):
    """The configs of a sweep over ``speeds`` (envs split over them) for ``protocol.episode_s``, settling ``settle_s``.

    Raises:
        ValueError: fewer envs than speeds, or a settle time outside [0, episode_s).
    """
    env_cfg, train_cfg = evaluation_cfgs(protocol, open_ground)
    if env_cfg.env.num_envs < len(speeds):
        raise ValueError(f"--num_envs {env_cfg.env.num_envs} is fewer than the {len(speeds)} speeds to sweep")
    if not 0.0 <= settle_s < protocol.episode_s:
        raise ValueError(f"--settle_s must be in [0, --episode_s) = [0, {protocol.episode_s}), got {settle_s}")
    return env_cfg, train_cfg


def evaluate_speed_sweep(
    protocol: EvalProtocol, speeds: list[float] | tuple[float, ...] = DEFAULT_SPEEDS, settle_s: float = 2.0
) -> dict:
    """Load the protocol's policy and sweep ``speeds`` on open ground, measuring after ``settle_s`` seconds.

    The protocol's ``speed`` and ``ranges`` play no part (each env holds its own command; there is no obstacle).

    Returns:
        ``checkpoint``, ``num_envs``, ``episode_s``, ``settle_s``, ``seed`` and :func:`speed_sweep`'s ``sweep`` and
        ``max_abs_error``.
    """
    speeds = list(speeds)
    env_cfg, train_cfg = sweep_cfgs(protocol, speeds, settle_s)
    env, policy, path, steps = load_env_and_policy(protocol, env_cfg, train_cfg)
    return {
        "checkpoint": path,
        "num_envs": env.num_envs,
        "episode_s": protocol.episode_s,
        "settle_s": settle_s,
        "seed": train_cfg.seed,
        **speed_sweep(env, policy, steps, speeds, settle_steps=round(settle_s / env.policy_dt)),
    }


def hold_commands(env, speeds: list[float]) -> torch.Tensor:
    """Write each env's forward command, ``speeds[i % len(speeds)]``, heading 0; returns each env's speed index.

    The commands stay put for the first episode only if ``commands.resampling_time`` is beyond it (as
    ``evaluation_cfgs`` sets it). The observation of the first step was computed before: it still holds the command
    drawn at the reset, one step (well inside the settle time).
    """
    index = torch.arange(env.num_envs, device=env.device) % len(speeds)
    env.commands[:] = 0.0
    env.commands[:, 0] = torch.tensor(speeds, device=env.device, dtype=env.commands.dtype)[index]
    return index


@torch.inference_mode()
def speed_sweep(env, policy, steps: int, speeds: list[float], settle_steps: int) -> dict:
    """Roll out one episode per env at held commands; per command, the forward speed achieved after ``settle_steps``.

    Returns:
        ``sweep``: per command ``commanded``, ``achieved`` (mean over the envs that did not fall; None if all fell),
        ``achieved_std``, ``error`` (achieved − commanded), ``roll_deg`` (mean base roll [deg] over the measured
        time, positive for the left side up), ``heading_error_deg`` (mean |heading| [deg], the command being 0),
        ``fall_rate`` and ``envs``; over the commands ``max_abs_error``, ``max_abs_roll_deg`` and
        ``max_heading_error_deg`` (None if every env fell).
    """
    if not 0 <= settle_steps < steps:
        raise ValueError(f"settle_steps must be in [0, {steps}), got {settle_steps}")
    index = hold_commands(env, speeds)
    episodes = FirstEpisodes(env)
    x_settled = env.base_pos[:, 0].clone()
    roll_sum = torch.zeros(env.num_envs, device=env.device)
    heading_error_sum = torch.zeros(env.num_envs, device=env.device)
    for t, _, dones, extras in policy_steps(env, policy, steps):
        episodes.update(dones, extras)
        if t + 1 == settle_steps:
            x_settled = env.base_pos[:, 0].clone()
        if t + 1 > settle_steps:
            roll_sum += roll_from_gravity(env.projected_gravity)
            heading_error_sum += env.base_yaw.abs()  # atan2 of the heading: in [-pi, pi], the command 0
    measured = steps - settle_steps
    speed = (env.base_pos[:, 0] - x_settled) / (measured * env.policy_dt)
    posture = {"roll": torch.rad2deg(roll_sum / measured), "heading_error": torch.rad2deg(heading_error_sum / measured)}
    rows = []
    for k, v in enumerate(speeds):
        walked = (index == k) & ~episodes.fell
        rows.append(_row(v, speed[walked], {n: x[walked] for n, x in posture.items()}, episodes.fell[index == k]))
    return {
        "sweep": rows,
        "max_abs_error": _largest(rows, "error"),
        "max_abs_roll_deg": _largest(rows, "roll_deg"),
        "max_heading_error_deg": _largest(rows, "heading_error_deg"),
    }


def _row(commanded: float, achieved: torch.Tensor, posture: dict, fell: torch.Tensor) -> dict:
    """One command's line, from the values of its envs that did not fall and one fall flag per env.

    ``achieved`` holds their speeds [m/s], ``posture`` their ``roll`` and ``heading_error`` [deg].
    """
    walked = len(achieved) > 0
    mean = float(achieved.mean()) if walked else None
    return {
        "commanded": commanded,
        "achieved": round(mean, 4) if walked else None,
        "achieved_std": round(float(achieved.std(correction=0)), 4) if walked else None,
        "error": round(mean - commanded, 4) if walked else None,
        "roll_deg": round(float(posture["roll"].mean()), 2) if walked else None,
        "heading_error_deg": round(float(posture["heading_error"].mean()), 2) if walked else None,
        "fall_rate": round(float(fell.float().mean()), 4),
        "envs": len(fell),
    }


def _largest(rows: list[dict], field: str) -> float | None:
    """The largest |``field``| over the rows that have it (None if none has: every env fell)."""
    values = [abs(r[field]) for r in rows if r[field] is not None]
    return round(max(values), 4) if values else None
