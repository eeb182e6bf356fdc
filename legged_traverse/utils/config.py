"""legged_gym-style nested-class configuration helpers.

Configs are plain classes whose public class attributes are settings and whose nested classes are setting groups::

    class Cfg:
        class env:
            num_envs = 4096
        class rewards:
            class tracking_lin_vel:
                weight = 1.0

Subclasses override groups by subclassing the parent's nested class (``class env(Cfg.env): num_envs = 8``), which
keeps every inherited field they do not redefine.

A *config node* is either a class or an instance of a plain Python class (e.g. one made by :func:`instantiate`).
Public names are those not starting with ``_``; methods, properties, and other routines are not settings and are
skipped. Settings may hold scalars, strings, ``None``, lists / tuples / dicts (possibly of nested nodes), enums,
paths, tensors, and so on. Any *class* stored as a setting is treated as a nested group, so refer to other classes
(policies, terrains, ...) by name string rather than by the class object.

Use :func:`instantiate` to get an independent, mutable config object; edit that rather than the classes, so that
changes never leak between runs, instances, or sibling subclasses (legged_gym's shared-state bug).
"""

from __future__ import annotations

import copy
import difflib
import enum
import inspect
import json
import os
from typing import Any, TypeVar

from legged_traverse.utils import legacy_keys

__all__ = ["class_to_dict", "differences", "instantiate", "is_config_node", "set_dotted"]

T = TypeVar("T")


def is_config_node(value: Any) -> bool:
    """Returns whether ``value`` is a config group (a class, or an instance of a plain Python class).

    Args:
        value: Any object.

    Returns:
        True for classes and for instances with a ``__dict__`` that are not routines, modules, enums, paths or
        array-likes (tensors, arrays); False otherwise.
    """
    if isinstance(value, type):
        return True
    if isinstance(value, (str, bytes, int, float, complex, bool, list, tuple, dict, set, frozenset, enum.Enum)):
        return False
    if value is None or inspect.isroutine(value) or inspect.ismodule(value) or isinstance(value, os.PathLike):
        return False
    if hasattr(value, "__array__") or hasattr(value, "__torch_function__") or hasattr(value, "__dlpack__"):
        return False
    return hasattr(value, "__dict__")


def _is_setting(value: Any) -> bool:
    """Whether a public attribute value is a setting rather than a method/property/descriptor."""
    return not (inspect.isroutine(value) or isinstance(value, (property, classmethod, staticmethod)))


def _public_names(node: Any) -> list[str]:
    """Public setting names of a config node, in definition order (base-class fields first).

    Args:
        node: A class or a config instance.

    Returns:
        Attribute names not starting with ``_`` whose values are settings (not methods or properties).
    """
    cls = node if isinstance(node, type) else type(node)
    names: dict[str, None] = {}
    for klass in reversed(cls.__mro__):
        if klass is object:
            continue
        for name, raw in vars(klass).items():
            if name.startswith("_") or not _is_setting(raw):
                continue
            names[name] = None
    if not isinstance(node, type):
        for name in vars(node):
            if not name.startswith("_"):
                names[name] = None
    result = []
    for name in names:
        # Re-check through getattr: a subclass may replace a setting by a method, or vice versa.
        if _is_setting(getattr(node, name)):
            result.append(name)
    return result


def _to_plain(value: Any) -> Any:
    """Recursively converts config nodes (also inside lists/tuples/dicts) to dicts; leaves other values as-is."""
    if is_config_node(value):
        return class_to_dict(value)
    if isinstance(value, list):
        return [_to_plain(v) for v in value]
    if isinstance(value, tuple):
        return tuple(_to_plain(v) for v in value)
    if isinstance(value, dict):
        return {k: _to_plain(v) for k, v in value.items()}
    return value


def class_to_dict(obj: Any) -> dict[str, Any]:
    """Converts a nested config class or instance to nested dicts.

    Nested classes/instances become nested dicts, including those inside lists, tuples and dict values. Names
    starting with ``_`` and methods/properties are skipped. Keys follow definition order (inherited fields first).
    Leaf values are returned as-is (not copied).

    Args:
        obj: A config class or config instance.

    Returns:
        A dict mapping public setting names to plain values / nested dicts.

    Raises:
        TypeError: If ``obj`` is not a config node (e.g. a scalar or a list).
    """
    if not is_config_node(obj):
        raise TypeError(f"class_to_dict expects a config class or instance, got {type(obj).__name__}: {obj!r}")
    return {name: _to_plain(getattr(obj, name)) for name in _public_names(obj)}


