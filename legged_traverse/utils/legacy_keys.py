"""The config keys of earlier versions, and the one place that reads them in today's keys.

Runs keep their config (``env_cfg.json``, the config inside an env-state checkpoint) in the keys of the code that
trained them, and old commands use old keys. Both are read here, and nowhere else:

- :func:`translate` turns a ``--set`` of an old key into today's settings, with a one-line note saying so;
- :func:`current_form` turns a saved config dict into today's keys (for resume's drift check and the env state);
- :func:`current_attributes` renames the env attributes of an old env-state checkpoint.

Configs themselves carry today's keys only.
"""

from __future__ import annotations

import copy
import re
from typing import Any

RANDOMISED = ("friction", "added_mass", "com_displacement", "motor_strength")  # the reset events' draws

# An old dotted path -> the paths that now hold its value (one old value may now be several settings).
MOVED: dict[str, tuple[str, ...]] = {
    # reward parameters that were settings of the rewards group
    "rewards.tracking_sigma": ("rewards.tracking_lin_vel.sigma", "rewards.tracking_ang_vel.sigma"),
    "rewards.feet_air_time_target": ("rewards.feet_air_time.target",),
    "rewards.feet_clearance_target": ("rewards.feet_clearance.target",),
    "rewards.base_height_target": ("rewards.base_height.target",),
    "rewards.collision_force_saturation": ("rewards.collision_force.saturation",),
    "rewards.goal_velocity_k_positive": ("rewards.goal_velocity.k_positive",),
    "rewards.goal_velocity_k_negative": ("rewards.goal_velocity.k_negative",),
    "rewards.yaw_tracking_k": ("rewards.yaw_tracking.k",),
    "rewards.hip_guide_weight": ("rewards.hip_position.guide_weight",),
    "rewards.hip_natural_weight": ("rewards.hip_position.natural_weight",),
    # the lane and stall rules' settings, once of the obstacles group
    "obstacles.lane_half_width": ("terminations.lane.half_width",),
    "obstacles.stall_timeout_s": ("terminations.stall.timeout_s",),
    "obstacles.stall_progress": ("terminations.stall.progress",),
    # legged_gym's domain_rand group, now event terms
    **{f"domain_rand.{name}_range": (f"events.{name}.range",) for name in RANDOMISED},
    "domain_rand.push_interval_s": ("events.push.interval_s",),
    "domain_rand.max_push_vel_xy": ("events.push.max_vel_xy",),
    # legged_gym's normalization and noise groups, now the observation terms' own settings
    "noise.add_noise": ("observations.add_noise",),
    "noise.noise_level": ("observations.noise_level",),
    "normalization.clip_observations": ("observations.clip",),
    "normalization.clip_actions": ("control.clip_actions",),
    "normalization.obs_scales.dof_pos": ("observations.terms.dof_pos.scale",),
    "normalization.obs_scales.dof_vel": ("observations.terms.dof_vel.scale",),
    "noise.noise_scales.dof_pos": ("observations.terms.dof_pos.noise",),
    "noise.noise_scales.dof_vel": ("observations.terms.dof_vel.noise",),
    "noise.noise_scales.ang_vel": ("observations.terms.base_ang_vel.noise",),
    "noise.noise_scales.gravity": ("observations.terms.projected_gravity.noise",),
}

# Old scales shared by several observation terms: old path -> (today's path, the columns it set; None: all of it).
COLUMNS: dict[str, tuple[tuple[str, tuple[int, ...] | None], ...]] = {
    "normalization.obs_scales.lin_vel": (("observations.terms.commands.scale", (0, 1)),),
    "normalization.obs_scales.ang_vel": (
        ("observations.terms.base_ang_vel.scale", None),
        ("observations.terms.commands.scale", (2,)),
    ),
}
COMMANDS_COLUMNS = 3  # the commands term's columns: v_x, v_y, yaw rate

# Old settings that no term ever read: dropped, with a note.
DROPPED = {"noise.noise_scales.lin_vel": "no observation term read it (the base velocity is a noise-free label)"}

