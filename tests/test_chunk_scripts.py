"""The GPU-workflow shell scripts (tools/): ab_chunk.sh runs two arms, each with its own settings, and resumes them."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tarfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SCRIPT = "tools/ab_chunk.sh"


def ab_chunk(tmp: Path, out: str, mode: str, *extra: str, **env_vars: str) -> subprocess.CompletedProcess:
    env = dict(
        os.environ,
        **env_vars,
        OUT=str(tmp / out),
        AB_ROOT=str(tmp / "root"),
        ARM_B="--set env.rewards.feet_air_time.weight=2.5",
        PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",  # the python of this venv
        OMP_NUM_THREADS="1",
    )
    args = ["bash", SCRIPT, "go2_flat", "60", mode, "--num_envs", "4", "--max_iterations", "2", "--device", "cpu"]
    return subprocess.run([*args, *extra], cwd=REPO, env=env, capture_output=True, text=True, timeout=600)


def arm_files(out: Path, arm: str) -> tuple[list[str], dict, str]:
    parts = sorted(p.name for p in (out / arm).glob("model_*.pt.part_*"))
    with tarfile.open(out / arm / "meta.tgz") as tar:
        env_cfg = json.load(tar.extractfile("./env_cfg.json"))
        log = tar.extractfile("./train.log").read().decode()
    return parts, env_cfg, log


def test_two_arms_get_their_own_settings_and_resume(tmp_path):
    first = ab_chunk(tmp_path, "out1", "new")
    assert first.returncode == 0, first.stdout[-2000:] + first.stderr[-2000:]
    for arm, air_time in (("a", 1.0), ("b", 2.5)):
        parts, env_cfg, _ = arm_files(tmp_path / "out1", arm)
        assert parts and parts[0].endswith(".part_aa"), parts
        assert env_cfg["rewards"]["feet_air_time"]["weight"] == air_time
    first_it = int(arm_files(tmp_path / "out1", "b")[0][0].split("_")[1].split(".")[0])

    second = ab_chunk(tmp_path, "out2", "resume", "--set", "env.rewards.feet_air_time.weight=2.5")
    assert second.returncode == 0, second.stdout[-2000:] + second.stderr[-2000:]
    parts, env_cfg, log = arm_files(tmp_path / "out2", "b")
    assert int(parts[0].split("_")[1].split(".")[0]) > first_it
    assert "resuming from" in log


def test_both_new_arms_start_from_ab_from_when_it_is_set(tmp_path):
    p = ab_chunk(tmp_path, "out", "new", AB_FROM="resources/policies/go2_flat")
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    for arm in ("a", "b"):
        assert "resuming from" in arm_files(tmp_path / "out", arm)[2]


def test_the_shell_scripts_live_outside_the_package():
    from legged_traverse.paths import TOOLS_DIR

    assert not list((REPO / "legged_traverse").rglob("*.sh"))
    assert {p.name for p in Path(TOOLS_DIR).glob("*.sh")} == {"ab_chunk.sh", "train_chunk.sh", "speed_figures.sh"}


def test_a_wrong_mode_prints_the_usage(tmp_path):
    p = ab_chunk(tmp_path, "out", "again")
    assert p.returncode == 2
    assert p.stderr.startswith("usage: ") and len(p.stderr.splitlines()) == 1, p.stderr
