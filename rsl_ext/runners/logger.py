"""rsl-rl's Logger for a training run that drives rsl-rl's loop one iteration at a time.

:meth:`~rsl_ext.runners.on_policy_runner.LeggedRunnerMixin.learn` calls rsl-rl's ``learn`` once per iteration, so that
it can check, save and stop between iterations without reaching into the loop. rsl-rl's ``learn`` opens the logging
writer at its start and stops it at its end; within one run of :meth:`begin_run` .. :meth:`end_run` this logger opens
it once and stops it once, and its console lines count the iterations of the whole run, not of one call.
"""

from __future__ import annotations

import torch
from rsl_rl.utils.logger import Logger


class LeggedLogger(Logger):
    """:class:`rsl_rl.utils.logger.Logger` whose writer and console lines span a whole run of single-iteration calls."""

    run_span: tuple[int, int] | None = None  # (first iteration, end) of the run under way; None outside one
    _writer_open = False

    @classmethod
    def for_runner(cls, runner, log_dir: str | None) -> LeggedLogger:
        """The logger rsl-rl's ``OnPolicyRunner.__init__`` builds for ``runner``, as this class."""
        return cls(
            log_dir=log_dir,
            cfg=runner.cfg,
            env_cfg=runner.env.cfg,
            num_envs=runner.env.num_envs,
            is_distributed=runner.is_distributed,
            gpu_world_size=runner.gpu_world_size,
            gpu_global_rank=runner.gpu_global_rank,
            device=runner.device,
        )

    def begin_run(self, start_it: int, total_it: int) -> None:
        """Iterations ``start_it`` .. ``total_it - 1`` start: the writer opened next stays open until their end."""
        self.run_span = (int(start_it), int(total_it))

    def end_run(self) -> None:
        """The run is over: stop the writer (unless an error aborted it already)."""
        self.run_span = None
        self.stop_logging_writer()

    def init_logging_writer(self) -> None:
        """Open the writer and store the code state, once per run (rsl-rl asks at every call of its ``learn``)."""
        if not self._writer_open:
            super().init_logging_writer()
            self._writer_open = True

    def stop_logging_writer(self) -> None:
        """Stop the writer, but not within a run: rsl-rl asks after each of its single iterations."""
        if self.run_span is None and self._writer_open:
            super().stop_logging_writer()
            self._writer_open = False

    def abort_logging_writer(self) -> None:
        """Close the writer as aborted (once, whether rsl-rl's loop or the run around it saw the error)."""
        if self._writer_open:
            super().abort_logging_writer()
            self._writer_open = False

    def log(
        self,
        it: int,
        start_it: int,
        total_it: int,
        collect_time: float,
        learn_time: float,
        loss_dict: dict,
        learning_rate: float,
        action_std: torch.Tensor,
        rnd_weight: float | None,
        print_minimal: bool = False,
        width: int = 80,
        pad: int = 40,
    ) -> None:
        """rsl-rl's log of iteration ``it``, its progress line and time estimate counted over the whole run."""
        if self.run_span is not None:
            start_it, total_it = self.run_span
        super().log(
            it,
            start_it,
            total_it,
            collect_time,
            learn_time,
            loss_dict,
            learning_rate,
            action_std,
            rnd_weight,
            print_minimal,
            width,
            pad,
        )
