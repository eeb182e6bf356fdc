"""The traverse tasks: a Go2 walking into an obstacle it cannot see (paper §II).

The env (:mod:`.traverse_robot`), its reward, observation and termination terms (:mod:`.rewards`,
:mod:`.observations`, :mod:`.terminations`), the collision domain and labels (:mod:`.collision`), the teacher's
configs (:mod:`.go2_traverse_config`) and the student's (:mod:`.go2_traverse_student_config`). Importing the package
registers the terms and the tasks ``go2_traverse`` and ``go2_traverse_student``.
"""

import legged_traverse.tasks.traverse.observations  # noqa: F401  (registers the collision observation terms)
import legged_traverse.tasks.traverse.rewards  # noqa: F401  (registers the Table III reward terms)
import legged_traverse.tasks.traverse.terminations  # noqa: F401  (registers the lane and stall rules)
from legged_traverse.registry import task_registry
from legged_traverse.tasks.traverse.go2_traverse_config import Go2TraverseCfg, Go2TraverseCfgPPO
from legged_traverse.tasks.traverse.go2_traverse_student_config import Go2TraverseStudentCfg, Go2TraverseStudentCfgPPO
from legged_traverse.tasks.traverse.traverse_robot import LeggedTraverse

task_registry.register("go2_traverse", LeggedTraverse, Go2TraverseCfg, Go2TraverseCfgPPO)
task_registry.register("go2_traverse_student", LeggedTraverse, Go2TraverseStudentCfg, Go2TraverseStudentCfgPPO)
