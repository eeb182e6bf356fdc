"""Checking on the CPU that a piece of torch code can be replayed as a CUDA graph.

A CUDA graph replays the kernels of one captured call on the same memory addresses, without running Python. So the
code must read its state from the same memory at every call: state carried from one call to the next has to be
written in place (``x.copy_(new)``, ``torch.where(..., out=x)``), never by rebinding a name to a new tensor
(``self.x = new``), which a replay would not see. :func:`external_reads` records which memory a call reads before it
writes it itself (a ``TorchDispatchMode``, so it works on the CPU); two calls in a row must read the same memory.
Host syncs are counted separately (:mod:`legged_traverse.utils.host_syncs`).
"""

from __future__ import annotations

from collections.abc import Callable

import torch
from torch.utils._python_dispatch import TorchDispatchMode
from torch.utils._pytree import tree_leaves


def _storage(t: torch.Tensor) -> int:
    return t.untyped_storage().data_ptr()


class _ReadRecorder(TorchDispatchMode):
    """Records the storages each op reads that no earlier op of the region wrote."""

    def __init__(self) -> None:
        super().__init__()
        self.written: set[int] = set()
        self.external: dict[int, str] = {}

    def __torch_dispatch__(self, func, types, args=(), kwargs=None):
        kwargs = kwargs or {}
        schema = func._schema
        values = dict(zip((a.name for a in schema.arguments), args, strict=False)) | kwargs
        mutated = []
        for arg in schema.arguments:
            value = values.get(arg.name)
            tensors = [t for t in tree_leaves(value) if isinstance(t, torch.Tensor) and t.numel() > 0]
            is_write = arg.alias_info is not None and arg.alias_info.is_write
            if is_write:
                mutated += tensors
            if is_write and arg.name == "out":
                continue  # written, not read
            for t in tensors:
                key = _storage(t)
                if key not in self.written:
                    self.external.setdefault(key, f"{schema.name} {tuple(t.shape)} {t.dtype}")
        out = func(*args, **kwargs)
        for t in mutated + [t for t in tree_leaves(out) if isinstance(t, torch.Tensor)]:
            if t.numel() > 0:
                self.written.add(_storage(t))
        return out


def external_reads(fn: Callable[[], object]) -> dict[int, str]:
    """Run ``fn()`` and return the storages it read before writing them itself: address -> the first op that did.

    A function whose consecutive calls return the same addresses reads its state where a replayed graph would.
    """
    with _ReadRecorder() as recorder:
        fn()
    return recorder.external
