"""Deployment metadata written next to an exported policy.

Everything a controller outside this framework needs (joint order, default pose, PD gains, action scale, control
rate, observation layout and scales, recurrent state), plus the obstacle geometry of the test ranges for the
sim-to-sim check.
"""

from __future__ import annotations

import inspect
import os

import torch

import legged_traverse
from legged_traverse.sim.actuators import torque_limits
from legged_traverse.tasks.protocols import ObstacleTask

# What each policy observation term is, in words a deploy loop written from policy.json alone needs.
TERM_MEANINGS = {
    "base_ang_vel": "base angular velocity in the base (body) frame, rad/s: the IMU gyro",
    "projected_gravity": "unit gravity vector in the base frame ((0, 0, -1) standing level)",
    "commands": "(v_x, v_y, yaw rate) command, each times its scale (the term's scale has one per column)",
    "dof_pos": "joint angles minus default_joint_pos, in joint_names order, rad",
    "dof_vel": "joint velocities, rad/s",
    "actions": "the policy's previous output after clipping to clip_actions (before action_scale); zeros at start",
}


def onnx_module(policy) -> torch.nn.Module:
    """``policy.as_onnx()``, the module rsl-rl exports to ONNX, on every rsl-rl-lib 5.5 release.

    5.5.1's ``MLPModel.as_onnx`` requires a ``verbose`` argument, 5.5.2's takes none.
    """
    if "verbose" in inspect.signature(policy.as_onnx).parameters:
        return policy.as_onnx(verbose=False)
    return policy.as_onnx()


def policy_metadata(env, export_inputs: list[str]) -> dict:
    """Metadata of ``env``'s policy observation and control (JSON-serialisable)."""
    c = env.cfg
    group = env.obs_groups["policy"]
    scales = group.term_scales()
    meta = {
        "task_cfg": type(c).__name__,
        "robot_xml": os.path.relpath(c.asset.file, legged_traverse.ROOT_DIR),
        "joint_names": list(env.joint_names),
        "default_joint_pos": env.default_dof_pos.squeeze(0).tolist(),
        "kp": float(c.control.stiffness),
        "kd": float(c.control.damping),
        "pd_law": pd_law(env),
        "solver": solver_settings(env),
        "action_scale": float(c.control.action_scale),
        "clip_actions": float(c.normalization.clip_actions),
        "sim_dt": float(c.sim.dt),
        "decimation": int(c.control.decimation),
        "control_hz": 1.0 / env.policy_dt,
        "init_base_pos": list(c.init_state.pos),
        "floor_friction": float(c.terrain.friction),
        "observation": {
            "terms": [{"name": t, "start": a, "end": b, "scale": scales[t]} for t, a, b in group.layout(env)],
            "clip": float(c.normalization.clip_observations),
            "history_length": int(env.history_length),
        },
        "commands": {
            "heading_stiffness": float(c.commands.heading_stiffness),
            "ang_vel_yaw_limits": list(c.commands.ranges.ang_vel_yaw),
            "lin_vel_x_range": list(c.commands.ranges.lin_vel_x),
            "heading_law": "yaw_rate = clip(heading_stiffness * wrap_to_pi(heading - yaw), *ang_vel_yaw_limits); "
            "heading 0 = the course's +x, the direction the robot starts facing",
        },
        "inputs": export_inputs,
        "episode": episode_rules(env),
    }
    terms = meta["observation"]["terms"]
    meta["observation"]["meanings"] = {t["name"]: TERM_MEANINGS.get(t["name"], "") for t in terms}
    if int(env.history_length):
        meta["observation"]["history"] = (
            "history_in holds the last history_length policy observations before this step, oldest first; at start "
            "fill it with copies of the first observation. The ONNX appends the current observation itself and "
            "returns the updated window as history_out: feed it back next step."
        )
    if isinstance(env, ObstacleTask):
        meta["obstacles"] = obstacle_geometry(env)
        lane = c.terminations.lane  # sideways past half_width, before the goal line: failed (None: no lane rule)
        meta["lane_half_width"] = None if lane is None else float(lane.half_width)
    return meta


def pd_law(env) -> dict:
    """The joint torque law the policy was trained with, per physics step (``legged_traverse/sim/actuators.py``)."""
    c = env.cfg.control
    return {
        "formula": "tau = clip(kp * (q_target - q) - kd * qd, -torque_limits, torque_limits), "
        "q_target = default_joint_pos + action_scale * action, held over decimation physics steps",
        "clamp_targets_to_joint_range": bool(c.clamp_targets_to_joint_range),
        "torque_limits": torque_limits(env.scene.model).tolist(),
    }


def solver_settings(env) -> dict:
    """The MuJoCo solver options of ``env``'s model: timestep, solver and line-search iterations, cone, integrator."""
    o = env.scene.model.opt
    return {
        "timestep": float(o.timestep),
        "iterations": int(o.iterations),
        "ls_iterations": int(o.ls_iterations),
        "cone": "pyramidal" if int(o.cone) == 0 else "elliptic",
        "integrator": ["Euler", "RK4", "implicit", "implicitfast"][int(o.integrator)],
    }


def episode_rules(env) -> dict:
    """How training episodes start and end (what a deploy test should reproduce)."""
    c = env.cfg
    tilt = c.terminations.tilt  # the tilt termination's parameters (None: off)
    rules = {
        "fall_contacts_on": list(c.asset.terminate_after_contacts_on),
        "contact_force_threshold": float(c.asset.contact_force_threshold),
        "fall_tilt": "off" if tilt is None else f"projected_gravity z > {float(tilt.max_gravity_z)}",
        "length_s": float(env.max_episode_length_s),
        "start_dof_pos": f"default_joint_pos * U{list(c.init_state.dof_pos_reset_scale)} per joint",
        "start_base_velocity": f"U(-{c.init_state.base_vel_reset}, {c.init_state.base_vel_reset}) per axis (lin, ang)",
    }
    if isinstance(env, ObstacleTask):
        rules["lane"] = "ends as a failure when the base is more than lane_half_width sideways before the goal line"
    return rules


def obstacle_geometry(env) -> dict:
    """Boxes of every obstacle type at the easy and hard ends of its test range (course frame, metres)."""
    start = float(env.cfg.obstacles.start_x)
    out = {}
    for obstacle in env.course.obstacles:
        levels = {}
        for label, value in zip(("easy", "hard"), obstacle.test_range, strict=True):
            side = torch.ones(1)
            centers, halves = obstacle.boxes(torch.tensor([float(value)]), side, start)
            levels[label] = {
                "value": float(value),
                "boxes": [[c.tolist(), h.tolist()] for c, h in zip(centers[0], halves[0], strict=True)],
            }
        out[obstacle.name] = {"goal_x": obstacle.goal_x(start), "measures": obstacle.measures, "levels": levels}
    return out
