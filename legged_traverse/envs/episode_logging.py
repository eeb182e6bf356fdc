"""What an env logs: step metrics and finished-episode statistics, summed on the device and booked per interval.

:class:`EpisodeLogging` is the part of :class:`~legged_traverse.envs.legged_robot.LeggedRobot` that feeds its
:class:`~legged_traverse.envs.running_log.RunningLog` (``env.running_log``) and books it into ``extras["log"]``. Tasks
add metrics (``_step_metrics``), episode statistics (``_episode_log_blocks``) and booked values (``_book_log``).
"""

from __future__ import annotations

import torch


class EpisodeLogging:
    """The logging methods of an env (a mixin of :class:`~legged_traverse.envs.legged_robot.LeggedRobot`)."""

    def set_log_interval(self, steps: int) -> None:
        """Book the logged statistics into ``extras["log"]`` once per ``steps`` steps (the runner: once per iteration).

        Between bookings ``extras["log"]`` is empty; the statistics are summed on the device meanwhile. 1 (the default)
        books at every step.
        """
        if int(steps) < 1:
            raise ValueError(f"the log interval must be at least one step, got {steps}")
        self.log_interval, self._steps_since_booking = int(steps), 0

    def _step_metrics(self) -> dict[str, torch.Tensor]:
        """This step's logged metrics, each a 0-d tensor (averaged over the steps between bookings)."""
        err = torch.norm(self.commands[:, :2] - self.base_lin_vel[:, :2], dim=1)
        return {
            "/metrics/lin_vel_error": err.mean(),
            "/sim/nonfinite_worlds": self.nonfinite_buf.sum(dtype=torch.float),
        }

    def _log_step(self) -> None:
        metrics = self._step_metrics()
        self.running_log.add_step(list(metrics), torch.stack(list(metrics.values())))

    def _book_log(self) -> dict[str, torch.Tensor]:
        """The statistics since the last booking (:class:`RunningLog`), for ``extras["log"]``.

        Names without a slash are logged under ``Episode/`` by rsl-rl.
        """
        log = self.running_log.book(self._steps_since_booking)
        self._steps_since_booking = 0
        log["nonfinite_resets_total"] = self.nonfinite_total.float()
        log["epa_dropped_contacts_total"] = self.epa_dropped_total.float()
        return log

    def _end_episodes(self, finished: torch.Tensor) -> None:
        """What the episodes that end now leave behind: their statistics, in the log.

        Args:
            finished: The envs whose episode ends now (a reset's envs less those that have not taken a step, as at
                start-up). Shape: (n,), bool.
        """
        self.running_log.add(self._episode_log_blocks(finished.float()))

    def _episode_log_blocks(self, finished: torch.Tensor) -> list:
        """The finished episodes' statistics as :class:`RunningLog` blocks, booked as means over them.

        Each reward term's episode sum per second of the full episode length (``rew_<term>``), and the share of the
        episodes that each termination term ended. Tasks add blocks of their own.

        Args:
            finished: 1 for an env whose episode finishes now, else 0. Shape: (n,), float.
        """
        names = [f"rew_{k}" for k in self.reward_terms]
        values = [self.episode_reward_sums / self.max_episode_length_s]
        if self.termination_terms:
            names += [b.term.episode_key for b in self.termination_terms.values()]
            values.append(self.termination_fired)  # bool: the cat makes it float (one kernel for both)
        if not names:
            return []
        return [([names], finished.unsqueeze(0), torch.cat(values, dim=1) if len(values) > 1 else values[0])]
