"""Turns a nested train-config instance into the flat dict rsl-rl-lib's runners take."""

from __future__ import annotations

from legged_traverse.utils.config import class_to_dict

# Runner settings that belong to this project's CLI, not to rsl-rl's runner dict.
_CLI_ONLY = (
    "class_name",
    "experiment_name",
    "run_name",
    "resume",
    "load_run",
    "checkpoint",
    "max_iterations",
    "teacher_run",
    "time_limit_s",
)


def to_rsl_rl_dict(train_cfg) -> dict:
    """Flatten ``runner`` and attach ``algorithm`` / ``actor`` / ``critic`` (and ``student`` / ``teacher``).

    Returns a fresh dict each call: rsl-rl pops ``class_name`` from its sub-dicts.
    """
    d = class_to_dict(train_cfg)
    runner = {k: v for k, v in d["runner"].items() if k not in _CLI_ONLY}
    for group in ("algorithm", "actor", "critic", "student", "teacher"):
        if group in d:
            runner[group] = d[group]
    return runner
