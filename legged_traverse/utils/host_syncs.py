"""Host syncs: counting the torch calls that make the host wait for the device, and avoiding them in resets.

This module holds a CPU-side counter of those calls and the env selector that keeps resets free of them.

On CUDA, reading a device value on the host (``.item()``, ``bool(t)``, ``if t:``, ``.tolist()``, ``.cpu()``), or any
op whose output shape depends on device data (``nonzero``, boolean-mask indexing ``x[mask]``, ``torch.unique``,
``masked_select``), blocks the host until the device has caught up, so the host can no longer queue work ahead of it.
:func:`count_host_syncs` patches those entry points and counts their calls, which works on CPU too (where nothing
really waits), so a CPU test can pin a hot path at zero.
"""

from __future__ import annotations

import contextlib
from collections import Counter
from typing import Iterator

import torch

from legged_traverse.utils.patching import MethodPatches

# Tensor methods that read device memory on the host or size their output by device data.
_SYNCING_METHODS = ("item", "__bool__", "__int__", "__float__", "__index__", "tolist", "cpu", "numpy", "nonzero")
_SYNCING_METHODS += ("unique", "unique_consecutive", "masked_select", "repeat_interleave")
_SYNCING_FUNCTIONS = ("nonzero", "unique", "unique_consecutive", "masked_select", "repeat_interleave", "argwhere")


def _has_bool_mask(index) -> bool:
    items = index if isinstance(index, tuple) else (index,)
    return any(isinstance(i, torch.Tensor) and i.dtype in (torch.bool, torch.uint8) for i in items)


class HostSyncCounter:
    """Counts of syncing calls by name, from :func:`count_host_syncs`.

    Attributes:
        calls: Call counts by entry point (e.g. ``"Tensor.item"``, ``"Tensor.__getitem__[mask]"``).
    """

    def __init__(self) -> None:
        self.calls: Counter[str] = Counter()
        self.active = True

    @property
    def total(self) -> int:
        """All counted calls."""
        return sum(self.calls.values())

    def pause(self) -> contextlib.AbstractContextManager:
        """A context in which calls are not counted (the counter's own reads, a caller's deliberate sync)."""
        counter = self

        @contextlib.contextmanager
        def paused():
            was, counter.active = counter.active, False
            try:
                yield
            finally:
                counter.active = was

        return paused()


@contextlib.contextmanager
def count_host_syncs() -> Iterator[HostSyncCounter]:
    """Patch torch's syncing entry points for the duration of the block and count their calls.

    Only calls from Python are seen (torch-internal C++ syncs and those of other libraries, e.g. Warp, are not).
    ``torch.where(cond)`` with one argument counts as ``nonzero``; a ``torch.where`` with three does not.

    Yields:
        The :class:`HostSyncCounter` that fills while the block runs.
    """
    counter = HostSyncCounter()
    patches = MethodPatches()

    def wrap(owner, name: str, label: str, needs=None) -> None:
        def counting(original):
            def counted(*args, **kwargs):
                if counter.active and (needs is None or needs(*args, **kwargs)):
                    counter.calls[label] += 1
                    with counter.pause():
                        return original(*args, **kwargs)
                return original(*args, **kwargs)

            return counted

        patches.wrap(owner, name, counting)

    for name in _SYNCING_METHODS:
        wrap(torch.Tensor, name, f"Tensor.{name}")
    for name in _SYNCING_FUNCTIONS:
        wrap(torch, name, f"torch.{name}")
    wrap(torch.Tensor, "__getitem__", "Tensor.__getitem__[mask]", lambda self, index: _has_bool_mask(index))
    wrap(torch.Tensor, "__setitem__", "Tensor.__setitem__[mask]", lambda self, index, value: _has_bool_mask(index))
    wrap(torch, "where", "torch.where(cond)", lambda *args, **kwargs: len(args) + len(kwargs) == 1)
    try:
        yield counter
    finally:
        patches.undo()


def env_mask(envs: torch.Tensor, num_envs: int) -> torch.Tensor:
    """A boolean mask over all envs from either a mask (returned as is) or a tensor of env ids (no host sync).

    Args:
        envs: Boolean mask of shape (num_envs,), or integer env ids of shape (k,).
        num_envs: Number of envs.

    Raises:
        ValueError: for a mask of the wrong length.
    """
    if envs.dtype == torch.bool:
        if envs.shape != (num_envs,):
            raise ValueError(f"an env mask must have shape ({num_envs},), got {tuple(envs.shape)}")
        return envs
    mask = torch.zeros(num_envs, dtype=torch.bool, device=envs.device)
    mask[envs.long()] = True
    return mask


def per_env(envs: torch.Tensor, values: torch.Tensor, num_envs: int) -> torch.Tensor:
    """Spread values given per selected env to all envs.

    Args:
        envs: Env ids (then ``values`` has shape (k, ...)) or a boolean mask over all envs (then ``values`` is
            already per env and returned as it is).
        values: The values, per id or per env.
        num_envs: Total number of envs.

    Returns:
        Values of shape (num_envs, ...), zeros at envs not selected.
    """
    if envs.dtype == torch.bool:
        return values
    full = torch.zeros((num_envs, *values.shape[1:]), dtype=values.dtype, device=values.device)
    full[envs.long()] = values
    return full


def put_rows(envs: torch.Tensor, new: torch.Tensor, into: torch.Tensor) -> torch.Tensor:
    """Write ``new`` into the rows of ``into`` selected by the mask ``envs`` (over dim 0), in place; returns ``into``.

    One kernel and no host sync (``torch.where`` into ``into``), where ``into.copy_(torch.where(...))`` takes two and
    ``into[envs] = new`` a sync. ``into`` may be a view (a column of a model field); ``new`` broadcasts against it.
    """
    return torch.where(envs.view(-1, *([1] * (into.dim() - 1))), new, into, out=into)