def _materialize(value: Any, memo: dict[int, Any]) -> Any:
    """Deep-copies a setting value, turning nested config nodes (also inside containers) into fresh instances."""
    if is_config_node(value):
        return _instantiate_node(value, memo)
    if isinstance(value, list):
        return [_materialize(v, memo) for v in value]
    if isinstance(value, tuple):
        return tuple(_materialize(v, memo) for v in value)
    if isinstance(value, dict):
        return {copy.deepcopy(k, memo): _materialize(v, memo) for k, v in value.items()}
    return copy.deepcopy(value, memo)


def _instantiate_node(node: Any, memo: dict[int, Any]) -> Any:
    """Creates a new instance of ``node``'s class (without calling ``__init__``) holding copies of its settings."""
    cls = node if isinstance(node, type) else type(node)
    instance = cls.__new__(cls)
    for name in _public_names(node):
        setattr(instance, name, _materialize(getattr(node, name), memo))
    return instance


def instantiate(cfg_cls: type[T] | T) -> T:
    """Builds a fresh, fully independent instance tree of a nested config class.

    Every nested class becomes an instance (of that nested class) stored on the parent instance, and every mutable
    setting (list, dict, tensor, ...) is deep-copied, so editing one instance (``cfg.rewards.collision.weight = 1.0`` or
    ``cfg.env.list.append(...)``) never affects the class, its base classes, or any other instance. Classes inside
    lists / tuples / dict values are instantiated too. ``__init__`` is not called.

    Passing an existing config instance returns an independent copy of it (instance values override class
    defaults, nested groups are copied recursively).

    Args:
        cfg_cls: A config class (or config instance).

    Returns:
        A new instance; ``isinstance(result, cfg_cls)`` holds, and likewise for every nested group.

    Raises:
        TypeError: If ``cfg_cls`` is not a config class or instance.
    """
    if not is_config_node(cfg_cls):
        raise TypeError(f"instantiate expects a config class or instance, got {type(cfg_cls).__name__}")
    return _instantiate_node(cfg_cls, {})


def _unknown_key(path: str, name: str, valid: list[str], prefix: list[str] | None = None) -> KeyError:
    """The error for a config key that does not exist, suggesting close names (as dotted paths below ``prefix``)."""
    close = difflib.get_close_matches(name, valid, n=3)
    hint = f" (did you mean: {', '.join('.'.join((prefix or []) + [c]) for c in close)}?)" if close else ""
    return KeyError(f"unknown config key '{path}'{hint}")


# Groups of terms (envs/terms.py): each child is one term's group, which ``None`` turns off. A term's group is open:
# a --set may add a setting to it, or the group itself (the term registry checks the names when the env is built).
TERM_GROUPS = ("rewards", "terminations", "events", "observations.terms")


class TermGroup:
    """The group of a term that the config did not have (or had off), made by :func:`set_dotted`."""


def set_dotted(cfg: Any, path: str, value: Any, prefix: str = "") -> str | None:
    """Sets one setting of a config *instance* by its dotted path, e.g. ``rewards.feet_air_time.weight``.

    Every group on the path and the setting itself must exist, except in a term's group (:data:`TERM_GROUPS`): a
    term's group may be set to ``None`` (``terminations.tilt``: the term is off), and a setting may be added to it,
    or the group made where the config has none (the term registry checks the names when the env is built). A number
    may replace a number (a bool only a bool); otherwise the new value must have the old one's type (or the old one
    must be ``None``). A key of an earlier version is set at its place of today
    (:func:`legged_traverse.utils.legacy_keys.translate`).

    Args:
        cfg: A config instance, made by :func:`instantiate`.
        path: Dotted path below ``cfg``.
        value: The new value.
        prefix: Written before the paths in the note (``"env."``: as the command line names them).

    Returns:
        For an old key, a one-line note of what it now sets; else ``None``.

    Raises:
        KeyError: A name on the path does not exist (the message suggests close names).
        ValueError: The path names a group, or the value's type does not fit the setting.
    """
    settings, note = legacy_keys.translate(cfg, path, value, prefix)
    for new_path, new_value in settings:
        _set_one(cfg, new_path, new_value)
    return note


_MISSING = object()


