"""The rules in ``policy.json``: the scene, one control step, how an episode is judged, and Table II's protocol.

Each rule is stated as the env implements it (``envs/legged_robot.py``, ``envs/terminations.py``,
``tasks/traverse/``, ``eval/episodes.py``, ``eval/success.py``, ``terrain/``), in words a deploy loop written from
``policy.json`` alone can follow, with units and frames. :mod:`legged_traverse.eval.export` puts them in the file.
"""

from __future__ import annotations

import math

import mujoco
import torch

from legged_traverse.envs.events import EVENTS
from legged_traverse.eval.analysis_args import CPU_NUM_ENVS, PAPER_NUM_ENVS
from legged_traverse.eval.loading import configure_for_play, episode_steps, evaluation_settings
from legged_traverse.eval.obstacle_ranges import at_ranges
from legged_traverse.eval.protocol import EVAL_EPISODE_S, EVAL_SPEED
from legged_traverse.sim.scene import FLOOR_GEOM
from legged_traverse.tasks.protocols import ObstacleTask
from legged_traverse.terrain.obstacles import level_values
from legged_traverse.utils.config import class_to_dict, instantiate

AUTHORITY = (
    "This file is the authority for how this policy is run: where robot_xml's comments or defaults differ (its "
    "actuators' kp, kv and ctrlrange clamp, its solver options), what this file says wins. docs/guides/deploy.md "
    "walks through it; tests/test_deploy_contract.py runs a loop written from it alone against sim2sim."
)

# One control step, in order (legged_traverse/envs/legged_robot.py: step; sim2sim's loop).
CONTROL_STEP = [
    "1. yaw rate: commands.heading_law from the yaw of the current state (commands.yaw)",
    "2. observation of the current state: each observation.terms entry (observation.meanings) times its scale, "
    "concatenated in order, clipped to +-observation.clip, float32",
    "3. run the ONNX (onnx.inputs) and keep its recurrent outputs for the next step (onnx.outputs)",
    "4. clip the actions to +-clip_actions; they are the next observation's actions term",
    "5. ctrl = q_target = default_joint_pos + action_scale * actions, then decimation mj_step calls with that ctrl",
    "6. judge the new state (episode.checked); it is the next step's current state",
    "No observation noise, no latency and no action filter at deploy or in the evaluation: the observation is of the "
    "state after the physics steps and the actions apply at once.",
]


def episode_rules(env) -> dict:
    """How an episode ends and succeeds: falls, goal, lane (the schema-1 keys first, for older readers)."""
    c = env.cfg
    tilt = c.terminations.tilt  # the tilt termination's parameters (None: off)
    rules = {
        "fall_contacts_on": list(c.asset.terminate_after_contacts_on),
        "contact_force_threshold": float(c.asset.contact_force_threshold),
        "fall_tilt": "off" if tilt is None else f"projected_gravity z > {float(tilt.max_gravity_z)}",
        "length_s": float(env.max_episode_length_s),
        "start_dof_pos": f"default_joint_pos * U{list(c.init_state.dof_pos_reset_scale)} per joint",
        "start_base_velocity": f"U(-{c.init_state.base_vel_reset}, {c.init_state.base_vel_reset}) per axis (lin, ang)",
        "length": "length_s is the training episode; evaluation.episode_s is Table II's",
        "fall": {
            "floor_contact": floor_contact_rule(env),
            "tilt": None
            if tilt is None
            else {
                "projected_gravity_z_above": float(tilt.max_gravity_z),
                "meaning": f"the base tilted past {math.degrees(math.acos(-float(tilt.max_gravity_z))):.0f} degrees "
                "(projected_gravity as observed, unscaled)",
            },
            "nonfinite": "any non-finite qpos or qvel",
        },
        "checked": "after every control step, on the state after its decimation physics steps: a fall ends the "
        "episode as a failure; then the lane rule (lane); then the goal (goal), only on a step that did not end "
        "the episode",
    }
    if isinstance(env, ObstacleTask):
        lane = c.terminations.lane
        rules["lane"] = (
            "ends as a failure when the base is more than lane_half_width sideways before the goal line"
            if lane is not None
            else "off"
        )
        rules["lane_rule"] = (
            None
            if lane is None
            else {
                "half_width_m": float(lane.half_width),
                "rule": "the episode ends as a failure when |y - y_start| > half_width_m while x < goal_x (x, y: the "
                "base's position qpos[0:2]; y_start: its y at the start); from goal_x on the lane no longer holds",
            }
        )
        rules["goal"] = (
            "success: the base's position (the free joint's qpos[0:3], the base body's origin) has x >= goal_x "
            "(obstacles.<type>.goal_x) on a control step that did not end the episode; a fall after that does not "
            "undo it"
        )
        rules["open_ground"] = (
            "no obstacle: the evaluation's speed sweep (evaluate --speed_sweep) has no goal and no lane rule, only "
            "falls end an episode; sim2sim --obstacle none and the contract test judge a walk as a pass at x >= "
            "start x + 0.5 * v_x * episode seconds, with the lane rule on before that line"
        )
    return rules


