"""Starts Warp once, turning its native no-GPU warning into one line that says this is expected on a CPU machine.

Warp's C library prints "Could not find or load the NVIDIA CUDA driver" straight to file descriptor 2 whenever a
process starts on a machine without an NVIDIA driver (every CI run, every CPU test). The text is right but reads
like a fault; :func:`init_warp` catches what ``wp.init()`` writes there and passes it on, with that warning
replaced by :data:`CPU_NOTE`.
"""

from __future__ import annotations

import os
import sys
import tempfile

import warp as wp

NO_DRIVER = "Could not find or load the NVIDIA CUDA driver"
CPU_NOTE = "warp: no NVIDIA CUDA driver on this machine, so Warp runs on the CPU (expected without a GPU)"


def rewrite_init_output(text: str) -> list[str]:
    """The lines to show for what ``wp.init()`` wrote to stderr: the no-driver warning becomes :data:`CPU_NOTE`."""
    return [CPU_NOTE if NO_DRIVER in line else line for line in text.splitlines() if line.strip()]


def init_warp() -> None:
    """Initialises Warp (again: a no-op), its native stderr output rewritten by :func:`rewrite_init_output`."""
    sys.stderr.flush()
    with tempfile.TemporaryFile() as caught:
        saved = os.dup(2)
        os.dup2(caught.fileno(), 2)
        try:
            wp.init()
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        caught.seek(0)
        text = caught.read().decode(errors="replace")
    for line in rewrite_init_output(text):
        print(line, file=sys.stderr)
