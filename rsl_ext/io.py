"""Crash-safe file writing for checkpoints: atomic writes, and clean-up of what a killed write left behind.

A write goes to a temporary file in the destination directory, is flushed and fsynced, and is then moved over the
destination with :func:`os.replace` (atomic on POSIX and Windows for paths on one filesystem). Readers therefore see
either the complete old file or the complete new one, never a partial file; on any error the temporary file is
removed and the destination is left untouched.
"""

from __future__ import annotations

import contextlib
import os
import re
import socket
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

import torch

__all__ = ["atomic_torch_save", "atomic_write", "remove_stale_temps"]


def _read_umask() -> int:
    """Returns the process umask (there is no read-only API, so set and immediately restore it)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_UMASK = _read_umask()
TMP_SUFFIX = ".tmp"  # a write in progress is ".<name>.<host>-<pid>.<random>.tmp" beside its destination
# The writer's host and pid in a temporary file's name: what lets a later start tell a dead writer's leftovers.
_WRITER_RE = re.compile(r"\.(?P<host>[A-Za-z0-9-]*)-(?P<pid>\d+)\.[A-Za-z0-9_]+" + re.escape(TMP_SUFFIX) + "$")


def _host() -> str:
    """This machine's name with every character outside letters, digits and '-' made '-' (a file-name part)."""
    return re.sub(r"[^A-Za-z0-9-]", "-", socket.gethostname()) or "host"


def _writer_tag() -> str:
    return f"{_host()}-{os.getpid()}"


def _pid_alive(pid: int) -> bool:
    """Whether a process ``pid`` runs on this machine (one of another user counts as running)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    except OSError:
        return True  # cannot tell: leave its file to the age rule
    return True


def written_by_dead_process(name: str) -> bool:
    """Whether the temporary file ``name`` was left by a process of this machine that no longer runs."""
    m = _WRITER_RE.search(name)
    return bool(m) and m.group("host") == _host() and not _pid_alive(int(m.group("pid")))


def _fsync_dir(directory: Path) -> None:
    """Best-effort fsync of a directory so a completed rename survives a power loss (no-op where unsupported)."""
    if os.name != "posix":
        return
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def atomic_write(path: str | os.PathLike[str], write_fn: Callable[[IO[bytes]], object]) -> Path:
    """Atomically creates or replaces ``path`` with the bytes that ``write_fn`` writes to a binary file object.

    Missing parent directories are created. The new file gets the permissions of the file it replaces, or the
    usual ``0o666 & ~umask`` for a new file.

    Args:
        path: Destination file path.
        write_fn: Called once with an open binary file object (a temporary file in the destination directory).

    Returns:
        The destination path.

    Raises:
        Exception: Whatever ``write_fn`` or the filesystem raises; the temporary file is removed first and any
            existing file at ``path`` is left unchanged.
    """
    dest = Path(path)
    if dest.is_dir():
        raise IsADirectoryError(f"cannot atomically write to '{dest}': it is a directory")
    directory = dest.parent
    directory.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{dest.name}.{_writer_tag()}.", suffix=TMP_SUFFIX, dir=directory)
    try:
        with os.fdopen(fd, "wb") as f:
            write_fn(f)
            f.flush()
            os.fsync(f.fileno())
        try:
            mode = dest.stat().st_mode & 0o7777
        except FileNotFoundError:
            mode = 0o666 & ~_UMASK
        os.chmod(tmp_name, mode)
        os.replace(tmp_name, dest)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp_name)
        raise
    _fsync_dir(directory)
    return dest


def atomic_torch_save(obj: Any, path: str | os.PathLike[str]) -> Path:
    """Saves ``obj`` with :func:`torch.save` without ever leaving a partial file at ``path``.

    Args:
        obj: Any object ``torch.save`` can serialise (state dicts, tensors, nested containers).
        path: Destination file path; parent directories are created if missing.

    Returns:
        The destination path.

    Raises:
        Exception: Any serialisation or filesystem error; a previous file at ``path`` is then left unchanged and no
            temporary file remains.
    """
    return atomic_write(path, lambda f: torch.save(obj, f))


def remove_stale_temps(directory: str | os.PathLike[str], min_age_s: float = 600.0) -> list[Path]:
    """Remove the temporary files that killed atomic writes left in ``directory`` and its subfolders.

    Files of :func:`atomic_write`'s pattern (``.<name>.<host>-<pid>.<random>.tmp``) go at once when their writer, a
    process of this machine, no longer runs; the others (another machine's, or of the older ``.<name>.<random>.tmp``
    pattern) only when untouched for ``min_age_s`` seconds, so a write in progress elsewhere is left alone. Returns the
    removed paths.
    """
    root = Path(directory)
    if not root.is_dir():
        return []
    removed, now = [], time.time()
    for tmp in root.rglob(f".*{TMP_SUFFIX}"):
        try:
            if tmp.is_file() and (written_by_dead_process(tmp.name) or now - tmp.stat().st_mtime >= min_age_s):
                tmp.unlink()
                removed.append(tmp)
        except FileNotFoundError:
            continue
    return removed
