"""Deployment metadata written next to an exported policy: ``policy.json``, the contract of how the policy is run.

Everything a controller outside this framework needs (joint order, default pose, the PD law, solver settings, control
rate, observation layout and scales, the ONNX inputs and outputs and the recurrent state, the order of one control
step) and every rule an episode is judged by (falls, goal, lane), plus, for obstacle tasks, the obstacle geometry of
every test level and Table II's evaluation protocol (``legged_traverse/eval/export_rules.py``). A deploy loop written
from this file alone scores what ``sim2sim`` scores (``tests/test_deploy_contract.py``, ``docs/guides/deploy.md``).

``schema_version`` 2 added the explicit rules, 3 the gains per joint (``kp``, ``kd``: lists in ``joint_names`` order);
``sim2sim`` still reads files of schema 2 and those without a version (schema 1), whose gains are one number.
"""

from __future__ import annotations

import inspect
import os

import torch

import legged_traverse
from legged_traverse.eval.export_rules import (
    AUTHORITY,
    CONTROL_STEP,
    episode_rules,
    evaluation_protocol,
    obstacle_geometry,
    scene_rules,
)
from legged_traverse.sim.actuators import torque_limits
from legged_traverse.tasks.protocols import ObstacleTask

SCHEMA_VERSION = 3  # 1: no schema_version key (exports before the explicit rules); 2: one kp and one kd

# What each policy observation term is, in words a deploy loop written from policy.json alone needs.
TERM_MEANINGS = {
    "base_ang_vel": "base angular velocity in the base (body) frame, rad/s: the IMU gyro (MuJoCo: the free joint's "
    "qvel[3:6])",
    "projected_gravity": "unit gravity vector in the base frame ((0, 0, -1) standing level): (0, 0, -1) rotated by the "
    "inverse of the base quaternion (w, x, y, z) = (2 (w y - x z), -2 (w x + y z), 2 (x^2 + y^2) - 1)",
    "commands": "(v_x, v_y, yaw rate) command, each times its scale (the term's scale has one per column)",
    "dof_pos": "joint angles minus default_joint_pos, in joint_names order, rad",
    "dof_vel": "joint velocities, rad/s",
    "actions": "the policy's previous output after clipping to clip_actions (before action_scale); zeros at start",
}

# What each ONNX input or output is, and what it starts as or feeds (inputs and outputs are read from the file).
ONNX_MEANINGS = {
    "obs": "this control step's observation (observation.terms), float32",
    "history_in": "the last history_length observations before this step, oldest first; at the start history_length "
    "copies of the first observation",
    "h_in": "the GRU's hidden state; zeros at the start",
    "actions": "joint actions in joint_names order: clip to +-clip_actions, then q_target = default_joint_pos + "
    "action_scale * actions; the clipped actions are the next observation's actions term",
    "history_out": "history_in of the next control step",
    "h_out": "h_in of the next control step",
}


def onnx_module(policy) -> torch.nn.Module:
    """``policy.as_onnx()``, the module rsl-rl exports to ONNX, on every rsl-rl-lib 5.5 release.

    5.5.1's ``MLPModel.as_onnx`` requires a ``verbose`` argument, 5.5.2's takes none.
    """
    if "verbose" in inspect.signature(policy.as_onnx).parameters:
        return policy.as_onnx(verbose=False)
    return policy.as_onnx()


