"""Counting the kernel-launching torch ops that a piece of code issues.

At thousands of envs on a GPU, the torch code around the physics is bound by kernel launches (each op costs about
10 µs of launch whatever its size), not by arithmetic: the number of ops per env step is the figure that decides its
speed. :func:`count_ops` counts them through a ``TorchDispatchMode``, which works on the CPU too, so a CPU test can
pin a hot path's op budget.

Not counted: views (``view``, ``slice``, ``select``, ``expand``, ``unsqueeze``, ``t``, ``detach`` ...: metadata only,
no kernel), allocations without a fill (``empty``, ``empty_strided``) and other metadata-only ops.
"""

from __future__ import annotations

import contextlib
from collections import Counter
from typing import Iterator

import torch
from torch.utils._python_dispatch import TorchDispatchMode

from legged_traverse.utils.patching import MethodPatches

# Ops that allocate or describe memory without launching a kernel.
_NO_KERNEL = {
    "aten::empty",
    "aten::empty_strided",
    "aten::empty_like",
    "aten::lift_fresh",
    "aten::_to_copy_meta",
    "aten::set_",
    "aten::resize_",
    "aten::_has_compatible_shallow_copy_type",
    "aten::is_nonzero_meta",
    "aten::sym_size",
    "aten::sym_stride",
    "aten::sym_numel",
    "aten::sym_storage_offset",
}


def launches_kernel(func) -> bool:
    """Whether the aten overload ``func`` launches a kernel (views and metadata-only ops do not)."""
    if getattr(func, "is_view", False):
        return False
    return func._schema.name not in _NO_KERNEL


class OpCounter(TorchDispatchMode):
    """A dispatch mode that counts kernel-launching aten ops by name.

    Attributes:
        ops: Counts by aten op name (e.g. ``"aten::add"``).
        views: Counts of the view/metadata ops left out of :attr:`total`.
    """

    def __init__(self) -> None:
        super().__init__()
        self.ops: Counter[str] = Counter()
        self.views: Counter[str] = Counter()
        self.paused = False  # while set (see :meth:`uncounted`), ops pass uncounted

    @property
    def total(self) -> int:
        """All kernel-launching ops counted."""
        return sum(self.ops.values())

    def __torch_dispatch__(self, func, types, args=(), kwargs=None):
        if not self.paused:
            (self.ops if launches_kernel(func) else self.views)[func._schema.name] += 1
        return func(*args, **(kwargs or {}))

    def uncounted(self, fn):
        """``fn`` wrapped so that the ops it issues go uncounted (e.g. an optimizer's step inside a counted update)."""

        def wrapped(*args, **kwargs):
            was, self.paused = self.paused, True
            try:
                return fn(*args, **kwargs)
            finally:
                self.paused = was

        return wrapped


@contextlib.contextmanager
def count_ops() -> Iterator[OpCounter]:
    """Count the kernel-launching aten ops issued in the block.

    Yields:
        The :class:`OpCounter` that fills while the block runs.
    """
    with OpCounter() as counter:
        yield counter


@contextlib.contextmanager
def counting_update_ops(alg) -> Iterator[OpCounter]:
    """Count the kernel-launching ops of the ``alg.update()`` calls made in the block, its optimizers' steps left out.

    An optimizer step's op count says little of its GPU cost (Adam's fused CUDA kernel is one launch for all
    parameters, its CPU path a few ops per tensor), so it is left out: what remains is the forward and backward passes
    and the losses. The wrapping is undone on exit.

    Yields:
        The :class:`OpCounter` that fills while updates run.
    """
    counter, patches = OpCounter(), MethodPatches()

    def counting(update):
        def counted_update(*args, **kwargs):
            with counter:
                return update(*args, **kwargs)

        return counted_update

    patches.wrap(alg, "update", counting)
    for optimizer in [o for o in vars(alg).values() if isinstance(o, torch.optim.Optimizer)]:
        patches.wrap(optimizer, "step", counter.uncounted)
    try:
        yield counter
    finally:
        patches.undo()


def op_table(counter: OpCounter, top: int = 30) -> str:
    """The ``top`` most frequent ops of ``counter``, one ``count name`` line each."""
    return "\n".join(f"{n:5d} {name}" for name, n in counter.ops.most_common(top))


__all__ = ["OpCounter", "count_ops", "counting_update_ops", "launches_kernel", "op_table", "torch"]
