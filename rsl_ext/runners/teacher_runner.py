"""OnPolicyRunner for the teacher: logs the estimators' quality and can record training rollouts.

Given a recorder factory, it records a few envs of one training rollout every ``record_interval`` iterations to
``<run>/recordings/it_<it>.rrd``: for that one iteration it trains on a
:class:`~rsl_ext.runners.recording_env.RecordingEnv` around the env.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Protocol, runtime_checkable

from rsl_ext.runners.on_policy_runner import LeggedOnPolicyRunner
from rsl_ext.runners.recording_env import RecordingEnv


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
        super().__init__(env, train_cfg, log_dir=log_dir, device=device)

    def after_update(self, it: int) -> None:
        """Beyond the checks and saves: the estimators' scalars, and the next iteration's recording when due."""
        self._stop_recording()  # the recorded rollout is over: the checks and saves see the env itself
        super().after_update(it)
        self._log_estimators(it)
        self._start_recording(it)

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

    def _start_recording(self, it: int) -> None:
        """Every ``record_interval`` iterations: record the next iteration's rollout (the env wrapped until then)."""
        last = it + 1 >= self._run_end  # no iteration of this run follows to record
        if not self.record_interval or self.logger.log_dir is None or it % self.record_interval or last:
            return
        if self.recorder_factory is None:
            self.record_interval = 0
            return
        try:
            path = os.path.join(self.logger.log_dir, "recordings", f"it_{it}.rrd")
            recorder = self.recorder_factory(path, self.env, self.record_envs)
        except ImportError:
            self.record_interval = 0  # the recorder's backend is not installed (e.g. on the GPU machine)
            return
        self.env = RecordingEnv(self.env, recorder, int(self.cfg["num_steps_per_env"]))

    def _stop_recording(self) -> None:
        """Train on the env itself again, and close the recorder if the rollout ended early (an error)."""
        if isinstance(self.env, RecordingEnv):
            self.env.close()
            self.env = self.env.env

    def learn(self, num_learning_iterations: int, init_at_random_ep_len: bool = False) -> None:
        """:meth:`LeggedRunnerMixin.learn`; a recording still armed when it returns or fails is closed."""
        try:
            super().learn(num_learning_iterations, init_at_random_ep_len)
        finally:
            self._stop_recording()


__all__ = ["TeacherRunner"]
