"""The Unitree Go2: its model, bodies, joints, standing pose and PD gains, and the base env config on it.

Every task on the Go2 subclasses :class:`Go2Cfg` (or reads the constants) instead of another task's config. The
figures are the robot's published parameters that ``resources/robots/go2/go2.xml`` is built from; the gains are the
policies' (legged_gym's Go2 recipe), the same for every joint.
"""

from __future__ import annotations

import os

from legged_traverse.envs.base_config import LeggedRobotCfg
from legged_traverse.paths import ROBOTS_DIR

MJCF = os.path.join(ROBOTS_DIR, "go2", "go2.xml")
LEGS = ("FL", "FR", "RL", "RR")  # the model's order (Unitree's SDK counts FR, FL, RR, RL)
JOINT_PARTS = ("hip", "thigh", "calf")  # per leg: abduction, hip flexion, knee
JOINTS = [f"{leg}_{part}_joint" for leg in LEGS for part in JOINT_PARTS]  # the actuators' order
HIP_JOINTS = [f"{leg}_hip_joint" for leg in LEGS]  # abduction joints, FL, FR, RL, RR (the hip_position reward's)

# The bodies by kind; LINK_BODIES (every body with a contact sensor) lists them kind by kind.
LINK_GROUPS = {"base": ["base"], **{part: [f"{leg}_{part}" for leg in LEGS] for part in (*JOINT_PARTS, "foot")}}
LINK_BODIES = [body for bodies in LINK_GROUPS.values() for body in bodies]
FOOT_BODIES = LINK_GROUPS["foot"]

# The common RL standing pose [rad]; with kp = 20 the Go2's "home" pose (0, 0.9, -1.8) sags onto its rear knees.
DEFAULT_JOINT_ANGLES = {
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
STIFFNESS = dict.fromkeys(JOINTS, 20.0)  # PD kp [N m/rad] per joint
DAMPING = dict.fromkeys(JOINTS, 0.5)  # PD kd [N m s/rad] per joint
TORQUE_LIMITS = {"hip": 23.7, "thigh": 23.7, "calf": 45.43}  # [N m] per joint part: the model's forcerange
SPAWN_POS = [0.0, 0.0, 0.34]  # [m] base position at a reset, feet just above the floor in the standing pose


class Go2Cfg(LeggedRobotCfg):
    """The base env config on the Go2: its model, bodies, pose and gains. Tasks on the Go2 subclass it."""

    class init_state(LeggedRobotCfg.init_state):
        pos = SPAWN_POS
        default_joint_angles = DEFAULT_JOINT_ANGLES

    class control(LeggedRobotCfg.control):
        stiffness = STIFFNESS
        damping = DAMPING

    class asset(LeggedRobotCfg.asset):
        file = MJCF
        link_bodies = LINK_BODIES
        foot_bodies = FOOT_BODIES
        hip_joints = HIP_JOINTS
        penalize_contacts_on = ["thigh", "calf"]  # substrings of link bodies (legged_gym's Go2)
        terminate_after_contacts_on = ["base"]
