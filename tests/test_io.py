"""Tests for legged_traverse.utils.io."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
import torch

from legged_traverse.utils.io import atomic_torch_save, save_yaml_or_json


class _Unpicklable:
    """Raises during pickling, i.e. after torch.save has already started writing."""

    def __reduce__(self) -> tuple:
        raise RuntimeError("cannot pickle this")


def _listing(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir())


def test_atomic_torch_save_loadable(tmp_path: Path) -> None:
    path = tmp_path / "model_1.pt"
    obj = {"weights": torch.arange(10.0), "iter": 1, "nested": {"opt": [torch.ones(2, 2)]}}
    result = atomic_torch_save(obj, path)
    assert result == path
    loaded = torch.load(path, weights_only=True)
    torch.testing.assert_close(loaded["weights"], obj["weights"])
    torch.testing.assert_close(loaded["nested"]["opt"][0], torch.ones(2, 2))
    assert loaded["iter"] == 1
    assert _listing(tmp_path) == ["model_1.pt"]


def test_atomic_torch_save_overwrites(tmp_path: Path) -> None:
    path = tmp_path / "model.pt"
    atomic_torch_save({"v": 1}, path)
    atomic_torch_save({"v": 2}, str(path))
    assert torch.load(path, weights_only=True) == {"v": 2}
    assert _listing(tmp_path) == ["model.pt"]


def test_atomic_torch_save_failure_keeps_previous_file(tmp_path: Path) -> None:
    path = tmp_path / "model.pt"
    atomic_torch_save({"v": 1, "t": torch.zeros(1000)}, path)
    before = path.read_bytes()
    # The tensor is large enough that torch.save has written data before reaching the bad object.
    with pytest.raises(RuntimeError, match="cannot pickle"):
        atomic_torch_save({"t": torch.ones(100_000), "bad": _Unpicklable()}, path)
    assert path.read_bytes() == before
    assert _listing(tmp_path) == ["model.pt"]


def test_atomic_torch_save_failure_without_previous_file(tmp_path: Path) -> None:
    path = tmp_path / "model.pt"
    with pytest.raises(RuntimeError):
        atomic_torch_save([_Unpicklable()], path)
    assert not path.exists()
    assert _listing(tmp_path) == []


def test_atomic_torch_save_creates_parents_and_sane_mode(tmp_path: Path) -> None:
    path = tmp_path / "a" / "b" / "model.pt"
    atomic_torch_save(1, path)
    assert torch.load(path, weights_only=True) == 1
    if os.name == "posix":
        umask = os.umask(0o022)
        os.umask(umask)
        assert path.stat().st_mode & 0o777 == 0o666 & ~umask


def test_atomic_torch_save_into_directory_raises(tmp_path: Path) -> None:
    with pytest.raises(IsADirectoryError):
        atomic_torch_save(1, tmp_path)


def test_save_yaml_or_json(tmp_path: Path) -> None:
    path = tmp_path / "cfg" / "config.json"
    data = {"env": {"num_envs": 4096, "dims": [1, 2]}, "path": Path("/x/y"), "dtype": torch.float32}
    save_yaml_or_json(data, path)
    text = path.read_text()
    assert text.endswith("\n") and '\n  "env": {' in text  # indent 2
    loaded = json.loads(text)
    assert loaded == {"env": {"num_envs": 4096, "dims": [1, 2]}, "path": "/x/y", "dtype": "torch.float32"}
    assert _listing(path.parent) == ["config.json"]


def test_save_yaml_or_json_failure_keeps_previous_file(tmp_path: Path) -> None:
    path = tmp_path / "config.json"
    save_yaml_or_json({"a": 1}, path)
    circular: dict = {}
    circular["self"] = circular
    with pytest.raises(ValueError):
        save_yaml_or_json(circular, path)
    assert json.loads(path.read_text()) == {"a": 1}
    assert _listing(tmp_path) == ["config.json"]