def floor_contact_rule(env) -> dict | None:
    """The fall by contact (``terminations.base_contact``): which geoms, against what, how the force is measured."""
    c = env.cfg
    if getattr(c.terminations, "base_contact", None) is None:
        return None
    m = env.scene.model
    bodies = [env.link_names[i] for i in env.termination_idx.tolist()]
    ids = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in bodies}
    geoms = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) for g in range(m.ngeom) if m.geom_bodyid[g] in ids]
    return {
        "bodies": bodies,
        "geoms": geoms,
        "with": "the floor plane only: contacts with obstacle boxes (a highland's step face or top, a tunnel's "
        "ceiling, a wall) never count",
        "force": "the norm of the vector sum, over every contact between these geoms and the floor, of the contact "
        "force (normal and friction: mj_contactForce rotated into the world frame by the contact's frame) [N], "
        "read from d.contact after the control step's last mj_step, with no further mj_forward (what a MuJoCo "
        "contact sensor on the body against the floor with reduce = netforce reports)",
        "above_N": float(c.asset.contact_force_threshold),
    }


def scene_rules(env) -> dict:
    """The world around the robot: frame, floor and obstacle geoms as MuJoCo properties, the friction rule."""
    m = env.scene.model
    floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, FLOOR_GEOM)
    out = {
        "frame": "world frame = course frame: x forward (the robot starts at the origin facing +x), y to its left, z "
        "up from the floor; metres",
        "robot": "robot_xml (loaded as it is; the PD law and solver settings of this file applied on top)",
        "floor": geom_properties(m, floor, "plane at z = 0, infinite"),
        "friction_rule": "MuJoCo's: a contact takes the larger friction of its two geoms (robot_xml: the robot's geoms "
        "0.6; its feet 0.8 with priority 1, which wins over the other geom)",
    }
    slots = getattr(env.scene, "slot_geoms", None)
    if slots:
        out["obstacle_box"] = geom_properties(m, slots[0], "axis-aligned box, fixed in the world (no joint)")
        out["box_format"] = "[[cx, cy, cz], [hx, hy, hz]]: a box's centre and half-sizes [m], world frame"
    return out


def geom_properties(m: mujoco.MjModel, geom: int, shape: str) -> dict:
    """The contact properties of ``geom`` in ``m``: friction (sliding, torsional, rolling), condim, collision bits."""
    return {
        "shape": shape,
        "friction": [round(float(f), 6) for f in m.geom_friction[geom]],
        "condim": int(m.geom_condim[geom]),
        "contype": int(m.geom_contype[geom]),
        "conaffinity": int(m.geom_conaffinity[geom]),
    }


def obstacle_geometry(env) -> dict:
    """Per obstacle type: goal line, difficulty ranges, and the boxes of every test level (course frame, metres)."""
    o = env.cfg.obstacles
    start, num_levels = float(o.start_x), int(o.num_levels)
    out = {}
    for obstacle in env.course.obstacles:
        levels = {}
        for label, value in zip(("easy", "hard"), obstacle.test_range, strict=True):
            levels[label] = {
                "value": float(value),
                "boxes": box_lists(obstacle, torch.tensor([float(value)]), start)[0],
            }
        values = level_values(obstacle.test_range, num_levels)
        left = box_lists(obstacle, values, start, side=1.0)
        right = box_lists(obstacle, values, start, side=-1.0)
        sided = left != right
        test_levels = []
        for k, value in enumerate(values.tolist()):
            entry = {"level": k, "value": round(value, 6), "boxes": left[k]}
            if sided:
                entry["boxes_right"] = right[k]
            test_levels.append(entry)
        out[obstacle.name] = {
            "goal_x": obstacle.goal_x(start),
            "measures": obstacle.measures,
            "start_x": start,
            "train_range": [float(v) for v in obstacle.train_range],
            "test_range": [float(v) for v in obstacle.test_range],
            "sided": sided,
            "side": "left (+y) or right (-y), drawn 50/50 per episode: boxes is the left side, boxes_right the right"
            if sided
            else "none (boxes do not depend on the side)",
            "levels": levels,
            "test_levels": test_levels,
        }
    return out


