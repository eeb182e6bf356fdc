"""The base env that every task builds on, its config and its generic terms.

:class:`~legged_traverse.envs.legged_robot.LeggedRobot`, its config (``base_config``) and the generic terms
(``rewards``, ``observations``, ``commands``, ``events``). It registers no task: the tasks live in
:mod:`legged_traverse.tasks`.
"""
