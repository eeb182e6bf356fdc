"""OnPolicyRunner for the teacher: logs the estimators' quality and can record training rollouts.

Given a recorder factory, it records a few envs of one training rollout every ``record_interval`` iterations to
``<run>/recordings/it_<it>.rrd``.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Protocol, runtime_checkable

from rsl_ext.runners.on_policy_runner import LeggedOnPolicyRunner


class _RecordingEnv:
    """Transparent env proxy that logs the steps of a rollout to a rerun recorder while one is armed."""

    def __init__(self, env) -> None:
        object.__setattr__(self, "_env", env)
        object.__setattr__(self, "recorder", None)
        object.__setattr__(self, "steps_left", 0)
        object.__setattr__(self, "t", 0)

    def __getattr__(self, name):
        return getattr(self._env, name)

    def __setattr__(self, name, value):
        if name in ("recorder", "steps_left", "t"):
            object.__setattr__(self, name, value)
        else:
            setattr(self._env, name, value)

    def step(self, actions):
        out = self._env.step(actions)
        if self.recorder is not None:
            self.recorder.log_step(self._env, self.t)
            self.t += 1
            self.steps_left -= 1
            if self.steps_left <= 0:
                self.recorder.close()
                self.recorder = None
        return out


@runtime_checkable
class LinkNamedEnv(Protocol):
    """An env that names its links, in the order of its per-link collision labels."""

    link_names: list[str]


class TeacherRunner(LeggedOnPolicyRunner):
    """Adds ``Estimator/*`` scalars (per-link collision precision/recall, velocity RMSE, ROA gap) to TensorBoard.

    Extra runner settings: ``record_interval`` (iterations between rollout recordings, 0 = never) and
    ``record_envs`` (how many envs to record). Recordings need ``recorder_factory``: ``factory(path, env, num_envs)``
    returns an object with ``log_step(env, t)`` and ``close()``, or raises ImportError where its backend is missing
    (recording then stops); the runner knows no recorder of its own.
    """

    recorder_factory: Callable | None = None

    def __init__(self, env, train_cfg: dict, log_dir: str | None = None, device: str = "cpu") -> None:
        self.record_interval = int(train_cfg.pop("record_interval", 0))
        self.record_envs = int(train_cfg.pop("record_envs", 4))
        self.link_names = list(env.link_names) if isinstance(env, LinkNamedEnv) else []
        super().__init__(_RecordingEnv(env), train_cfg, log_dir=log_dir, device=device)
        self._plain_log = self.logger.log
        self.logger.log = self._log

    def _log(self, *args, **kwargs) -> None:
        self._plain_log(*args, **kwargs)
        it = int(kwargs.get("it", args[0] if args else 0))
        self._log_estimators(it)
        self._arm_recording(it)

    def _log_estimators(self, it: int) -> None:
        writer = self.logger.writer
        metrics = getattr(self.alg, "estimator_metrics", lambda: {})()
        if writer is None or not metrics:
            return
        names = self.link_names
        precision, recall, positives = (
            metrics[k] for k in ("collision_precision", "collision_recall", "collision_positives")
        )
        seen = positives > 0
        for i, name in enumerate(names[: len(precision)]):
            if bool(seen[i]):
                writer.add_scalar(f"Estimator/collision_precision/{name}", float(precision[i]), it)
                writer.add_scalar(f"Estimator/collision_recall/{name}", float(recall[i]), it)
        if bool(seen.any()):
            writer.add_scalar("Estimator/collision_precision_mean", float(precision[seen].mean()), it)
            writer.add_scalar("Estimator/collision_recall_mean", float(recall[seen].mean()), it)
        for axis, value in zip("xyz", metrics["velocity_rmse"].tolist(), strict=True):
            writer.add_scalar(f"Estimator/velocity_rmse_{axis}", value, it)
        writer.add_scalar("Estimator/roa_gap", float(metrics["roa_gap"]), it)

    def _arm_recording(self, it: int) -> None:
        if not self.record_interval or self.logger.log_dir is None or it % self.record_interval:
            return
        if self.recorder_factory is None:
            self.record_interval = 0
            return
        try:
            path = os.path.join(self.logger.log_dir, "recordings", f"it_{it}.rrd")
            self.env.recorder = self.recorder_factory(path, self.env._env, self.record_envs)
        except ImportError:
            self.record_interval = 0  # the recorder's backend is not installed (e.g. on the GPU machine)
            return
        self.env.t = 0
        self.env.steps_left = int(self.cfg["num_steps_per_env"])


__all__ = ["TeacherRunner"]
