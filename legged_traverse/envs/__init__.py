"""Registers the built-in tasks."""

from legged_traverse.envs.go2.go2_flat_config import Go2FlatCfg, Go2FlatCfgPPO
from legged_traverse.envs.go2.go2_traverse_config import Go2TraverseCfg, Go2TraverseCfgPPO
from legged_traverse.envs.legged_robot import LeggedRobot
from legged_traverse.envs.traverse.traverse_robot import LeggedTraverse
from legged_traverse.registry import task_registry

task_registry.register("go2_flat", LeggedRobot, Go2FlatCfg, Go2FlatCfgPPO)
task_registry.register("go2_traverse", LeggedTraverse, Go2TraverseCfg, Go2TraverseCfgPPO)
