"""torchrun with 2 CPU ranks (gloo): the ranks end with identical policy weights, their parameters are broadcast once
per run, only rank 0 writes the run, and the run resumes on a different number of ranks."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
from pathlib import Path

import torch

from legged_traverse.sim.warp_init import CPU_NOTE

ROOT = Path(__file__).resolve().parents[1]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_two_cpu_ranks_stay_in_sync_and_resume_on_one(tmp_path):
    logs, dump = tmp_path / "logs", tmp_path / "dump"
    dump.mkdir()
    env = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": str(ROOT)}
    cmd = [
        sys.executable,
        "-m",
        "torch.distributed.run",
        "--nproc_per_node=2",
        "--master_addr=127.0.0.1",
        f"--master_port={_free_port()}",
        str(ROOT / "tests" / "dist_driver.py"),
        "--task",
        "go2_flat",
        "--num_envs",
        "4",
        "--max_iterations",
        "2",
        "--device",
        "cpu",
        "--distributed",
        "--logs_root",
        str(logs),
        "--run_name",
        "dist",
        "--dump_dir",
        str(dump),
    ]
    out = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.count("Synchronizing parameters") == 2  # once per rank and run, not per iteration
    w0, w1 = torch.load(dump / "rank0.pt"), torch.load(dump / "rank1.pt")
    assert w0.keys() == w1.keys()
    for k in w0:
        torch.testing.assert_close(w0[k], w1[k], rtol=0, atol=1e-6, msg=f"ranks differ in {k}")

    runs = [d for d in (logs / "go2_flat").iterdir() if d.is_dir()]
    assert len(runs) == 1  # rank 1 created nothing
    assert sorted(p.name for p in runs[0].glob("model_*.pt")) == ["model_2.pt"]  # 2 updates
    assert json.loads((runs[0] / "train_cfg.json").read_text())["world_size"] == 2
    saved = torch.load(runs[0] / "model_2.pt", weights_only=False)["actor_state_dict"]
    for k in w0:
        torch.testing.assert_close(saved[k], w0[k], rtol=0, atol=1e-6)

    # resume the 2-rank run on one process
    resume = [
        sys.executable,
        str(ROOT / "train.py"),
        "--task",
        "go2_flat",
        "--num_envs",
        "4",
        "--max_iterations",
        "1",
        "--device",
        "cpu",
        "--logs_root",
        str(logs),
        "--resume",
        "--run_name",
        "single",
    ]
    out = subprocess.run(resume, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    assert "resuming from" in out.stdout and "model_2.pt" in out.stdout


def test_distributed_flag_without_torchrun_is_a_clear_error(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("RANK", "WORLD_SIZE", "LOCAL_RANK")}
    out = subprocess.run(
        [sys.executable, str(ROOT / "train.py"), "--distributed", "--device", "cpu", "--logs_root", str(tmp_path)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode != 0
    lines = [ln for ln in out.stderr.splitlines() if ln.strip() and not ln.startswith(CPU_NOTE)]
    assert len(lines) == 1 and lines[0].startswith("error:") and "torchrun" in lines[0]
