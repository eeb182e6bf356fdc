"""The traverse tasks: a Go2 walking into an obstacle it cannot see (paper §II).

The env (:mod:`.traverse_robot`), its reward, observation and termination terms (:mod:`.rewards`,
:mod:`.observations`, :mod:`.terminations`), the collision domain and labels (:mod:`.collision`), the teacher's
configs (:mod:`.go2_traverse_config`) and the student's (:mod:`.go2_traverse_student_config`). Importing the package
registers the terms; ``TASKS`` lists ``go2_traverse``, ``go2_traverse_student`` and Table II's ablations and baseline
(:mod:`.go2_traverse_variants`, docs/guides/ablations.md).
"""

import legged_traverse.tasks.traverse.observations  # noqa: F401  (registers the collision observation terms)
import legged_traverse.tasks.traverse.rewards  # noqa: F401  (registers the Table III reward terms)
import legged_traverse.tasks.traverse.terminations  # noqa: F401  (registers the lane and stall rules)
from legged_traverse.tasks.traverse.go2_traverse_config import Go2TraverseCfg, Go2TraverseCfgPPO
from legged_traverse.tasks.traverse.go2_traverse_student_config import Go2TraverseStudentCfg, Go2TraverseStudentCfgPPO
from legged_traverse.tasks.traverse.go2_traverse_variants import (
    Go2TraverseBaselineCfgPPO,
    Go2TraverseStudentWoHoCfgPPO,
    Go2TraverseStudentWoImaginationCfgPPO,
    Go2TraverseWoColCfgPPO,
    Go2TraverseWoHoCfgPPO,
    Go2TraverseWoRvCfg,
    Go2TraverseWoRvCfgPPO,
)
from legged_traverse.tasks.traverse.traverse_robot import LeggedTraverse

TASKS = {
    "go2_traverse": (LeggedTraverse, Go2TraverseCfg, Go2TraverseCfgPPO),
    "go2_traverse_student": (LeggedTraverse, Go2TraverseStudentCfg, Go2TraverseStudentCfgPPO),
    # Table II's ablations and baseline, and the student without the imagination model
    "go2_traverse_wo_rv": (LeggedTraverse, Go2TraverseWoRvCfg, Go2TraverseWoRvCfgPPO),
    "go2_traverse_wo_col": (LeggedTraverse, Go2TraverseCfg, Go2TraverseWoColCfgPPO),
    "go2_traverse_wo_ho": (LeggedTraverse, Go2TraverseCfg, Go2TraverseWoHoCfgPPO),
    "go2_traverse_student_wo_ho": (LeggedTraverse, Go2TraverseStudentCfg, Go2TraverseStudentWoHoCfgPPO),
    "go2_traverse_student_wo_imagination": (
        LeggedTraverse,
        Go2TraverseStudentCfg,
        Go2TraverseStudentWoImaginationCfgPPO,
    ),
    "go2_traverse_baseline": (LeggedTraverse, Go2TraverseCfg, Go2TraverseBaselineCfgPPO),
}
