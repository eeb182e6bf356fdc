"""Normal use prints no alarming noise: the no-GPU warning is rewritten, trimesh builds normals without tracebacks."""

from __future__ import annotations

import logging
import subprocess
import sys

import numpy as np

from legged_traverse.sim.warp_init import CPU_NOTE, NO_DRIVER, rewrite_init_output
from legged_traverse.terrain.meshes import boxes_mesh


def test_rewrite_replaces_only_the_no_driver_warning() -> None:
    text = f"Warp CUDA warning: {NO_DRIVER}. GPU execution will not be available.\n\nsomething else\n"
    assert rewrite_init_output(text) == [CPU_NOTE, "something else"]
    assert rewrite_init_output("") == []


def test_importing_the_simulator_prints_the_cpu_note_not_the_native_warning() -> None:
    done = subprocess.run(
        [sys.executable, "-c", "import legged_traverse.sim.warp_sim"], capture_output=True, text=True, check=True
    )
    assert NO_DRIVER not in done.stderr
    import torch

    if not torch.cuda.is_available():
        assert done.stderr.strip().splitlines() == [CPU_NOTE]


def test_obstacle_mesh_normals_log_no_fallback(caplog) -> None:
    mesh = boxes_mesh(np.array([[1.0, 0.0, 0.2], [2.0, 0.5, 0.3]]), np.array([[0.1, 0.2, 0.2], [0.1, 0.2, 0.3]]))
    with caplog.at_level(logging.WARNING, logger="trimesh"):
        normals = mesh.vertex_normals  # trimesh logs a traceback here when scipy is missing
    assert normals.shape == (16, 3)
    assert not [r for r in caplog.records if r.exc_info], "trimesh fell back (is scipy installed?)"
