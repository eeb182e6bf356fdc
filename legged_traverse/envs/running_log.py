"""Training statistics summed on the device at every step and booked as means once per ``interval`` steps.

An env step adds its statistics with a few batched ops and no host sync; :meth:`RunningLog.book` turns the sums
into means for ``extras["log"]`` (once per learning iteration when the runner sets the interval to its steps per
iteration, so rsl-rl's logger averages nothing it need not).

Two kinds of statistic:

- episode statistics, weighted: :meth:`RunningLog.add` takes blocks ``(names, weights, values)`` — weights (g, n)
  over the envs, values (n, k), names (g lists of k) — and the booked value of a block's row ``r``, column ``c`` is
  the weighted mean of that column over the envs; a row that got no weight since the last booking repeats its last
  booked means (0 before any). All blocks of a call are summed in one matrix product;
- step statistics: :meth:`RunningLog.add_step` adds one value per name per step, booked as the mean per step.
"""

from __future__ import annotations

import torch

Block = tuple[list[list[str]], torch.Tensor, torch.Tensor]  # names (g lists of k), weights (g, n), values (n, k)


class RunningLog:
    """Device-side sums of logged statistics.

    Args:
        device: Torch device of the sums.
    """

    def __init__(self, device) -> None:
        self.device = device
        self._layout: list[tuple[list[list[str]], slice, slice]] | None = None
        self._sums = self._sum = self._weight = self._held = None
        self._step_names: list[str] | None = None
        self._step_sum: torch.Tensor | None = None

    def add(self, blocks: list[Block]) -> None:
        """Add the weighted per-env values of every block (the same blocks, in the same order, at every call)."""
        if self._layout is None:
            self._layout, row, col = [], 0, 0
            for names, w, v in blocks:
                self._layout.append((names, slice(row, row + w.shape[0]), slice(col, col + v.shape[1])))
                row, col = row + w.shape[0], col + v.shape[1]
            with torch.inference_mode(False):  # normal tensors, also when the first call runs in inference mode
                # the weighted sums and, in the last column, the sums of the weights: one product fills both
                self._sums = torch.zeros(row, col + 1, device=self.device)
                self._sum, self._weight = self._sums.split([col, 1], dim=1)
                self._held = torch.zeros(row, col, device=self.device)
                self._ones = torch.ones(1, device=self.device)
        weights = torch.cat([w for _, w, _ in blocks], dim=0)
        ones = self._ones.expand(weights.shape[1], 1)  # a view: the weights' sums come with the product
        values = torch.cat([v for _, _, v in blocks] + [ones], dim=1)
        self._sums.add_(weights @ values)  # every row with every column: the blocks are the diagonal

    def add_step(self, names: list[str], values: torch.Tensor) -> None:
        """Add one step's value of each statistic in ``names`` (the same names at every call). Shape: (k,)."""
        if self._step_sum is None:
            with torch.inference_mode(False):  # a normal tensor, also when the first step runs in inference mode
                self._step_sum = torch.zeros(values.shape, device=self.device)
            self._step_names = list(names)
        self._step_sum.add_(values)

    def book(self, steps: int) -> dict[str, torch.Tensor]:
        """The means since the last booking, ``steps`` steps ago, by name (0-d tensors); the sums start afresh.

        The caller counts the steps (on the host: the sums may be added inside a replayed CUDA graph).
        """
        out: dict[str, torch.Tensor] = {}
        if self._layout is not None:
            self._held = torch.where(self._weight > 0, self._sum / self._weight.clamp(min=1e-12), self._held)
            for names, rows, cols in self._layout:
                for row_names, row in zip(names, self._held[rows, cols].unbind(0), strict=True):
                    out.update(zip(row_names, row.unbind(0), strict=True))
            self._sums.zero_()
        if self._step_sum is not None and steps > 0:
            out.update(zip(self._step_names, (self._step_sum / steps).unbind(0), strict=True))
            self._step_sum.zero_()
        return out
