"""What the models compute inside, step by step over an evaluation rollout.

That is the collision estimate ĉ_t, the teacher's collision-domain latent p_t and the student's imagined latent p̂_t.

The models of ``rsl_ext/models`` are read through their submodules, unchanged: ĉ_t is the ``collision_estimator``
on the normalised history (as both ``TeacherModel`` and ``StudentModel`` compute it), p_t the teacher's
``domain_encoder`` of the collision domain h_t, and p̂_t the student's own ``aux["domain_estimate"]`` of the step it
just acted on.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable

import torch

from legged_traverse.eval.episodes import FirstEpisodes
from legged_traverse.eval.loading import episode_steps, load_env_and_runner
from legged_traverse.eval.protocol import EvalProtocol
from legged_traverse.eval.rollout import policy_steps


class StepTap:
    """An inference policy that hands each observation it acts on to ``on_obs`` after acting.

    Its memory resets as the wrapped policy's does.
    """

    def __init__(self, policy, on_obs: Callable) -> None:
        self.policy = policy
        self.on_obs = on_obs
        self.is_recurrent = bool(getattr(policy, "is_recurrent", False))

    def reset(self, dones: torch.Tensor | None = None) -> None:
        """Reset the wrapped policy's memory (of the ``dones`` envs, all when None)."""
        self.policy.reset(dones)

    def __call__(self, obs):
        """Act with the wrapped policy, then hand ``obs`` to ``on_obs``; returns the actions."""
        actions = self.policy(obs)
        self.on_obs(obs)
        return actions


@torch.inference_mode()
def first_episode_taps(env, policy, steps: int, on_step: Callable) -> FirstEpisodes:
    """Roll out ``steps`` steps, calling ``on_step(obs, alive)`` for every observation acted on.

    ``alive`` marks the envs whose state is still their first episode's.

    Returns:
        The first episodes' outcome.
    """
    episodes = FirstEpisodes(env)
    state = {"alive": episodes.alive.clone()}
    tap = StepTap(policy, lambda obs: on_step(obs, state["alive"]))
    for _, _, dones, extras in policy_steps(env, tap, steps):
        state["alive"] = episodes.update(dones, extras)
    return episodes


def load_models(protocol: EvalProtocol, env_cfg, train_cfg):
    """Make the env and load the protocol's checkpoint.

    The teacher is a distillation runner's (a student's checkpoint holds it); a teacher's own run has none. rsl-rl's
    loading prints go to stderr.

    Returns:
        (env, actor model, teacher model or None, checkpoint path, episode steps).
    """
    with contextlib.redirect_stdout(sys.stderr):
        env, runner, path, device = load_env_and_runner(protocol, env_cfg, train_cfg)
        actor = runner.get_inference_policy(device=device)
    teacher = getattr(runner.alg, "teacher", None)
    if teacher is not None:
        teacher.eval()
    return env, actor, teacher, path, episode_steps(protocol.episode_s, env.policy_dt)


def collision_logits(model, obs) -> torch.Tensor:
    """The logits of ĉ_t per link, (envs, links), from ``model``'s collision estimator on the normalised history.

    Raises:
        ValueError: a model without a collision estimator.
    """
    if not hasattr(model, "collision_estimator"):
        raise ValueError(f"{type(model).__name__} has no collision estimator")
    history = obs[model.obs_groups[1]]
    steps = history.reshape(history.shape[0], model.history_steps, model.proprio_dim)
    return model.collision_estimator(model.obs_normalizer(steps))


def domain_latent(teacher, obs) -> torch.Tensor:
    """The teacher's p_t: its collision-domain encoder of the observed collision domain h_t, (envs, latent)."""
    return teacher.domain_encoder(obs[teacher.obs_groups[3]])


def imagined_latent(student) -> torch.Tensor:
    """The student's p̂_t of the observation it acted on last (its hybrid imagination model's output).

    Raises:
        ValueError: a model without an imagined latent.
    """
    if "domain_estimate" not in getattr(student, "aux", {}):
        raise ValueError(f"{type(student).__name__} has no imagined latent: is it a StudentModel?")
    return student.aux["domain_estimate"]


def history_length(train_cfg: dict) -> int:
    """Steps of history the collision estimator reads, from a run's train config.

    The actor's or student's ``collision_steps``, else its teacher's; TeacherModel's default 10 when the config names
    none.
    """
    for part in ("actor", "student", "teacher"):
        steps = (train_cfg.get(part) or {}).get("collision_steps")
        if steps is not None:
            return int(steps)
    return 10
