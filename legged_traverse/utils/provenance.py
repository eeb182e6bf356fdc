"""Where a result came from: the commit, the command, the seed, the device and the card that made it.

Every file an analysis writes carries this record (a markdown line, a JSON field, PNG text, and the ``provenance.json``
of its folder), so that a committed result can be traced to its code and rerun (``scripts/regenerate.py``).
"""

from __future__ import annotations

import datetime
import shlex
import subprocess
import sys

import torch

import legged_traverse

PROVENANCE_PREFIX = "- Made by"  # the markdown line that holds the record; a rerun compares the files without it


def git_commit(root: str = legged_traverse.ROOT_DIR) -> str:
    """HEAD's short hash, with ``+modified`` when tracked files outside ``docs/`` differ from it.

    ``docs/`` is left out so that regenerating several results in a row still names the code they ran. Outside a git
    checkout (an installed package, no git): ``unknown``.
    """
    try:
        head = _git(root, "rev-parse", "--short=7", "HEAD")
        changed = _git(root, "status", "--porcelain", "--untracked-files=no", "--", ".", ":(exclude)docs")
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return head + ("+modified" if changed else "")


def _git(root: str, *args: str) -> str:
    done = subprocess.run(["git", *args], cwd=root, capture_output=True, text=True, timeout=30, check=True)
    return done.stdout.strip()


def card_name(device: str) -> str:
    """``cpu``, or the CUDA card's name (e.g. ``NVIDIA H200``)."""
    return torch.cuda.get_device_name(torch.device(device)) if str(device).startswith("cuda") else "cpu"


def command_line(module: str, argv: list[str] | None) -> str:
    """The shell command that reruns ``module`` with ``argv`` (default: this process's arguments)."""
    args = sys.argv[1:] if argv is None else list(argv)
    return shlex.join(["python", "-m", module, *args])


def provenance(module: str, argv: list[str] | None, seed: int | None, device: str) -> dict:
    """The record of one run of ``module``: ``commit``, ``command``, ``seed``, ``device``, ``card`` and ``date``."""
    return {
        "commit": git_commit(),
        "command": command_line(module, argv),
        "seed": seed,
        "device": str(device),
        "card": card_name(device),
        "date": datetime.date.today().isoformat(),
    }


def provenance_line(record: dict) -> str:
    """The record as one markdown line (it starts with :data:`PROVENANCE_PREFIX`)."""
    return (
        f"{PROVENANCE_PREFIX} `{record['command']}` at commit {record['commit']} (seed {record['seed']}, device "
        f"{record['device']}, card {record['card']}, {record['date']})."
    )