def policy_metadata(env, export_inputs: list[str], onnx_path: str | None = None) -> dict:
    """``policy.json`` of ``env``'s policy (JSON-serialisable); with ``onnx_path``, its inputs and outputs too."""
    c = env.cfg
    group = env.obs_groups["policy"]
    scales, clips = group.term_scales(), group.term_clips()
    meta = {
        "schema_version": SCHEMA_VERSION,
        "authority": AUTHORITY,
        "task_cfg": type(c).__name__,
        "robot_xml": os.path.relpath(c.asset.file, legged_traverse.ROOT_DIR),
        "joint_names": list(env.joint_names),
        "default_joint_pos": env.default_dof_pos.squeeze(0).tolist(),
        "kp": env.joint_kp.tolist(),  # per joint, joint_names order: as the model holds them
        "kd": (-env.pd_bias[:, 1]).tolist(),
        "pd_law": pd_law(env),
        "solver": solver_settings(env),
        "action_scale": float(c.control.action_scale),
        "clip_actions": float(c.control.clip_actions),
        "sim_dt": float(c.sim.dt),
        "decimation": int(c.control.decimation),
        "control_hz": 1.0 / env.policy_dt,
        "init_base_pos": list(c.init_state.pos),
        "init_base_quat": list(c.init_state.rot),
        "start": "deploy and sim2sim start: the base at init_base_pos with orientation init_base_quat (w, x, y, z; "
        "facing +x), the joints at default_joint_pos, every velocity zero, ctrl = default_joint_pos; the first "
        "observation is taken at this state, before any physics step (the evaluation's randomised start: "
        "evaluation.start)",
        "floor_friction": float(c.terrain.friction),
        "scene": scene_rules(env),
        "observation": {
            "terms": [term_entry(t, a, b, scales[t], clips[t], c.observations.clip) for t, a, b in group.layout(env)],
            "clip": float(c.observations.clip),  # every term's, but where a term has a clip of its own
            "history_length": int(env.history_length),
        },
        "commands": {
            "heading_stiffness": float(c.commands.heading_stiffness),
            "ang_vel_yaw_limits": list(c.commands.ranges.ang_vel_yaw),
            "lin_vel_x_range": list(c.commands.ranges.lin_vel_x),
            "heading_law": "yaw_rate = clip(heading_stiffness * wrap_to_pi(heading - yaw), *ang_vel_yaw_limits); "
            "heading 0 = the course's +x, the direction the robot starts facing",
            "yaw": "the base's heading [rad] from its quaternion (w, x, y, z) = qpos[3:7]: "
            "atan2(2 (w z + x y), w^2 + x^2 - y^2 - z^2)",
            "when": "every control step, from the state the observation is built from (the yaw rate is never held)",
            "test": "evaluation.command (Table II's); lin_vel_x_range is the training range",
        },
        "inputs": export_inputs,
        "control_step": CONTROL_STEP,
        "episode": episode_rules(env),
    }
    if onnx_path is not None:
        meta["onnx"] = onnx_io(onnx_path)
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
        meta["evaluation"] = evaluation_protocol(env)
    return meta


def term_entry(name: str, start: int, end: int, scale, clip: float, default_clip: float) -> dict:
    """One policy observation term in ``policy.json``: its columns and scale, and its clip where it has its own."""
    entry = {"name": name, "start": start, "end": end, "scale": scale}
    if float(clip) != float(default_clip):
        entry["clip"] = float(clip)
    return entry


def onnx_io(path: str) -> dict:
    """The inputs and outputs of the ONNX file at ``path``: name, shape, and what each starts as or feeds."""
    import onnx

    graph = onnx.load(path, load_external_data=False).graph

    def tensors(values) -> list[dict]:
        return [
            {
                "name": v.name,
                "shape": [
                    d.dim_value if d.HasField("dim_value") else d.dim_param for d in v.type.tensor_type.shape.dim
                ],
                "dtype": onnx.helper.tensor_dtype_to_np_dtype(v.type.tensor_type.elem_type).name,
                "meaning": ONNX_MEANINGS.get(v.name, ""),
            }
            for v in values
        ]

    return {
        "inputs": tensors(graph.input),
        "outputs": tensors(graph.output),
        "run": "one onnxruntime run per control step, batch 1; the actions are the policy's mean (no sampling)",
    }


def pd_law(env) -> dict:
    """The joint torque law the policy was trained with, per physics step (``legged_traverse/sim/actuators.py``)."""
    c = env.cfg.control
    return {
        "formula": "tau = clip(kp * (q_target - q) - kd * qd, -torque_limits, torque_limits), per joint (kp, kd and "
        "torque_limits in joint_names order), q_target = default_joint_pos + action_scale * action, held over "
        "decimation physics steps",
        "clamp_targets_to_joint_range": bool(c.clamp_targets_to_joint_range),
        "clamp": "true: q_target is first clipped to its joint's range (robot_xml's joint range, which its position "
        "actuators' ctrlrange repeats); false: q_target is not clipped, only the torque is. Run the policy with the "
        "value it was trained with, whatever robot_xml's own comments or defaults say",
        "torque_limits": torque_limits(env.scene.model).tolist(),
        "mujoco": "on each position actuator of robot_xml: gainprm[0] = its kp, biasprm[0:3] = (0, -kp, -kd), "
        "ctrllimited = clamp_targets_to_joint_range, forcerange = +-torque_limits (robot_xml's); ctrl = q_target. "
        "MuJoCo then applies the formula at every physics step",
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
        "others": "every other option as robot_xml's <option> sets it (e.g. eulerdamp disabled)",
    }
