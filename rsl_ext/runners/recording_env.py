"""The env of one recorded training rollout: it steps the env and hands every step to a recorder.

:class:`~rsl_ext.runners.teacher_runner.TeacherRunner` trains on a :class:`RecordingEnv` for the one iteration whose
rollout it records, and on the env itself otherwise. It is a whole rsl-rl ``VecEnv``: each attribute rsl-rl reads of
an env is the wrapped env's, named here one by one (tests/test_rsl_rl_hooks.py holds it against rsl-rl's loop).
"""

from __future__ import annotations

import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict


class RecordingEnv(VecEnv):
    """``env`` stepped as itself, each step logged as ``recorder.log_step(env, t)``; ``steps`` steps, then closed.

    Args:
        env: The env to step.
        recorder: An object with ``log_step(env, t)`` and ``close()``.
        steps: How many steps to record (one rollout: the runner's ``num_steps_per_env``); the recorder is closed
            after the last.
    """

    def __init__(self, env: VecEnv, recorder, steps: int) -> None:
        self.env = env
        self.recorder = recorder
        self.steps = int(steps)
        self.t = 0

    @property
    def num_envs(self) -> int:
        """The wrapped env's."""
        return self.env.num_envs

    @property
    def num_actions(self) -> int:
        """The wrapped env's."""
        return self.env.num_actions

    @property
    def max_episode_length(self) -> int | torch.Tensor:
        """The wrapped env's."""
        return self.env.max_episode_length

    @property
    def episode_length_buf(self) -> torch.Tensor:
        """The wrapped env's (rsl-rl may replace it, to start episodes at random lengths)."""
        return self.env.episode_length_buf

    @episode_length_buf.setter
    def episode_length_buf(self, value: torch.Tensor) -> None:
        self.env.episode_length_buf = value

    @property
    def device(self) -> torch.device | str:
        """The wrapped env's."""
        return self.env.device

    @property
    def cfg(self) -> dict | object:
        """The wrapped env's."""
        return self.env.cfg

    @property
    def done(self) -> bool:
        """Whether every step to record is recorded (and the recorder closed)."""
        return self.recorder is None

    def get_observations(self) -> TensorDict:
        """The wrapped env's."""
        return self.env.get_observations()

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        """Step the wrapped env and record the step; the last one to record closes the recorder."""
        out = self.env.step(actions)
        if self.recorder is not None:
            self.recorder.log_step(self.env, self.t)
            self.t += 1
            if self.t >= self.steps:
                self.close()
        return out

    def close(self) -> None:
        """Close the recorder (what is recorded so far is kept); no step is recorded after."""
        if self.recorder is not None:
            self.recorder.close()
            self.recorder = None
