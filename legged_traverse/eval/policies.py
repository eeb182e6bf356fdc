"""Naming the policies an analysis compares: a run folder or a shipped policy, with the task it was trained on.

A policy is given as a run folder (a path holding ``model_<it>.pt`` and the run's ``env_cfg.json``) or the name of a
shipped one in ``resources/policies/`` (e.g. ``go2_traverse_teacher``). Its task is the ``task`` its run recorded in
``env_cfg.json``; the tasks are looked up in :data:`~legged_traverse.registry.task_registry`.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass

from legged_traverse.paths import POLICIES_DIR as SHIPPED_DIR

SHIPPED_TRAVERSE = ("go2_traverse_teacher", "go2_traverse_student")  # the default of every analysis CLI


@dataclass(frozen=True)
class PolicySpec:
    """One policy to evaluate.

    Attributes:
        name: a short name for tables.
        run_dir: the run folder (an absolute path).
        task: the task it was trained on.
        train_cfg: the run's recorded train config (empty if the run has none).
    """

    name: str
    run_dir: str
    task: str
    train_cfg: dict


def resolve_policy(text: str) -> PolicySpec:
    """``text`` (a run folder, or a shipped policy's name) -> its :class:`PolicySpec`.

    Raises:
        FileNotFoundError: neither a folder nor a shipped policy, or a run without ``env_cfg.json``.
        ValueError: an ``env_cfg.json`` that names no task.
    """
    run_dir = text if os.path.isdir(text) else os.path.join(SHIPPED_DIR, text)
    if not os.path.isdir(run_dir):
        shipped = ", ".join(sorted(os.listdir(SHIPPED_DIR))) if os.path.isdir(SHIPPED_DIR) else "none"
        raise FileNotFoundError(f"policy {text!r}: no such run folder or shipped policy (shipped: {shipped})")
    env_cfg = _read_json(os.path.join(run_dir, "env_cfg.json"), required=True)
    task = env_cfg.get("task")
    if not task:
        raise ValueError(f"policy {text!r}: {run_dir}/env_cfg.json names no task")
    name = os.path.basename(os.path.normpath(run_dir))
    return PolicySpec(name, os.path.abspath(run_dir), task, _read_json(os.path.join(run_dir, "train_cfg.json")))


def resolve_policies(texts: list[str] | None) -> list[PolicySpec]:
    """The specs of ``texts`` (default: the shipped traverse teacher and student); two with one name are refused."""
    specs = [resolve_policy(t) for t in (texts or SHIPPED_TRAVERSE)]
    names = [s.name for s in specs]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ValueError(f"--policies names {twice} more than once: give distinct run folders")
    return specs


def _read_json(path: str, required: bool = False) -> dict:
    if not os.path.isfile(path):
        if required:
            raise FileNotFoundError(f"{path} not found: a policy's run folder needs its env_cfg.json")
        return {}
    with open(path) as f:
        return json.load(f)
