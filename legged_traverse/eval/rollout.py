"""Stepping an env under a policy, and the velocity-tracking summary of ``play``."""

from __future__ import annotations

import torch


def policy_steps(env, policy, steps: int):
    """Step ``env`` under ``policy`` ``steps`` times, yielding ``(t, rewards, dones, extras)`` after each step.

    A recurrent policy's memory resets with its env. Iterate it under ``torch.inference_mode()``.
    """
    obs = env.get_observations()
    recurrent = getattr(policy, "is_recurrent", False)
    if recurrent:
        policy.reset()
    for t in range(steps):
        obs, rew, dones, extras = env.step(policy(obs))
        if recurrent:
            policy.reset(dones)  # the hidden state resets with the env
        yield t, rew, dones, extras


@torch.inference_mode()
def rollout(env, policy, steps: int, recorder=None) -> dict:
    """Roll ``policy`` out for ``steps`` env steps and summarise velocity tracking.

    Returns:
        ``lin_vel_error``: mean |v_xy − v_cmd,xy| [m/s] over all envs and steps (commanded v in the task's range),
        ``mean_reward_per_step``, ``terminations`` (non-time-out resets), ``nonfinite_resets``.
    """
    err_sum, rew_sum, terms = 0.0, 0.0, 0
    for t, rew, dones, extras in policy_steps(env, policy, steps):
        err_sum += float(extras["log"]["/metrics/lin_vel_error"])
        rew_sum += float(rew.mean())
        terms += int((dones & ~extras["time_outs"]).sum())
        if recorder is not None:
            recorder.log_step(env, t)
    return {
        "lin_vel_error": err_sum / steps,
        "mean_reward_per_step": rew_sum / steps,
        "terminations": terms,
        "nonfinite_resets": int(env.nonfinite_total),
    }