def box_lists(obstacle, values: torch.Tensor, start_x: float, side: float = 1.0) -> list[list]:
    """``[[centre, half-size], ...]`` of ``obstacle`` at each of ``values``, on ``side`` (+1 left, -1 right)."""
    centers, halves = obstacle.boxes(values, torch.full_like(values, side), start_x)
    return [
        [[[round(float(x), 6) for x in c], [round(float(x), 6) for x in h]] for c, h in zip(cs, hs, strict=True)]
        for cs, hs in zip(centers, halves, strict=True)
    ]


def evaluation_protocol(env) -> dict:
    """Table II's protocol (``table2``, ``evaluate --ranges test``), from the evaluation config of ``env``'s task."""
    cfg = instantiate(env.cfg)
    configure_for_play(cfg)
    evaluation_settings(cfg, EVAL_SPEED, EVAL_EPISODE_S)
    at_ranges("test")(cfg)
    o, init, r = cfg.obstacles, cfg.init_state, cfg.commands.ranges
    policy_dt = cfg.sim.dt * cfg.control.decimation
    steps = episode_steps(EVAL_EPISODE_S, policy_dt)
    vel = float(init.base_vel_reset)
    lo, hi = (float(v) for v in init.dof_pos_reset_scale)
    return {
        "what": "how table2 (and evaluate --ranges test) scores a policy: one episode per robot, success rate and mean "
        "displacement per obstacle type",
        "robots": f"{PAPER_NUM_ENVS} on a GPU ({CPU_NUM_ENVS} on the CPU), seed 1, the same course for every policy",
        "command": {
            "lin_vel_x": float(r.lin_vel_x[0]),
            "lin_vel_y": [float(v) for v in r.lin_vel_y],
            "heading": [float(v) for v in r.heading],
            "yaw_rate": "commands.heading_law every control step (from the first step on; see start.first_observation)",
            "resampled": "never within the episode",
        },
        "episode_s": EVAL_EPISODE_S,
        "judged_steps": steps,
        "judged": f"control steps 1 to {steps} (the last state read is still the first episode's): the env's "
        f"time-out at step {math.ceil(EVAL_EPISODE_S / policy_dt)} is never reached",
        "success": "episode.goal: x >= goal_x on a judged step before a fall or a lane exit (episode.fall, "
        "episode.lane_rule); the stall rule is off",
        "mean_displacement": "(largest base x over the judged steps before the episode ended - start x) / "
        "(goal_x - start x), clipped to [0, 1], averaged over the type's robots",
        "obstacles": {
            "ranges": "test (obstacles.<type>.test_range)",
            "num_levels": int(o.num_levels),
            "level": f"uniform integer in [0, {int(o.max_init_level)}] per robot; its value and boxes are "
            "obstacles.<type>.test_levels[level] (values: linspace(easy, hard, num_levels))",
            "type_shares": {k: float(v) for k, v in dict(o.proportions).items()},
            "types": "robots split over the types in proportion to type_shares, by robot index (fixed, not drawn)",
            "side": "obstacles.<type>.side",
            "front_edge_x": float(o.start_x),
        },
        "start": {
            "base_pos": [float(v) for v in init.pos],
            "base_quat": [float(v) for v in init.rot],
            "joint_pos": f"default_joint_pos * U({lo}, {hi}), one draw per joint",
            "joint_vel": 0.0,
            "base_lin_vel": f"U(-{vel}, {vel}) per axis, world frame (the free joint's qvel[0:3])",
            "base_ang_vel": f"U(-{vel}, {vel}) per axis, base frame (the free joint's qvel[3:6])",
            "ctrl": "default_joint_pos",
            "first_observation": "taken at the start state, before any physics step; its yaw-rate command is the "
            "reset's draw U(commands.ang_vel_yaw_limits), the heading law's from the first step on (a deploy loop "
            "may use the heading law from the start: one step of difference)",
        },
        "physics": physics_draws(cfg),
        "observation_noise": "off" if not cfg.observations.add_noise else "on",
        "simulator": "table2 runs MuJoCo-Warp with this file's model and solver settings; plain C MuJoCo follows the "
        "same rules on a different contact and solver implementation, so its rates are close, not equal",
        "reference": "docs/results/table2.md",
    }


def physics_draws(cfg) -> dict:
    """The evaluation's randomised physics: each event on (its parameters and what it does) and the ones off."""
    events = class_to_dict(cfg.events)
    out = {}
    for name, params in events.items():
        if params is None:
            out[name] = "off"
            continue
        doc = (EVENTS[name].fn.__doc__ or "").strip().splitlines()
        out[name] = {**params, "what": doc[0] if doc else ""}
    out["when"] = (
        "reset events draw once per episode, at its start; the friction draw scales every geom's sliding friction "
        "(floor, obstacles and robot) by the same factor"
    )
    return out
