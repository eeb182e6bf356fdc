"""Unitree Go2 on flat ground: the proprioceptive walking task ``go2_flat``."""

from __future__ import annotations

from legged_traverse.envs.base_config import LeggedRobotCfgPPO
from legged_traverse.robots.go2 import Go2Cfg


class Go2FlatCfg(Go2Cfg):
    """Env config of ``go2_flat``: the Go2 on flat ground, tracking velocity commands (legged_gym's rewards)."""

    class rewards(Go2Cfg.rewards):
        class dof_pos_limits(Go2Cfg.rewards.dof_pos_limits):
            weight = -10.0


class Go2FlatCfgPPO(LeggedRobotCfgPPO):
    """Train config of ``go2_flat``: PPO with MLP actor and critic."""

    class runner(LeggedRobotCfgPPO.runner):
        experiment_name = "go2_flat"
        max_iterations = 1500
