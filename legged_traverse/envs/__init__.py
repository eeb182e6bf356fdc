"""Registers the built-in tasks."""

import legged_traverse.envs.rewards_traverse  # noqa: F401  (registers the Table III reward terms)
from legged_traverse.envs.go2.go2_flat_config import Go2FlatCfg, Go2FlatCfgPPO
from legged_traverse.envs.go2.go2_traverse_config import (
    Go2TraverseCfg,
    Go2TraverseCfgPPO,
    Go2TraverseStudentCfg,
    Go2TraverseStudentCfgPPO,
)
from legged_traverse.envs.go2.go2_traverse_variants import (
    Go2TraverseBaselineCfgPPO,
    Go2TraverseStudentWoHoCfgPPO,
    Go2TraverseWoColCfgPPO,
    Go2TraverseWoRvCfg,
    Go2TraverseWoRvCfgPPO,
)
from legged_traverse.envs.legged_robot import LeggedRobot
from legged_traverse.envs.traverse.traverse_robot import LeggedTraverse
from legged_traverse.registry import task_registry

task_registry.register("go2_flat", LeggedRobot, Go2FlatCfg, Go2FlatCfgPPO)
task_registry.register("go2_traverse", LeggedTraverse, Go2TraverseCfg, Go2TraverseCfgPPO)
task_registry.register("go2_traverse_student", LeggedTraverse, Go2TraverseStudentCfg, Go2TraverseStudentCfgPPO)
# Table II's ablations and baseline (docs/guides/ablations.md)
task_registry.register("go2_traverse_wo_rv", LeggedTraverse, Go2TraverseWoRvCfg, Go2TraverseWoRvCfgPPO)
task_registry.register("go2_traverse_wo_col", LeggedTraverse, Go2TraverseCfg, Go2TraverseWoColCfgPPO)
task_registry.register(
    "go2_traverse_student_wo_ho", LeggedTraverse, Go2TraverseStudentCfg, Go2TraverseStudentWoHoCfgPPO
)
task_registry.register("go2_traverse_baseline", LeggedTraverse, Go2TraverseCfg, Go2TraverseBaselineCfgPPO)
