"""``--import MODULE`` (issue 30, item 7): a task registered in a user's own module, outside the package, is trained
through train.py's ``main``; a module that is not there is a one-line error. In-process, CPU Warp, the flat scene."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from legged_traverse.registry import task_registry
from legged_traverse.scripts import train
from legged_traverse.utils.cli import import_user_module
from legged_traverse.utils.runs import checkpoints, list_runs

REPO = Path(__file__).resolve().parents[1]

# A user's module: a flat-ground task of their own, registered at import (the only way train.py can see it).
USER_MODULE = """
import legged_traverse.tasks  # noqa: F401
from legged_traverse.registry import task_registry

_, FlatCfg, FlatCfgPPO = (lambda s: (s.env_class, s.env_cfg_class, s.train_cfg_class))(task_registry.spec("go2_flat"))


class MyCfg(FlatCfg):
    pass


class MyCfgPPO(FlatCfgPPO):
    class runner(FlatCfgPPO.runner):
        experiment_name = "{task}"


task_registry.register("{task}", task_registry.spec("go2_flat").env_class, MyCfg, MyCfgPPO)
"""


def write_module(folder: Path, name: str, task: str) -> Path:
    path = folder / f"{name}.py"
    path.write_text(textwrap.dedent(USER_MODULE.format(task=task)))
    return path


def train_one_iteration(logs: Path, *args: str) -> None:
    train.main([*args, "--num_envs", "4", "--max_iterations", "1", "--device", "cpu", "--logs_root", str(logs)])


def test_train_sees_a_task_registered_in_a_py_file(tmp_path):
    module = write_module(tmp_path, "my_user_tasks_file", "go2_flat_user_file")
    with pytest.raises(KeyError, match="unknown task 'go2_flat_user_file'"):
        task_registry.spec("go2_flat_user_file")  # not known before the import
    train_one_iteration(tmp_path / "logs", "--import", str(module), "--task", "go2_flat_user_file")
    runs = list_runs(str(tmp_path / "logs" / "go2_flat_user_file"))
    assert len(runs) == 1, runs
    assert checkpoints(str(tmp_path / "logs" / "go2_flat_user_file" / runs[0]))  # it trained and saved
    assert import_user_module(str(module)) is sys.modules["my_user_tasks_file"]  # imported once


def test_train_sees_a_task_registered_in_a_module_on_sys_path(tmp_path, monkeypatch):
    write_module(tmp_path, "my_user_tasks_mod", "go2_flat_user_mod")
    monkeypatch.syspath_prepend(str(tmp_path))
    args = train.build_parser().parse_args(["--import", "my_user_tasks_mod", "--task", "go2_flat_user_mod"])
    assert args.imports == ["my_user_tasks_mod"]
    assert task_registry.spec("go2_flat_user_mod").env_cfg_class.__module__ == "my_user_tasks_mod"


@pytest.mark.parametrize(
    ("script", "module", "message"),
    [
        ("train.py", "no_such_user_module", "error: --import no_such_user_module: no module named"),
        ("play.py", "no_such_user_module.tasks", "error: --import no_such_user_module.tasks: no module named"),
        ("train.py", "missing_user_tasks.py", "error: --import missing_user_tasks.py: no such file"),
    ],
)
def test_a_missing_module_is_a_one_line_error(tmp_path, script, module, message):
    p = subprocess.run(
        [sys.executable, str(REPO / script), "--import", module, "--device", "cpu", "--logs_root", str(tmp_path)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 1, p.stderr
    lines = [ln for ln in p.stderr.splitlines() if ln.startswith("error") or "Traceback" in ln]
    assert len(lines) == 1 and lines[0].startswith(message), p.stderr


def test_an_error_inside_the_module_keeps_its_traceback(tmp_path):
    (tmp_path / "broken_user_tasks.py").write_text("import no_such_dependency_of_the_user\n")
    with pytest.raises(ModuleNotFoundError, match="no_such_dependency_of_the_user"):
        train.build_parser().parse_args(["--import", str(tmp_path / "broken_user_tasks.py")])
    assert "broken_user_tasks" not in sys.modules
