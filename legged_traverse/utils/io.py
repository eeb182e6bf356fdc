"""Config dumps, written atomically (the atomic writer itself lives in :mod:`rsl_ext.io`, beside the checkpoints)."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from rsl_ext.io import atomic_torch_save, atomic_write

__all__ = ["atomic_torch_save", "atomic_write", "save_yaml_or_json"]


def save_yaml_or_json(d: Any, path: str | os.PathLike[str]) -> Path:
    """Atomically writes ``d`` as indented JSON (``indent=2``; non-JSON values are converted with ``str``).

    The output is always JSON, whatever the file suffix; JSON is also valid YAML, so ``.yaml`` paths can still be
    read by YAML loaders. The text is fully serialised before the file is touched, so serialisation errors leave
    any existing file unchanged.

    Args:
        d: JSON-serialisable data, typically a dict from :func:`legged_traverse.utils.config.class_to_dict`.
        path: Destination file path; parent directories are created if missing.

    Returns:
        The destination path.
    """
    text = json.dumps(d, indent=2, default=str) + "\n"
    data = text.encode("utf-8")
    return atomic_write(path, lambda f: f.write(data))
