"""The task registry: built-in tasks loaded on the first look-up, user tasks beside them, clear errors."""

from __future__ import annotations

import pytest

from legged_traverse.envs.legged_robot import LeggedRobot
from legged_traverse.registry import TaskRegistry, UnknownTaskError
from legged_traverse.tasks import BUILTIN_TASKS
from legged_traverse.tasks.flat.go2_flat_config import Go2FlatCfg, Go2FlatCfgPPO


class MyCfg(Go2FlatCfg):
    pass


def test_the_builtin_tasks_are_there_on_the_first_look_up():
    registry = TaskRegistry()
    assert set(BUILTIN_TASKS) <= set(registry.names)
    assert registry.spec("go2_flat").env_cfg_class is Go2FlatCfg


def test_a_task_registered_under_a_builtin_name_wins_before_or_after_the_first_look_up():
    before = TaskRegistry()
    before.register("go2_flat", LeggedRobot, MyCfg, Go2FlatCfgPPO)  # nothing looked up yet
    assert before.spec("go2_flat").env_cfg_class is MyCfg
    after = TaskRegistry()
    assert after.spec("go2_flat").env_cfg_class is Go2FlatCfg
    after.register("go2_flat", LeggedRobot, MyCfg, Go2FlatCfgPPO)
    assert after.spec("go2_flat").env_cfg_class is MyCfg


def test_unknown_names_and_instances_get_one_clear_error():
    registry = TaskRegistry()
    with pytest.raises(UnknownTaskError, match="unknown task 'nope'; registered tasks: .*go2_flat"):
        registry.spec("nope")
    with pytest.raises(TypeError, match="register classes, not instances"):
        registry.register("mine", LeggedRobot, MyCfg(), Go2FlatCfgPPO)
