"""The one registry type behind every kind of term: rewards, observations, terminations and events.

A term is registered once under a name; the config names it (``rewards.scales.<name>``, an observation group's list,
``terminations.<name>``) and the env resolves the name at start-up. Registering a name twice is refused, so a task
cannot silently replace another task's term.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Generic, TypeVar

T = TypeVar("T")


class DuplicateTermError(ValueError):
    """A term name registered a second time."""


class TermRegistry(Mapping, Generic[T]):
    """Read-only mapping of term name to term, filled by :meth:`add`.

    Args:
        kind: What the terms are ("reward", "observation", ...), for error messages.
    """

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self._terms: dict[str, T] = {}

    def add(self, name: str, term: T) -> T:
        """Register ``term`` under ``name`` and return it.

        Raises:
            DuplicateTermError: if ``name`` is taken.
        """
        if name in self._terms:
            raise DuplicateTermError(f"{self.kind} term {name!r} registered twice")
        self._terms[name] = term
        return term

    def lookup(self, names, where: str) -> None:
        """Raise KeyError naming ``where`` (a config path) if any of ``names`` is not registered."""
        unknown = sorted(set(names) - set(self._terms))
        if unknown:
            raise KeyError(f"{where}: unknown {self.kind} term(s) {unknown}; known terms: {sorted(self._terms)}")

    def __getitem__(self, name: str) -> T:
        return self._terms[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._terms)

    def __len__(self) -> int:
        return len(self._terms)
