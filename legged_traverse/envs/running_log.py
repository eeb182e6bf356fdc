"""Training statistics summed on the device at every step and booked as means once per ``interval`` steps.

An env step adds its statistics with a few batched ops and no host sync; :meth:`RunningLog.book` turns the sums
into means for ``extras["log"]`` (once per learning iteration when the runner sets the interval to its steps per
iteration, so rsl-rl's logger averages nothing it need not).

Two kinds of statistic:

- episode statistics, weighted: ``add(group, weights, values)`` adds ``weights @ values`` (weights (g, n) over envs,
  values (n, k)) and the weights' sums, and the booked value of row ``r``, column ``c`` is the weighted mean; a row
  that got no weight since the last booking repeats its last booked mean (0 before any);
- step statistics: ``add_step(names, values)`` adds one value per name per step, booked as the mean per step.
"""

from __future__ import annotations

import torch


class RunningLog:
    """Device-side sums of logged statistics.

    Args:
        device: Torch device of the sums.
    """

    def __init__(self, device) -> None:
        self.device = device
        self._groups: dict[str, dict] = {}
        self._step_names: list[str] | None = None
        self._step_sum: torch.Tensor | None = None

    def add(self, group: str, names: list[list[str]], weights: torch.Tensor, values: torch.Tensor) -> None:
        """Add weighted per-env values to ``group``.

        Args:
            group: The group's key (its names must stay the same from call to call).
            names: The logged name of each (row, column). Shape: (g, k) as nested lists.
            weights: Each env's weight in each row, e.g. a finished-episode mask as floats. Shape: (g, n).
            values: Per-env values. Shape: (n, k).
        """
        g = self._groups.get(group)
        if g is None:
            rows, cols = weights.shape[0], values.shape[1]
            g = self._groups[group] = {
                "names": names,
                "sum": torch.zeros(rows, cols, device=self.device),
                "weight": torch.zeros(rows, 1, device=self.device),
                "held": torch.zeros(rows, cols, device=self.device),
            }
        g["sum"].add_(weights @ values)
        g["weight"].add_(weights.sum(dim=1, keepdim=True))

    def add_step(self, names: list[str], values: torch.Tensor) -> None:
        """Add one step's value of each statistic in ``names`` (the same names at every call). Shape: (k,)."""
        if self._step_sum is None:
            self._step_names, self._step_sum = list(names), torch.zeros_like(values)
        self._step_sum.add_(values)

    def book(self, steps: int) -> dict[str, torch.Tensor]:
        """The means since the last booking, ``steps`` steps ago, by name (0-d tensors); the sums start afresh.

        The caller counts the steps (on the host: the sums may be added inside a replayed CUDA graph).
        """
        out: dict[str, torch.Tensor] = {}
        for g in self._groups.values():
            w = g["weight"]
            g["held"] = torch.where(w > 0, g["sum"] / w.clamp(min=1e-12), g["held"])
            for row_names, row in zip(g["names"], g["held"].unbind(0), strict=True):
                out.update(zip(row_names, row.unbind(0), strict=True))
            g["sum"].zero_()
            w.zero_()
        if self._step_sum is not None and steps > 0:
            out.update(zip(self._step_names, (self._step_sum / steps).unbind(0), strict=True))
            self._step_sum.zero_()
        return out