# Old on/off settings that became a term group's presence: old path -> the group (False: the group is None).
SWITCHED = {
    "domain_rand.randomize_friction": "events.friction",
    "domain_rand.randomize_base_mass": "events.added_mass",
    "domain_rand.randomize_com": "events.com_displacement",
    "domain_rand.randomize_motor_strength": "events.motor_strength",
    "domain_rand.push_robots": "events.push",
}

# Old groups whose children moved one by one: (old pattern, today's pattern) on dotted paths.
RENAMED = (
    (re.compile(r"^rewards\.scales\.(\w+)$"), r"rewards.\1.weight"),  # a reward's scale is its term's weight
    (re.compile(r"^rewards\.params\.(\w+)\.(\w+)$"), r"rewards.\1.\2"),  # its parameters are the term's own
    (re.compile(r"^observations\.params\.(\w+)\.(\w+)$"), r"observations.terms.\1.\2"),
)
OBSERVATION_SETTINGS = ("groups", "terms", "noisy_groups", "add_noise", "noise_level", "clip", "history_length")
PER_JOINT = ("control.stiffness", "control.damping")  # one number once, one per joint now

# Env attributes of env states saved by earlier code: old name -> (today's dict attribute, key); None: dropped.
ATTRIBUTES: dict[str, tuple[str, str] | None] = {
    **{f"dr_{name}": ("dr", name) for name in RANDOMISED},
    **dict.fromkeys(("contact_fall_buf", "tilt_fall_buf", "left_lane_buf", "stalled_buf"), None),  # termination_fired
    "_zeroed_at_reset": None,  # the block of buffers a reset zeroes: its views are kept by their own names
}


def _moved(path: str, value: Any) -> tuple[str, ...] | None:
    """Today's paths of the old setting ``path = value`` (:data:`MOVED`, :data:`RENAMED`), or ``None``."""
    if path in MOVED:
        return MOVED[path]
    for pattern, new in RENAMED:
        if pattern.match(path):
            return (pattern.sub(new, path),)
    group = re.match(r"^observations\.(\w+)$", path)
    if group and group.group(1) not in OBSERVATION_SETTINGS and isinstance(value, list):
        return (f"observations.groups.{group.group(1)}",)  # an observation group, once a list of its own
    return None


_ABSENT = object()


def _get(node: Any, path: str, default: Any = None) -> Any:
    for name in path.split("."):
        node = node.get(name, _ABSENT) if isinstance(node, dict) else getattr(node, name, _ABSENT)
        if node is _ABSENT:
            return default
    return node


def _has(node: Any, path: str) -> bool:
    """Whether the config (an instance or a dict) has the setting ``path``: then it is a key of today there."""
    return _get(node, path, _ABSENT) is not _ABSENT


def _with_columns(current: Any, columns: tuple[int, ...] | None, value: Any, size: int) -> Any:
    """``current`` (a scale: a number or one per column) with ``columns`` set to ``value`` (``None``: all of it)."""
    if columns is None:
        return value
    row = list(current) if isinstance(current, (list, tuple)) else [current if current is not None else 1.0] * size
    for c in columns:
        row[c] = value
    return row


