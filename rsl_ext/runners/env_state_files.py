"""The env's state beside a checkpoint: ``env_state_model_<N>.pt``, next to ``model_<N>.pt``.

An env that can hand over its state (:class:`StatefulEnv`: physics, episode lengths, commands, observation history,
domain-randomisation draws, ...) gets it saved in a file of its own beside each checkpoint, so a resume continues the
episodes where the run stopped instead of drawing new ones. It is a file of its own because it grows with the env
count (about 17 kB per env for go2_traverse, ~70 MB at 4096 envs) while the checkpoint does not: only the newest
checkpoint's is kept (a resume from an older one starts fresh episodes and says so), and a checkpoint that travels
alone (shipped, or sent back from a lent machine) still loads. The checkpoint names the file and a token written in
both, so a file left by another save is never taken for it.
"""

from __future__ import annotations

import os
import uuid
from collections import deque
from typing import Protocol, runtime_checkable

import torch

from rsl_ext.io import atomic_torch_save

PREFIX = "env_state_"


@runtime_checkable
class StatefulEnv(Protocol):
    """An env whose whole state a checkpoint can keep and a resume restore."""

    def env_state(self) -> dict:
        """Everything a resume needs to continue the env's episodes exactly."""
        ...

    def load_env_state(self, state: dict) -> str | None:
        """Restore an :meth:`env_state`; ``None``, or why it could not be restored (one line)."""
        ...


def sidecar_path(checkpoint: str) -> str:
    """Where the env state of ``checkpoint`` goes: ``env_state_<name>`` in the same folder."""
    folder, name = os.path.split(checkpoint)
    return os.path.join(folder, PREFIX + name)


def write(checkpoint: str, env_state: dict, extra: dict) -> dict:
    """Write ``env_state`` (and ``extra``, e.g. the logger's running sums) beside ``checkpoint``, atomically.

    The env states of the folder's other checkpoints are removed. Returns the reference the checkpoint keeps.
    """
    path, token = sidecar_path(checkpoint), uuid.uuid4().hex
    atomic_torch_save({"token": token, "env_state": env_state, **extra}, path)
    folder, keep = os.path.dirname(path) or ".", os.path.basename(path)
    for f in os.listdir(folder):
        if f.startswith(PREFIX) and f.endswith(".pt") and f != keep:
            os.remove(os.path.join(folder, f))
    return {"file": keep, "token": token}


def read(checkpoint: str, ref: dict | None, map_location) -> tuple[dict | None, str]:
    """The saved env state of ``checkpoint`` (its reference ``ref``), or ``None`` and why there is none."""
    if not ref:
        return None, "the checkpoint holds none (a shipped policy, or a run from before env states were kept)"
    path = os.path.join(os.path.dirname(checkpoint), ref["file"])
    if not os.path.isfile(path):
        return None, f"{ref['file']} is not beside it (only the newest checkpoint of a run keeps its env state)"
    try:
        saved = torch.load(path, weights_only=False, map_location=map_location)
    except Exception as e:  # a truncated or foreign file: the same many types as a checkpoint
        return None, f"{path} is unreadable ({type(e).__name__})"
    if not isinstance(saved, dict) or saved.get("token") != ref["token"]:
        return None, f"{path} belongs to another save"
    return saved, ""


def logger_buffers(logger) -> dict:
    """What rsl-rl's logger sums over running episodes: kept with the env state, which those episodes belong to."""
    out = {}
    for name in ("rewbuffer", "lenbuffer", "cur_reward_sum", "cur_episode_length"):
        value = getattr(logger, name, None)
        if value is not None:
            out[name] = list(value) if isinstance(value, deque) else value.clone()
    return out


def load_logger_buffers(logger, saved: dict) -> None:
    """Put :func:`logger_buffers` back (same env count: the env state was restored)."""
    for name, value in saved.items():
        current = getattr(logger, name, None)
        if isinstance(current, deque):
            current.clear()
            current.extend(value)
        elif isinstance(current, torch.Tensor) and current.shape == value.shape:
            current.copy_(value)
