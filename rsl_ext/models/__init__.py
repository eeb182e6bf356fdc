"""The networks: teacher and student policies, and the estimators they are built from."""

from rsl_ext.models.estimators import CollisionEstimator, HistoryCNN, mlp
from rsl_ext.models.student import StudentExport, StudentModel
from rsl_ext.models.teacher import TeacherModel

__all__ = ["CollisionEstimator", "HistoryCNN", "StudentExport", "StudentModel", "TeacherModel", "mlp"]
