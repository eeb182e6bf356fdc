"""The ``go2_flat`` task: the base env with the Go2 on flat ground.

The env is :class:`~legged_traverse.envs.legged_robot.LeggedRobot`; its configs are in
:mod:`legged_traverse.tasks.flat.go2_flat_config`.
"""

from legged_traverse.envs.legged_robot import LeggedRobot
from legged_traverse.tasks.flat.go2_flat_config import Go2FlatCfg, Go2FlatCfgPPO

TASKS = {"go2_flat": (LeggedRobot, Go2FlatCfg, Go2FlatCfgPPO)}
