"""Physics settings that belong to a trained policy, not to the task's current defaults.

A policy is played, evaluated and resumed with the joint law it was trained with: its run's ``env_cfg.json`` records
``control.clamp_targets_to_joint_range``; runs from before that option existed were trained with the clamp. A
``--set env.control.<key>=…`` on the command line still wins.
"""

from __future__ import annotations

import json
import os

TRAINED_CONTROL_KEYS = {"clamp_targets_to_joint_range": True}  # key -> value of runs that predate the key


def apply_trained_control(env_cfg, checkpoint_path: str, cli_settings: list[str] | None = None) -> list[str]:
    """Set ``env_cfg.control`` to the law recorded beside ``checkpoint_path``; returns one line per change made."""
    path = os.path.join(os.path.dirname(os.path.abspath(checkpoint_path)), "env_cfg.json")
    if not os.path.isfile(path):
        return []
    try:
        with open(path) as f:
            recorded = json.load(f).get("control", {})
    except (OSError, ValueError):
        return []
    explicit = {s.split("=", 1)[0].strip() for s in cli_settings or []}
    lines = []
    for key, legacy in TRAINED_CONTROL_KEYS.items():
        if f"env.control.{key}" in explicit:
            continue
        value = recorded.get(key, legacy)
        if getattr(env_cfg.control, key) != value:
            setattr(env_cfg.control, key, value)
            lines.append(f"control.{key} = {value}: the law this policy was trained with ({path})")
    return lines
