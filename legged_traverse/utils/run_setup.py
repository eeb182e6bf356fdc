"""What a run needs set up, for the CLIs and the library alike: its device, its seeds and ``--set`` settings."""

from __future__ import annotations

import ast
import random
import sys
from collections.abc import Iterable

import numpy as np
import torch

from legged_traverse.utils.config import set_dotted


def parse_setting(text: str) -> tuple[str, str, object]:
    """``env.rewards.x.weight=1.0`` -> ("env", "rewards.x.weight", 1.0). The value is a Python literal or a string."""
    key, sep, raw = text.partition("=")
    target, dot, path = key.strip().partition(".")
    if not sep or target not in ("env", "train") or not dot or not path:
        raise ValueError(f"--set {text!r}: expected env.<path>=<value> or train.<path>=<value>")
    try:
        value = ast.literal_eval(raw.strip())
    except (ValueError, SyntaxError):
        value = raw.strip()
    return target, path, value


def default_device(requested: str | None) -> str:
    """Return ``requested``, or ``cuda:0`` when torch sees a CUDA device and ``cpu`` otherwise.

    Raises:
        ValueError: A CUDA device is requested but torch sees none.
    """
    if requested:
        if requested.startswith("cuda") and not torch.cuda.is_available():
            raise ValueError(f"--device {requested}: torch sees no CUDA device on this machine; use --device cpu")
        return requested
    return "cuda:0" if torch.cuda.is_available() else "cpu"


def seed_everything(seed: int) -> None:
    """Seed Python's, NumPy's and torch's random generators with ``seed``."""
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


def apply_settings(env_cfg, train_cfg, settings: Iterable[str]) -> None:
    """Apply ``KEY=VALUE`` settings (``--set``'s form, :func:`parse_setting`) to fresh config instances, in order."""
    for text in settings:
        target, path, value = parse_setting(text)
        note = set_dotted(env_cfg if target == "env" else train_cfg, path, value, prefix=f"{target}.")
        if note:
            print(f"note: {note}", file=sys.stderr)  # an old key, set at its place of today
