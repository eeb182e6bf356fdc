"""rsl-rl algorithm extensions: PPO with the teacher's auxiliary losses, and the schedules of their coefficients."""

from rsl_ext.algorithms.ppo_aux import PPOAux
from rsl_ext.algorithms.schedules import schedule_value

__all__ = ["PPOAux", "schedule_value"]
