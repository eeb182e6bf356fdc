"""The one registry type behind every kind of term: rewards, observations, terminations and events.

A term is registered once under a name; the config names it (``rewards.scales.<name>``, an observation group's list,
``terminations.<name>``) and the env resolves the name at start-up. Registering a name twice is refused, so a task
cannot silently replace another task's term.

A term's settings are its keyword parameters, given in the config next to its scale (``rewards.params.<name>``,
``terminations.<name>``) and bound once at start-up by :func:`bind_params`; a term reads no other config setting for
them. ``fn(s, sigma)`` with ``rewards.params.tracking_lin_vel.sigma = 0.25`` is called as ``fn(s, sigma=0.25)``.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable, Iterator, Mapping
from typing import Any, Generic, TypeVar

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


def term_parameters(fn: Callable, leading: int = 1) -> list[str]:
    """The names of ``fn``'s parameters after its ``leading`` call arguments (the state ``s``, ...)."""
    return list(inspect.signature(fn).parameters)[leading:]


def bind_params(fn: Callable, params: dict[str, Any] | None, where: str, leading: int = 1) -> Callable:
    """``fn`` with its parameters bound from ``params`` (``fn`` itself when it takes none).

    Args:
        fn: A term, ``fn(s, **params)``.
        params: Parameter values by name (``None``: none given).
        where: The config path of the parameters, for error messages (e.g. ``rewards.params.tracking_lin_vel``).
        leading: How many arguments the env passes at each call before the parameters (1: the state ``s``; an
            event's 2: ``s, envs``).

    Raises:
        KeyError: a parameter of ``fn`` is not given, or a given one is not a parameter of ``fn``.
    """
    params = dict(params or {})
    wanted = term_parameters(fn, leading)
    unknown = sorted(set(params) - set(wanted))
    if unknown:
        raise KeyError(f"{where}: unknown parameter(s) {unknown}; the term takes {wanted or 'none'}")
    missing = [p for p in wanted if p not in params]
    if missing:
        raise KeyError(f"{where}: missing parameter(s) {missing} (set them in the config)")
    return functools.partial(fn, **params) if wanted else fn