def translate(cfg: Any, path: str, value: Any, prefix: str = "") -> tuple[list[tuple[str, Any]], str | None]:
    """Today's settings for ``path = value`` set on the config instance ``cfg``, and a note if ``path`` is old.

    ``prefix`` is written before every path of the note (``"env."``).

    Returns:
        ``([(path, value), ...], note)``: ``[(path, value)]`` and ``None`` for a key of today (one ``cfg`` has, or
        none of this module's). A switch turned on (``domain_rand.push_robots = True``) sets nothing where its group
        is on already.

    Raises:
        ValueError: an old switch given a non-bool, or turned on where its group is off.
    """
    p = prefix
    joints = _get(cfg, path) if path in PER_JOINT else None
    if isinstance(joints, dict) and isinstance(value, (int, float)) and not isinstance(value, bool):
        return [(path, dict.fromkeys(joints, value))], f"{p}{path} is per joint: {value} set for every joint"
    if _has(cfg, path):
        return [(path, value)], None
    if path in DROPPED:
        return [], f"{p}{path} is ignored: {DROPPED[path]}"
    if path in SWITCHED:
        group = SWITCHED[path]
        if not isinstance(value, bool):
            raise ValueError(f"config key '{path}' (now: is '{group}' on) takes True or False; got {value!r}")
        if value and _get(cfg, group) is None:
            raise ValueError(f"config key '{path}' = True: '{group}' is off in this config; turn it on in a config")
        return ([] if value else [(group, None)]), f"{p}{path} is now whether {p}{group} is on (None: off)"
    if path in COLUMNS:
        settings = [(new, _with_columns(_get(cfg, new), cols, value, COMMANDS_COLUMNS)) for new, cols in COLUMNS[path]]
        return settings, f"{p}{path} is now {', '.join(p + new for new, _ in COLUMNS[path])}"
    new = _moved(path, value)
    if new is None:
        return [(path, value)], None
    return [(n, value) for n in new], f"{p}{path} is now {', '.join(p + n for n in new)}"


def _pop(d: dict, path: str) -> tuple[bool, Any]:
    *groups, leaf = path.split(".")
    for name in groups:
        d = d.get(name) if isinstance(d, dict) else None
    if not isinstance(d, dict) or leaf not in d:
        return False, None
    return True, d.pop(leaf)


def _put(d: dict, path: str, value: Any) -> None:
    *groups, leaf = path.split(".")
    for name in groups:
        if not isinstance(d.get(name), dict):
            d[name] = {}
        d = d[name]
    d[leaf] = value


def _leaf_paths(d: Any, prefix: str = "") -> list[str]:
    if not isinstance(d, dict) or not d:
        return [prefix] if prefix else []
    return [p for k, v in d.items() for p in _leaf_paths(v, f"{prefix}.{k}" if prefix else k)]


def current_form(saved: dict, like: dict | None = None) -> dict:
    """A saved config dict (changed in place) in today's keys.

    Args:
        saved: An env config as a dict, as earlier code wrote it.
        like: Today's config dict of the same task, if at hand: an old single gain is then spread over its joints.

    Returns:
        ``saved``, every old key of this module moved to its place of today (old groups left empty are removed),
        but for those that ``like`` has: keys of today there.
    """
    like = like or {}
    for old in [p for p in _leaf_paths(saved) if p in DROPPED and not _has(like, p)]:
        _pop(saved, old)
    for old, targets in COLUMNS.items():
        found, value = _pop(saved, old) if not _has(like, old) else (False, None)
        for new, cols in targets if found else ():
            _put(saved, new, _with_columns(_get(saved, new), cols, value, COMMANDS_COLUMNS))
    for old in _leaf_paths(saved):
        new = None if _has(like, old) else _moved(old, _get(saved, old))
        if new:
            _, value = _pop(saved, old)
            for path in new:
                _put(saved, path, copy.deepcopy(value))
    for old, group in SWITCHED.items():  # last: a switch that was off turns the group it now is off
        found, value = _pop(saved, old) if not _has(like, old) else (False, None)
        if found and value is False:
            _put(saved, group, None)
    for path in PER_JOINT:
        value, joints = _get(saved, path), _get(like, path)
        if isinstance(value, (int, float)) and isinstance(joints, dict):
            _put(saved, path, dict.fromkeys(joints, value))
    for group in ("rewards.scales", "rewards.params", "observations.params", "normalization", "noise", "domain_rand"):
        if _hollow(_get(saved, group)):
            _pop(saved, group)
    return saved


def _hollow(d: Any) -> bool:
    """A dict with no setting in it: empty, or only dicts that are hollow."""
    return isinstance(d, dict) and all(_hollow(v) for v in d.values())


def current_attributes(attributes: dict) -> dict:
    """An old env state's attributes (changed in place) under today's names (:data:`ATTRIBUTES`)."""
    for old, new in ATTRIBUTES.items():
        if old in attributes:
            value = attributes.pop(old)
            if new is not None:
                attributes.setdefault(new[0], {})[new[1]] = value
    return attributes
