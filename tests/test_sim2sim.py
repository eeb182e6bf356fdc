"""Deployment path: play.py exports ONNX + policy.json; sim2sim.py drives them in plain C MuJoCo without torch.
The shipped go2_flat policy (trained on MuJoCo-Warp) must walk in C MuJoCo; a student of go2_traverse must run
on every obstacle; a teacher (privileged inputs) or a metadata mismatch is refused with one line."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
pytest.importorskip("onnxruntime")


def sh(*args: str, ok: bool = True) -> subprocess.CompletedProcess:
    out = subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True, timeout=600)
    if ok:
        assert out.returncode == 0, out.stderr[-3000:]
    return out


def sim2sim(*args: str, ok: bool = True) -> subprocess.CompletedProcess:
    return sh("-m", "legged_traverse.scripts.sim2sim", *args, ok=ok)


def test_shipped_flat_policy_walks_in_plain_mujoco(tmp_path):
    sh(
        "play.py",
        "--task",
        "go2_flat",
        "--load_run",
        "resources/policies/go2_flat",
        "--num_envs",
        "2",
        "--steps",
        "2",
        "--device",
        "cpu",
        "--logs_root",
        str(tmp_path),
    )
    exported = tmp_path / "go2_flat" / "exported"
    meta = json.loads((exported / "policy.json").read_text())
    assert meta["inputs"] == ["obs"] and meta["joint_names"][0] == "FL_hip_joint" and meta["control_hz"] == 50.0
    out = sim2sim("--policy", str(exported / "policy.onnx"), "--obstacle", "none", "--seconds", "6")
    result = json.loads(out.stdout.strip().splitlines()[-1])["flat"]
    assert result["passed"] and not result["fell"] and result["max_x"] > 3.0  # ~0.8 m/s for 6 s

    narrow = tmp_path / "narrow"  # the same walk, judged with a lane no robot stays in: it fails by leaving it
    narrow.mkdir()
    for f in ("policy.onnx", "policy.onnx.data"):
        shutil.copy(exported / f, narrow / f)
    (narrow / "policy.json").write_text(json.dumps({**meta, "lane_half_width": 1e-4}))
    out = sim2sim("--policy", str(narrow / "policy.onnx"), "--obstacle", "none", "--seconds", "6")
    result = json.loads(out.stdout.strip().splitlines()[-1])["flat"]
    assert result["left_lane"] and not result["passed"] and "left the lane" in out.stdout

    bad = tmp_path / "bad"
    bad.mkdir()
    shutil.copy(exported / "policy.onnx", bad / "policy.onnx")
    shutil.copy(exported / "policy.onnx.data", bad / "policy.onnx.data")
    meta["joint_names"] = list(reversed(meta["joint_names"]))
    (bad / "policy.json").write_text(json.dumps(meta))
    out = sim2sim("--policy", str(bad / "policy.onnx"), "--obstacle", "none", ok=False)
    assert out.returncode == 1 and out.stderr.strip().startswith("error:") and "joint order" in out.stderr

    # the stops of issue 28, each one line: the weights file missing, a truncated policy.json, a speed that is NaN
    lone = tmp_path / "lone"
    lone.mkdir()
    shutil.copy(exported / "policy.onnx", lone / "policy.onnx")
    shutil.copy(exported / "policy.json", lone / "policy.json")
    out = sim2sim("--policy", str(lone / "policy.onnx"), "--obstacle", "none", "--seconds", "0.1", ok=False)
    assert one_line(out) and "policy.onnx.data, the file its weights are in, is not beside it" in out.stderr
    cut = tmp_path / "cut"
    shutil.copytree(exported, cut)
    text = (cut / "policy.json").read_text()
    (cut / "policy.json").write_text(text[: len(text) // 2])
    out = sim2sim("--policy", str(cut / "policy.onnx"), "--obstacle", "none", ok=False)
    assert one_line(out) and f"{cut / 'policy.json'} is not valid JSON" in out.stderr
    out = sim2sim("--policy", str(exported / "policy.onnx"), "--speed", "nan", ok=False)
    assert one_line(out) and "--speed = nan is outside its range" in out.stderr


def one_line(out: subprocess.CompletedProcess) -> bool:
    """A failed run that printed exactly one ``error: ...`` line and no traceback."""
    lines = [ln for ln in out.stderr.splitlines() if ln.strip()]
    return out.returncode == 1 and len(lines) == 1 and lines[0].startswith("error: ")


def test_student_export_runs_on_every_obstacle_and_teacher_is_refused(tmp_path):
    logs = str(tmp_path)
    common = ["--num_envs", "4", "--max_iterations", "1", "--device", "cpu", "--logs_root", logs]
    sh("train.py", "--task", "go2_traverse", *common)
    teacher_run = next((tmp_path / "go2_traverse").iterdir())
    sh("train.py", "--task", "go2_traverse_student", "--teacher_run", str(teacher_run), *common)
    sh(
        "play.py",
        "--task",
        "go2_traverse_student",
        "--num_envs",
        "2",
        "--steps",
        "3",
        "--device",
        "cpu",
        "--logs_root",
        logs,
    )
    exported = tmp_path / "go2_traverse_student" / "exported"
    meta = json.loads((exported / "policy.json").read_text())
    assert meta["inputs"] == ["obs", "history_in", "h_in"] and meta["observation"]["history_length"] == 10
    assert set(meta["obstacles"]) == {"highland", "barrier", "tunnel", "crack"}
    assert meta["lane_half_width"] == 0.75
    out = sim2sim("--policy", str(exported / "policy.onnx"), "--obstacle", "all", "--seconds", "1")
    results = json.loads(out.stdout.strip().splitlines()[-1])
    assert set(results) == {"highland", "barrier", "tunnel", "crack"}

    sh("play.py", "--task", "go2_traverse", "--num_envs", "2", "--steps", "2", "--device", "cpu", "--logs_root", logs)
    out = sim2sim("--policy", str(tmp_path / "go2_traverse" / "exported" / "policy.onnx"), ok=False)
    assert out.returncode == 1 and "privileged" in out.stderr
