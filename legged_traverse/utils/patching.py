"""Wrapping methods and functions of live objects for a while, and undoing it: the measuring tools' one way.

The profiler's section timers, the host-sync counter and the update op counter each replace some methods (of an
env or algorithm instance, of ``torch.Tensor``, of the ``torch`` module) by wrappers of the originals, and put the
originals back afterwards, so that the code measured carries no instrumentation of its own.
"""

from __future__ import annotations

from typing import Callable


class MethodPatches:
    """Methods replaced by wrappers of themselves, undone newest first by :meth:`undo`."""

    def __init__(self) -> None:
        self._undo: list[tuple[object, str, object, bool]] = []

    def wrap(self, owner: object, name: str, make: Callable[[Callable], Callable]) -> None:
        """Replace ``owner.name`` by ``make(original)``.

        An attribute of ``owner``'s own (a module's function, an instance attribute) is put back by :meth:`undo`; one
        ``owner`` only inherits (a class's method seen on an instance) is removed again, so the inherited one shows.
        """
        original = getattr(owner, name)
        self._undo.append((owner, name, original, name in vars(owner)))
        setattr(owner, name, make(original))

    def undo(self) -> None:
        """Restore everything :meth:`wrap` replaced, newest first."""
        for owner, name, original, had_own in reversed(self._undo):
            if had_own:
                setattr(owner, name, original)
            else:
                delattr(owner, name)
        self._undo.clear()