def _set_one(cfg: Any, path: str, value: Any) -> None:
    *groups, leaf = path.split(".")
    node = cfg
    for i, name in enumerate(groups):
        here, above = ".".join(groups[: i + 1]), ".".join(groups[:i])
        child = getattr(node, name) if name in _public_names(node) else _MISSING
        if above in TERM_GROUPS and (child is _MISSING or child is None):
            child = TermGroup()  # a term the config does not have, or has off: its group, made here
            setattr(node, name, child)
        elif child is _MISSING:
            raise _unknown_key(here, name, _public_names(node), prefix=groups[:i])
        if not is_config_node(child):
            raise KeyError(f"config key '{here}' is a setting, not a group: '{path}' goes below it")
        node = child
    in_term = bool(groups) and ".".join(groups[:-1]) in TERM_GROUPS
    if leaf not in _public_names(node) and not in_term:
        raise _unknown_key(path, leaf, _public_names(node), prefix=groups)
    old = getattr(node, leaf, None)
    if is_config_node(old):
        if value is None and ".".join(groups) in TERM_GROUPS:
            setattr(node, leaf, None)  # the term is off
            return
        raise ValueError(f"config key '{path}' is a group; set one of its fields ({', '.join(_public_names(old))})")

    def is_number(v: Any) -> bool:
        return isinstance(v, (int, float)) and not isinstance(v, bool)

    if old is None or isinstance(old, bool) or isinstance(value, bool):
        fits = old is None or isinstance(old, bool) == isinstance(value, bool)
    else:
        fits = (is_number(old) and is_number(value)) or isinstance(value, type(old))
    if not fits:
        raise ValueError(f"config key '{path}' holds a {type(old).__name__} ({old!r}); got {value!r}")
    setattr(node, leaf, value)


def _at(d: Any, path: str) -> Any:
    """The value at dotted ``path`` of nested dicts ``d``; ``{}`` where the path is not there."""
    for name in path.split("."):
        d = d.get(name, {}) if isinstance(d, dict) else {}
    return d


def _terms_off_left_out(saved: dict, now: dict) -> None:
    """Remove from both config dicts every term that is off in both (``None``, absent, or a reward of weight 0).

    A term that is off has no setting that matters: its parameters may differ, or be given on one side only.
    """

    def group(d: dict, path: str) -> dict:
        found = _at(d, path)
        return found if isinstance(found, dict) else {}

    def off(terms: dict, name: str, rewards: bool) -> bool:
        cfg = terms.get(name)
        weight = cfg.get("weight", 0.0) if isinstance(cfg, dict) else 0.0
        return cfg is None or (rewards and isinstance(weight, (int, float)) and float(weight) == 0.0)

    for path in TERM_GROUPS:
        a, b = group(saved, path), group(now, path)
        terms = [n for n in {**a, **b} if all(isinstance(d.get(n), dict) or d.get(n) is None for d in (a, b))]
        for name in terms:
            if off(a, name, path == "rewards") and off(b, name, path == "rewards"):
                a.pop(name, None)
                b.pop(name, None)


def differences(saved: dict, now: dict, groups: tuple[str, ...], ignore: frozenset[str] = frozenset()) -> list[str]:
    """Settings of ``groups`` (dotted paths) that differ between two config dicts, as ``path: saved -> now`` lines.

    Used when a run is resumed: the config is rebuilt from the task (and ``--set``), not read from the run, so a
    reward weight the run was trained with can silently go missing. Values compare after a JSON round trip (tuples are
    lists), a setting present on one side only shows ``(none)`` on the other. A saved setting of an earlier version is
    compared at its place of today (:func:`legged_traverse.utils.legacy_keys.current_form`), and a term that is off on
    both sides is left out.

    Args:
        saved: The run's config dict (its ``env_cfg.json`` / ``train_cfg.json``).
        now: The config about to be used, as from :func:`class_to_dict`.
        groups: Dotted paths of the groups to compare, e.g. ``("rewards",)``.
        ignore: Dotted paths of settings not to compare (e.g. where this machine keeps a file).

    Returns:
        One line per differing setting, sorted.
    """

    def leaves(d: Any, prefix: str) -> dict[str, Any]:
        if not isinstance(d, dict):
            return {prefix: d}
        out: dict[str, Any] = {}
        for k, v in d.items():
            out.update(leaves(v, f"{prefix}.{k}"))
        return out

    now = json.loads(json.dumps(now, default=str))
    saved = legacy_keys.current_form(json.loads(json.dumps(saved, default=str)), like=now)
    _terms_off_left_out(saved, now)
    lines = []
    for g in groups:
        a, b = leaves(_at(saved, g), g), leaves(_at(now, g), g)
        for path in sorted((set(a) | set(b)) - ignore):
            if a.get(path, "(none)") != b.get(path, "(none)"):
                lines.append(f"{path}: {a.get(path, '(none)')} -> {b.get(path, '(none)')}")
    return lines
