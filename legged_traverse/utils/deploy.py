"""Deployment metadata written next to an exported policy: everything a controller outside this framework needs
(joint order, default pose, PD gains, action scale, control rate, observation layout and scales, recurrent state),
plus the obstacle geometry of the test ranges for the sim-to-sim check."""

from __future__ import annotations

import inspect
import os

import torch

import legged_traverse


def onnx_module(policy) -> torch.nn.Module:
    """``policy.as_onnx()``, the module rsl-rl exports to ONNX, on every rsl-rl-lib 5.5 release: 5.5.1's
    ``MLPModel.as_onnx`` requires a ``verbose`` argument, 5.5.2's takes none."""
    if "verbose" in inspect.signature(policy.as_onnx).parameters:
        return policy.as_onnx(verbose=False)
    return policy.as_onnx()


def policy_metadata(env, export_inputs: list[str]) -> dict:
    """Metadata of ``env``'s policy observation and control (JSON-serialisable)."""
    c = env.cfg
    group = env.obs_groups["policy"]
    sc = c.normalization.obs_scales
    meta = {
        "task_cfg": type(c).__name__,
        "robot_xml": os.path.relpath(c.asset.file, legged_traverse.ROOT_DIR),
        "joint_names": list(env.joint_names),
        "default_joint_pos": env.default_dof_pos.squeeze(0).tolist(),
        "kp": float(c.control.stiffness),
        "kd": float(c.control.damping),
        "action_scale": float(c.control.action_scale),
        "clip_actions": float(c.normalization.clip_actions),
        "sim_dt": float(c.sim.dt),
        "decimation": int(c.control.decimation),
        "control_hz": 1.0 / env.policy_dt,
        "init_base_pos": list(c.init_state.pos),
        "floor_friction": float(c.terrain.friction),
        "observation": {
            "terms": [{"name": t, "start": a, "end": b, "scale": group._scale[t]} for t, a, b in group.layout(env)],
            "commands_scale": [sc.lin_vel, sc.lin_vel, sc.ang_vel],
            "clip": float(c.normalization.clip_observations),
            "history_length": int(env.history_length),
        },
        "commands": {
            "heading_stiffness": float(c.commands.heading_stiffness),
            "ang_vel_yaw_limits": list(c.commands.ranges.ang_vel_yaw),
            "lin_vel_x_range": list(c.commands.ranges.lin_vel_x),
        },
        "inputs": export_inputs,
    }
    if hasattr(env, "course"):
        meta["obstacles"] = obstacle_geometry(env)
        meta["lane_half_width"] = float(c.obstacles.lane_half_width)  # sideways, before the goal line: failed
    return meta


def obstacle_geometry(env) -> dict:
    """Boxes of every obstacle type at the easy and hard ends of its test range (course frame, metres)."""
    start = float(env.cfg.obstacles.start_x)
    out = {}
    for obstacle in env.course.obstacles:
        levels = {}
        for label, value in zip(("easy", "hard"), obstacle.test_range):
            side = torch.ones(1)
            centers, halves = obstacle.boxes(torch.tensor([float(value)]), side, start)
            levels[label] = {
                "value": float(value),
                "boxes": [[c.tolist(), h.tolist()] for c, h in zip(centers[0], halves[0])],
            }
        out[obstacle.name] = {"goal_x": obstacle.goal_x(start), "measures": obstacle.measures, "levels": levels}
    return out
