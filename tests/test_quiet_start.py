"""Normal use prints no alarming noise: the no-GPU warning is rewritten, trimesh builds normals without tracebacks,
rsl-rl's network printout waits for --verbose, and play's export prints no warning."""

from __future__ import annotations

import logging
import os
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np

from legged_traverse.sim.warp_init import CPU_NOTE, NO_DRIVER, rewrite_init_output
from legged_traverse.terrain.meshes import boxes_mesh
from legged_traverse.utils.known_warnings import quiet_export

REPO = Path(__file__).resolve().parents[1]
WARNING_LINE = re.compile(r"warn|skipping|deprecat|^W\d{4} ", re.IGNORECASE)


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


def test_the_runner_prints_its_networks_only_when_verbose(capsys):
    import legged_traverse.tasks  # noqa: F401
    from legged_traverse.registry import task_registry
    from legged_traverse.runner_factory import make_runner

    env_cfg, train_cfg = task_registry.make_cfgs("go2_flat")
    env_cfg.env.num_envs = 1
    env = task_registry.make_env("go2_flat", env_cfg, device="cpu", verbose=False)
    capsys.readouterr()
    make_runner(env, train_cfg, log_dir=None, device="cpu")
    assert capsys.readouterr().out == ""
    make_runner(env, train_cfg, log_dir=None, device="cpu", verbose=True)
    out = capsys.readouterr().out
    assert "Actor Model" in out and "Critic Model" in out


def test_play_exports_the_student_without_a_warning(tmp_path):
    """The shipped student (a GRU: the export's worst case), every Python warning shown (-W default)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONWARNINGS"}
    done = subprocess.run(
        [sys.executable, "-W", "default", "play.py", "--task", "go2_traverse_student"]
        + ["--load_run", "resources/policies/go2_traverse_student", "--num_envs", "2", "--steps", "2"]
        + ["--device", "cpu", "--logs_root", str(tmp_path)],
        cwd=REPO,
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    noisy = [ln for ln in (done.stdout + done.stderr).splitlines() if WARNING_LINE.search(ln)]
    assert not noisy, noisy
    assert "Model:" not in done.stdout and "Resolved observation sets" not in done.stdout  # no --verbose
    exported = tmp_path / "go2_traverse_student" / "exported"
    assert all((exported / f).is_file() for f in ("policy.pt", "policy.onnx", "policy.onnx.data", "policy.json"))


def test_quiet_export_hides_only_the_known_warnings():
    torch_log = logging.getLogger("torch.onnx._internal.exporter._registration")
    skipping = logging.makeLogRecord(
        {"msg": "torchvision is not installed. Skipping %s", "args": ("torchvision::nms",)}
    )
    other = logging.makeLogRecord({"msg": "torchvision is installed"})
    jit = "`torch.jit.script` is deprecated. Please switch to `torch.compile` or `torch.export`."
    flat = (
        "The tensor attributes self.gru._flat_weights[0], self.gru._flat_weights[1] were assigned during export. "
        "Such attributes must be registered as buffers"
    )
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with quiet_export():
            warnings.warn(jit, DeprecationWarning, stacklevel=1)
            warnings.warn(flat, UserWarning, stacklevel=1)
            warnings.warn("something else", UserWarning, stacklevel=1)
            assert not torch_log.filter(skipping) and torch_log.filter(other)
        warnings.warn(flat, UserWarning, stacklevel=1)  # after the export: shown again
    assert [str(w.message) for w in caught] == ["something else", flat]
    assert torch_log.filter(skipping)  # the log filter is gone again
