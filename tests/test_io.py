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


def test_temporary_file_of_a_dead_writer_is_removed_at_once(tmp_path: Path) -> None:
    """A save killed a moment ago leaves its .tmp; the next start removes it whatever its age, as its pid is gone."""
    import subprocess
    import sys

    from rsl_ext.io import _writer_tag, remove_stale_temps

    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    dead_pid = int(dead.stdout)
    host = _writer_tag().rsplit("-", 1)[0]
    killed = tmp_path / f".model_5.pt.{host}-{dead_pid}.abc_12.tmp"  # its writer has exited
    running = tmp_path / f".model_6.pt.{_writer_tag()}.def_34.tmp"  # this process: a write in progress
    elsewhere = tmp_path / f".model_7.pt.other-host-{dead_pid}.ghi_56.tmp"  # another machine's pid: cannot tell
    for f in (killed, running, elsewhere):
        f.write_bytes(b"x")
    assert remove_stale_temps(tmp_path) == [killed]
    assert running.exists() and elsewhere.exists()


def test_atomic_write_names_its_temporary_file_after_the_writer(tmp_path: Path, monkeypatch) -> None:
    from rsl_ext import io as rsl_io

    seen = []
    real_mkstemp = rsl_io.tempfile.mkstemp

    def spy(*args, **kwargs):
        fd, name = real_mkstemp(*args, **kwargs)
        seen.append(Path(name).name)
        return fd, name

    monkeypatch.setattr(rsl_io.tempfile, "mkstemp", spy)
    atomic_torch_save({"v": 1}, tmp_path / "model_1.pt")
    assert seen and seen[0].startswith(f".model_1.pt.{rsl_io._writer_tag()}.") and seen[0].endswith(".tmp")
    assert not rsl_io.written_by_dead_process(seen[0])  # this process is alive
