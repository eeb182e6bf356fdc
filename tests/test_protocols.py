"""The task capability protocols (legged_traverse/tasks/protocols.py): which envs and configs qualify."""

from __future__ import annotations

import types

import pytest
import torch

from legged_traverse.registry import task_registry
from legged_traverse.tasks.protocols import CollisionTask, ObstacleTask, ObstacleTaskCfg
from rsl_ext.runners.teacher_runner import LinkNamedEnv


def test_a_namespace_with_the_members_qualifies_without_inheriting():
    course_only = types.SimpleNamespace(course=object())
    full = types.SimpleNamespace(
        course=object(),
        collision_domain=torch.zeros(1, 2, dtype=torch.bool),
        collision_labels=torch.zeros(1, 3, dtype=torch.bool),
        domain_offsets=torch.zeros(2, 3),
        link_names=["base", "a", "b"],
    )
    assert isinstance(course_only, ObstacleTask) and not isinstance(course_only, CollisionTask)
    assert isinstance(full, CollisionTask) and isinstance(full, ObstacleTask) and isinstance(full, LinkNamedEnv)
    assert not isinstance(types.SimpleNamespace(), ObstacleTask)


@pytest.mark.parametrize(("task", "obstacles"), [("go2_flat", False), ("go2_traverse", True)])
def test_configs_of_the_built_in_tasks(task, obstacles):
    env_cfg, _ = task_registry.make_cfgs(task)
    assert isinstance(env_cfg, ObstacleTaskCfg) == obstacles


@pytest.mark.parametrize(("task", "collisions"), [("go2_flat", False), ("go2_traverse", True)])
def test_envs_of_the_built_in_tasks(task, collisions):
    env_cfg, _ = task_registry.make_cfgs(task)
    env_cfg.env.num_envs = 2
    env = task_registry.make_env(task, env_cfg, verbose=False)
    assert isinstance(env, CollisionTask) == collisions
    assert isinstance(env, ObstacleTask) == collisions
    assert isinstance(env, LinkNamedEnv)
