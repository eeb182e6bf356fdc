"""The open-ground speed sweep: each commanded forward speed against the forward speed the policy achieves.

All commands run in one env batch: env ``i`` is held at ``speeds[i % len(speeds)]`` for its whole first episode
(heading 0, no sideways or turning command). The obstacle is put far out of reach, the lane rule is off (there is
nothing to go around, and a sideways drift is no fall), and as in every evaluation there is no noise, no push and
no curriculum. The achieved speed of an env is its base's world-frame x displacement over the time after the settle
time; it is averaged over the envs of a command that did not fall.
"""

from __future__ import annotations

import torch

from legged_traverse.eval.episodes import FirstEpisodes
from legged_traverse.eval.loading import evaluation_cfgs, load_env_and_policy
from legged_traverse.eval.protocol import EvalProtocol
from legged_traverse.eval.rollout import policy_steps
from legged_traverse.utils.declared_ranges import RANGES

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
        ``achieved_std``, ``error`` (achieved − commanded), ``fall_rate`` and ``envs``; ``max_abs_error`` over the
        commands (None if every env fell).
    """
    if not 0 <= settle_steps < steps:
        raise ValueError(f"settle_steps must be in [0, {steps}), got {settle_steps}")
    index = hold_commands(env, speeds)
    episodes = FirstEpisodes(env)
    x_settled = env.base_pos[:, 0].clone()
    for t, _, dones, extras in policy_steps(env, policy, steps):
        episodes.update(dones, extras)
        if t + 1 == settle_steps:
            x_settled = env.base_pos[:, 0].clone()
    speed = (env.base_pos[:, 0] - x_settled) / ((steps - settle_steps) * env.policy_dt)
    rows = [_row(v, speed[(index == k) & ~episodes.fell], episodes.fell[index == k]) for k, v in enumerate(speeds)]
    errors = [abs(r["error"]) for r in rows if r["error"] is not None]
    return {"sweep": rows, "max_abs_error": round(max(errors), 4) if errors else None}


def _row(commanded: float, achieved: torch.Tensor, fell: torch.Tensor) -> dict:
    """One command's line: ``achieved`` holds the speeds of its envs that did not fall, ``fell`` one flag per env."""
    mean = float(achieved.mean()) if len(achieved) else None
    return {
        "commanded": commanded,
        "achieved": round(mean, 4) if mean is not None else None,
        "achieved_std": round(float(achieved.std(correction=0)), 4) if len(achieved) else None,
        "error": round(mean - commanded, 4) if mean is not None else None,
        "fall_rate": round(float(fell.float().mean()), 4),
        "envs": len(fell),
    }
