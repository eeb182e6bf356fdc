"""rsl-rl runners for legged_traverse: the PPO runner with its checkpoint rules, and the teacher and student runners."""

from rsl_ext.runners.on_policy_runner import CheckpointError, LeggedOnPolicyRunner
from rsl_ext.runners.student_runner import StudentRunner
from rsl_ext.runners.teacher_runner import TeacherRunner

__all__ = ["CheckpointError", "LeggedOnPolicyRunner", "StudentRunner", "TeacherRunner"]
