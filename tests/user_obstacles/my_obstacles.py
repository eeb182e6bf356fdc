"""A user's own obstacle type and task, defined outside the legged_traverse package (docs/guides/adding_obstacles.md).

Importing this module registers the obstacle type ``stairs`` (defining an ``Obstacle`` subclass does that);
:func:`register` adds the task ``go2_stairs_user``. Train it with::

    import my_obstacles
    from legged_traverse.scripts.train import main
    my_obstacles.register()
    main(["--task=go2_stairs_user", "--num_envs=4096"])
"""

from __future__ import annotations

import torch

import legged_traverse.tasks  # noqa: F401  (registers the built-in tasks and obstacle types)
from legged_traverse.registry import task_registry
from legged_traverse.tasks.traverse.go2_traverse_config import Go2TraverseCfg, Go2TraverseCfgPPO
from legged_traverse.tasks.traverse.traverse_robot import LeggedTraverse
from legged_traverse.terrain.obstacles import Obstacle
from legged_traverse.terrain.obstacles.base import stack_boxes, vec3

TASK = "go2_stairs_user"


class Stairs(Obstacle):
    """Three steps up, straight ahead; the last one is a long landing."""

    name = "stairs"
    num_boxes = 3
    train_range = [0.05, 0.15]
    test_range = [0.10, 0.15]
    measures = "rise of each step [m]"
    harder_when_larger = True  # a higher step is harder
    tread = 0.30  # [m] along x, steps 1 and 2
    landing = 2.0  # [m] along x, the top step
    width = 3.0  # [m] along y: too wide to walk around

    def boxes(self, value: torch.Tensor, side: torch.Tensor, start_x: float):
        rise = value.clamp(min=1e-3)  # (n,)
        lengths = [self.tread, self.tread, self.landing]
        out, x = [], start_x
        for k, length in enumerate(lengths):
            top = rise * (k + 1)  # step k stands on the ground, its top at (k + 1) x rise
            out.append((vec3(value, x + length / 2, 0.0, top / 2), vec3(value, length / 2, self.width / 2, top / 2)))
            x += length
        return stack_boxes(*out)  # each (n, 3, 3)


class Go2StairsCfg(Go2TraverseCfg):
    class obstacles(Go2TraverseCfg.obstacles):
        proportions = {"stairs": 1.0, "tunnel": 1.0}


class Go2StairsCfgPPO(Go2TraverseCfgPPO):
    class runner(Go2TraverseCfgPPO.runner):
        experiment_name = "go2_stairs_user"


def register() -> str:
    """Register the task (safe to call again: the entry is simply replaced). Returns the task name."""
    task_registry.register(TASK, LeggedTraverse, Go2StairsCfg, Go2StairsCfgPPO)
    return TASK
