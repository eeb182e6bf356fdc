"""Evaluation configs, and making an env with a trained policy loaded into it, under an :class:`EvalProtocol`.

Each function takes the protocol (:mod:`legged_traverse.eval.protocol`): the policy's task and run, the envs, seed,
speed, episode, device and settings; play builds one from its arguments too.
"""

from __future__ import annotations

import contextlib
import sys
from typing import TYPE_CHECKING

import legged_traverse
from legged_traverse.registry import task_registry
from legged_traverse.runner_factory import make_runner
from legged_traverse.tasks.protocols import ObstacleTaskCfg
from legged_traverse.utils.run_setup import default_device, seed_everything
from legged_traverse.utils.runs import resolve_checkpoint
from legged_traverse.utils.trained_physics import apply_trained_physics

if TYPE_CHECKING:
    from legged_traverse.eval.protocol import EvalProtocol


def configure_for_play(env_cfg) -> None:
    """Play and evaluation settings: no sensor noise, no pushes (the reset events, e.g. friction draws, stay on)."""
    env_cfg.observations.add_noise = False
    env_cfg.events.push = None


def evaluation_cfgs(protocol: EvalProtocol, configure=None):
    """The task's configs for one deterministic episode per env at ``protocol.speed`` for ``protocol.episode_s``.

    ``configure(env_cfg)``, when given, edits the obstacle settings after the evaluation defaults and before the
    env is made (e.g. one obstacle type at one value).

    Raises:
        ValueError: a task without obstacles, a value outside its declared range (``speed``, ``episode_s``, ...,
            checked by ``EvalProtocol.apply``), or an episode shorter than two policy steps.
    """
    env_cfg, train_cfg = task_registry.make_cfgs(protocol.task_name())
    protocol.apply(env_cfg, train_cfg)
    configure_for_play(env_cfg)
    if not isinstance(env_cfg, ObstacleTaskCfg):
        raise ValueError(f"task {protocol.task!r} has no obstacles to evaluate")
    check_episode_s(protocol.episode_s, env_cfg.sim.dt * env_cfg.control.decimation)
    evaluation_settings(env_cfg, protocol.speed, protocol.episode_s)
    if configure is not None:
        configure(env_cfg)
    return env_cfg, train_cfg


def evaluation_settings(env_cfg, speed: float, episode_s: float) -> None:
    """Edit an obstacle task's ``env_cfg`` (after :func:`configure_for_play`) into one evaluation episode per env.

    No curriculum, levels uniform over the whole range, no stall rule, a held forward command of ``speed`` [m/s] and
    episodes of ``episode_s`` [s]. The export states the same settings in ``policy.json``'s ``evaluation`` block.
    """
    env_cfg.obstacles.curriculum = False
    env_cfg.terminations.stall = None  # a training rule (if on): a stop is judged by the time-out, as always
    env_cfg.obstacles.max_init_level = env_cfg.obstacles.num_levels - 1  # levels uniform over the whole range
    env_cfg.commands.ranges.lin_vel_x = [speed, speed]
    env_cfg.commands.resampling_time = episode_s + 1.0
    env_cfg.env.episode_length_s = episode_s


def check_episode_s(episode_s: float, policy_dt: float) -> None:
    """Raise ValueError unless an episode of ``episode_s`` seconds holds at least one evaluated step.

    Its declared range, (0, 3600] s, is held by ``EvalProtocol.apply``, before this.
    """
    if episode_steps(episode_s, policy_dt) < 1:
        raise ValueError(f"--episode_s {episode_s} is shorter than two policy steps ({2 * policy_dt:g} s)")


def episode_steps(episode_s: float, policy_dt: float) -> int:
    """Steps to roll out so that no env reaches its time-out: the last state read is still its first episode's."""
    return int(episode_s / policy_dt) - 1


def checkpoint_path(protocol: EvalProtocol, train_cfg) -> str:
    """The checkpoint that the protocol's ``load_run`` / ``checkpoint`` name (default: the latest run's latest)."""
    r = train_cfg.runner
    return resolve_checkpoint(
        logs_root(protocol),
        r.experiment_name,
        r.load_run if r.load_run is not None else -1,
        r.checkpoint if r.checkpoint is not None else -1,
    )


def logs_root(protocol: EvalProtocol) -> str:
    """The protocol's ``logs_root``, else the repository's ``logs/``."""
    return protocol.logs_root or legged_traverse.LOGS_DIR


def load_env_and_runner(protocol: EvalProtocol, env_cfg, train_cfg):
    """Seed, make the env (with the physics the checkpoint was trained with) and a runner, and load the checkpoint.

    Returns:
        (env, runner, checkpoint path, device).
    """
    device = default_device(protocol.device)
    seed_everything(train_cfg.seed)
    path = checkpoint_path(protocol, train_cfg)
    for line in apply_trained_physics(env_cfg, path, list(protocol.settings)):
        print(line, file=sys.stderr)
    env = task_registry.make_env(protocol.task_name(), env_cfg, device=device, verbose=False)
    runner = make_runner(env, train_cfg, log_dir=None, device=device, verbose=protocol.verbose)
    runner.load(path, map_location=device)
    return env, runner, path, device


def load_env_and_policy(protocol: EvalProtocol, env_cfg, train_cfg):
    """Make the env and load the protocol's checkpoint.

    Whatever rsl-rl prints while loading goes to stderr, so stdout keeps only the caller's JSON.

    Returns:
        (env, policy, checkpoint path, episode steps).
    """
    with contextlib.redirect_stdout(sys.stderr):
        env, runner, path, device = load_env_and_runner(protocol, env_cfg, train_cfg)
        policy = runner.get_inference_policy(device=device)
    return env, policy, path, episode_steps(protocol.episode_s, env.policy_dt)
