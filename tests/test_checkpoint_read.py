"""A checkpoint written on a GPU machine reads on a machine without CUDA (the chunked GPU workflow brings them here)."""

from __future__ import annotations

import torch
import torch.serialization as serialization

from rsl_ext.runners.on_policy_runner import load_checkpoint_file


def _save_as_if_on_cuda(obj, path) -> None:
    """torch.save with every storage tagged "cuda:0", as a GPU run's checkpoint is."""
    entry = (-100, lambda storage: "cuda:0", lambda storage, location: None)
    serialization.register_package(*entry)
    try:
        torch.save(obj, path)
    finally:
        serialization._package_registry.remove(entry)


def test_a_gpu_checkpoint_reads_without_cuda(tmp_path):
    path = str(tmp_path / "model_7.pt")
    _save_as_if_on_cuda({"actor_state_dict": {"w": torch.arange(3.0)}, "iter": 7}, path)
    loaded = load_checkpoint_file(path)  # the default reads onto the CPU, whatever this machine has
    assert loaded["iter"] == 7
    torch.testing.assert_close(loaded["actor_state_dict"]["w"], torch.arange(3.0))
    assert loaded["actor_state_dict"]["w"].device.type == "cpu"
