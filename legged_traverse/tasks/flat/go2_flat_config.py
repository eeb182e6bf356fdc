"""Unitree Go2 on flat ground: the proprioceptive walking task ``go2_flat``."""

from __future__ import annotations

import os

from legged_traverse.envs.base_config import RESOURCES_DIR, LeggedRobotCfg, LeggedRobotCfgPPO

LEGS = ("FL", "FR", "RL", "RR")
GO2_LINKS = ["base"] + [f"{leg}_{part}" for part in ("hip", "thigh", "calf", "foot") for leg in LEGS]


class Go2FlatCfg(LeggedRobotCfg):
    """Env config of ``go2_flat``: the Go2 on flat ground, tracking velocity commands."""

    class env(LeggedRobotCfg.env):
        num_envs = 4096

    class init_state(LeggedRobotCfg.init_state):
        pos = [0.0, 0.0, 0.34]
        # The common RL standing pose; with kp = 20 the Go2's "home" pose (0, 0.9, -1.8) sags onto its rear knees.
        default_joint_angles = {
            "FL_hip_joint": 0.1,
            "FR_hip_joint": -0.1,
            "RL_hip_joint": 0.1,
            "RR_hip_joint": -0.1,
            "FL_thigh_joint": 0.8,
            "FR_thigh_joint": 0.8,
            "RL_thigh_joint": 1.0,
            "RR_thigh_joint": 1.0,
            "FL_calf_joint": -1.5,
            "FR_calf_joint": -1.5,
            "RL_calf_joint": -1.5,
            "RR_calf_joint": -1.5,
        }

    class control(LeggedRobotCfg.control):
        stiffness = 20.0
        damping = 0.5
        action_scale = 0.25
        decimation = 4

    class asset(LeggedRobotCfg.asset):
        file = os.path.join(RESOURCES_DIR, "robots", "go2", "go2.xml")
        link_bodies = GO2_LINKS
        foot_bodies = [f"{leg}_foot" for leg in LEGS]
        hip_joints = [f"{leg}_hip_joint" for leg in LEGS]  # FL, FR, RL, RR (the hip_position reward's order)
        penalize_contacts_on = ["thigh", "calf"]
        terminate_after_contacts_on = ["base"]

    class rewards(LeggedRobotCfg.rewards):
        class scales(LeggedRobotCfg.rewards.scales):
            dof_pos_limits = -10.0


class Go2FlatCfgPPO(LeggedRobotCfgPPO):
    """Train config of ``go2_flat``: PPO with MLP actor and critic."""

    class runner(LeggedRobotCfgPPO.runner):
        experiment_name = "go2_flat"
        max_iterations = 1500
