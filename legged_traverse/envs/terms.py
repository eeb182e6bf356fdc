"""The one registry type behind every kind of term: rewards, observations, terminations and events.

A term is a pure function of the env state, registered once under its function's name by its kind's decorator
(``@reward``, ``@observation``, ``@termination(...)``, ``@event(mode=...)``: each is a :meth:`TermRegistry.register`).
Registering a name twice is refused, so a task cannot silently replace another task's term.

A term's config is one group of the same name (``rewards.<name>``, ``observations.terms.<name>``,
``terminations.<name>``, ``events.<name>``) that holds everything about it: the settings the env reads itself (a
reward's ``weight``; an observation's ``scale``, ``noise`` and ``clip``; an interval event's ``interval_s``) and the
function's keyword parameters, each of which must be given there. ``None`` for the group turns the term off.
:meth:`TermRegistry.resolve` binds the parameters once at start-up: ``fn(s, sigma)`` with
``rewards.tracking_lin_vel.sigma = 0.25`` is called as ``fn(s, sigma=0.25)``.
"""

from __future__ import annotations

import difflib
import functools
import inspect
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, Generic, TypeVar

T = TypeVar("T")


class DuplicateTermError(ValueError):
    """A term name registered a second time."""


@dataclass(frozen=True)
class Term:
    """A registered term of a kind without options (rewards, observations).

    Attributes:
        fn: ``fn(s, **params)``.
        settings: Names in the term's config group that the env reads itself, beside its kind's (not parameters).
    """

    fn: Callable[..., Any]
    settings: tuple[str, ...] = ()


@dataclass(frozen=True)
class BoundTerm(Generic[T]):
    """A term of the config, its parameters bound.

    Attributes:
        name: The term's name.
        term: What was registered under it (its function and options).
        fn: ``fn(s)`` (``fn(s, envs)`` for an event): the function with its parameters bound.
        settings: The settings of its config group that the env reads (``weight``, ``scale``, ...), as given.
        params: The parameters bound into ``fn``.
    """

    name: str
    term: T
    fn: Callable[..., Any]
    settings: dict[str, Any] = field(default_factory=dict)
    params: dict[str, Any] = field(default_factory=dict)


class TermRegistry(Mapping, Generic[T]):
    """Read-only mapping of term name to registered term, filled by :meth:`register`.

    Args:
        kind: What the terms are ("reward", "observation", ...), for error messages.
        entry: Makes the registered entry from the function and the decorator's options (default :class:`Term`).
        settings: Names in every term's config group that the env reads itself (a reward's ``weight``).
        leading: How many arguments the env passes at each call before the parameters (1: the state ``s``; an
            event's 2: ``s, envs``).
    """

    def __init__(self, kind: str, entry: Callable[..., T] = Term, settings: tuple[str, ...] = (), leading: int = 1):
        self.kind = kind
        self.settings = tuple(settings)
        self._entry = entry
        self._leading = leading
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

    def register(self, fn: Callable | None = None, /, **options: Any) -> Callable:
        """Decorator: register the function as the term of its name, ``@register`` or ``@register(option=...)``.

        Raises:
            DuplicateTermError: if the name is taken.
            TypeError: options given by position (``@event("reset")``: write ``@event(mode="reset")``).
        """
        if fn is not None and not callable(fn):
            raise TypeError(f"{self.kind} term options are keywords, got {fn!r} by position")

        def add(f: Callable) -> Callable:
            self.add(f.__name__, self._entry(f, **options))
            return f

        return add if fn is None else add(fn)

    def lookup(self, names, where: str) -> None:
        """Raise KeyError naming ``where`` (a config path) if any of ``names`` is not registered."""
        unknown = sorted(set(names) - set(self._terms))
        if unknown:
            close = sorted({c for name in unknown for c in difflib.get_close_matches(name, list(self._terms), n=2)})
            hint = f" (did you mean: {', '.join(close)}?)" if close else ""
            known = f"known terms: {sorted(self._terms)}"
            raise KeyError(f"{where}: unknown {self.kind} term(s) {unknown}{hint}; {known}")

    def resolve(self, spec: dict[str, Any], where: str) -> dict[str, BoundTerm[T]]:
        """The terms of ``spec`` that are on, in its order, each split into its settings and its bound parameters.

        Args:
            spec: A config group as a dict: term name to the term's group (a dict), or ``None`` for a term that is off.
            where: The group's config path, for error messages (e.g. ``rewards``).

        Raises:
            KeyError: an unknown term, or a parameter missing or unknown.
            ValueError: a term's config that is not a group.
        """
        self.lookup(spec, where)
        bound = {}
        for name, cfg in spec.items():
            if cfg is None:
                continue
            if not isinstance(cfg, dict):
                raise ValueError(
                    f"{where}.{name} = {cfg!r}: a {self.kind} term's config is a group of its settings and "
                    f"parameters (None: off)"
                )
            term = self[name]
            own = self.settings + tuple(getattr(term, "settings", ()))
            settings = {k: v for k, v in cfg.items() if k in own}
            params = {k: v for k, v in cfg.items() if k not in own}
            fn = bind_params(term.fn, params, f"{where}.{name}", self._leading, own)
            bound[name] = BoundTerm(name, term, fn, settings, params)
        return bound

    def __getitem__(self, name: str) -> T:
        return self._terms[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._terms)

    def __len__(self) -> int:
        return len(self._terms)


def term_parameters(fn: Callable, leading: int = 1) -> list[str]:
    """The names of ``fn``'s parameters after its ``leading`` call arguments (the state ``s``, ...)."""
    return list(inspect.signature(fn).parameters)[leading:]


def bind_params(
    fn: Callable, params: dict[str, Any] | None, where: str, leading: int = 1, settings: tuple[str, ...] = ()
) -> Callable:
    """``fn`` with its parameters bound from ``params`` (``fn`` itself when it takes none).

    Args:
        fn: A term, ``fn(s, **params)``.
        params: Parameter values by name (``None``: none given).
        where: The config path of the parameters, for error messages (e.g. ``rewards.tracking_lin_vel``).
        leading: How many arguments the env passes at each call before the parameters.
        settings: The other names the term's group may hold (read by the env), for the error message.

    Raises:
        KeyError: a parameter of ``fn`` is not given, or a given one is not a parameter of ``fn``.
    """
    params = dict(params or {})
    wanted = term_parameters(fn, leading)
    unknown = sorted(set(params) - set(wanted))
    if unknown:
        also = f" and the settings {list(settings)}" if settings else ""
        raise KeyError(f"{where}: unknown parameter(s) {unknown}; the term takes {wanted or 'none'}{also}")
    missing = [p for p in wanted if p not in params]
    if missing:
        raise KeyError(f"{where}: missing parameter(s) {missing} (set them in the config)")
    return functools.partial(fn, **params) if wanted else fn
