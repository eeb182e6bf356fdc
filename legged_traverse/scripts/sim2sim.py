"""Sim-to-sim check: drive an exported policy in plain C MuJoCo (one world, no Warp, no torch).

``python -m legged_traverse.scripts.sim2sim --policy logs/go2_traverse_student/exported/policy.onnx``

Reads ``policy.json`` beside the ONNX file (joint order, default pose, the PD law, observation layout, the obstacle
geometry of the test levels and the episode rules), builds the Go2 scene with ``mujoco.MjSpec``, runs the policy with
onnxruntime at the control rate and prints, per obstacle (or on flat ground with ``--obstacle none``), whether the
robot got through. It judges an episode by ``policy.json``'s rules, as the evaluation does: a fall is the base on
the floor (a contact sensor, net force above the threshold) or a tilt past the limit, checked after every control
step; a pass is the base reaching the goal line before a fall or a lane exit. This is the path a user takes towards a
real Go2: everything the controller needs is in the two exported files (``docs/guides/deploy.md``). Files without a
``schema_version`` (older exports) are read with the rules of their day's project: the base on the floor above
``contact_force_threshold``, a 60 degree tilt.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

import mujoco
import numpy as np

from legged_traverse.paths import ROOT_DIR
from legged_traverse.sim.actuators import actuator_joints, apply_pd_law
from legged_traverse.sim.scene import FLOOR_GEOM, add_contact_sensor
from legged_traverse.utils.declared_ranges import check_options

LEGACY_TILT_GRAVITY_Z = -0.5  # schema-1 files without "fall_tilt": the 60 degree tilt of their day


def fall_rule(meta: dict) -> tuple[list[str], float, float | None]:
    """The fall rule of ``policy.json``: (bodies whose floor contact is a fall, force threshold [N], tilt limit).

    The tilt limit is projected gravity's z above which the base counts as fallen (None: no tilt rule). Schema-1
    files give the bodies as substrings of body names (``fall_contacts_on``) and the tilt as a sentence.
    """
    episode = meta.get("episode", {})
    fall = episode.get("fall")
    if fall is not None:
        contact, tilt = fall.get("floor_contact"), fall.get("tilt")
        bodies = contact["bodies"] if contact else []
        threshold = float(contact["above_N"]) if contact else math.inf
        return bodies, threshold, None if tilt is None else float(tilt["projected_gravity_z_above"])
    tilt = episode.get("fall_tilt", f"projected_gravity z > {LEGACY_TILT_GRAVITY_Z}")
    limit = None if tilt == "off" else float(tilt.rsplit(">", 1)[1])
    return list(episode.get("fall_contacts_on", [])), float(episode.get("contact_force_threshold", 1.0)), limit


def build_model(meta: dict, boxes: list) -> tuple[mujoco.MjModel, np.ndarray, np.ndarray, list[int]]:
    """Build robot + floor + static obstacle boxes, with the PD law and solver settings from the metadata.

    Args:
        meta: The exported ``policy.json``.
        boxes: ``(center, half_size)`` pairs of the obstacle boxes.

    Returns:
        The model, the qpos and qvel indices of the policy's joints (in the policy's order), and the ``sensordata``
        index of each fall body's floor-contact sensor (its [found, fx, fy, fz]).

    Raises:
        ValueError: The model's actuated joints are not in the policy's joint order.
    """
    spec = mujoco.MjSpec.from_file(os.path.join(ROOT_DIR, meta["robot_xml"]))
    spec.option.timestep = meta["sim_dt"]
    scene = meta.get("scene", {})
    floor = spec.worldbody.add_geom()
    floor.name, floor.type, floor.size = FLOOR_GEOM, mujoco.mjtGeom.mjGEOM_PLANE, [0.0, 0.0, 0.05]
    set_contact_properties(floor, scene.get("floor"))
    floor.friction[0] = meta["floor_friction"]
    for center, half in boxes:
        g = spec.worldbody.add_geom()
        g.type, g.pos, g.size = mujoco.mjtGeom.mjGEOM_BOX, center, half
        set_contact_properties(g, scene.get("obstacle_box"))
    named, _, _ = fall_rule(meta)
    exact = "fall" in meta.get("episode", {})  # schema 1 names substrings of body names
    bodies = [b.name for b in spec.bodies if b.name in named or (not exact and any(n in b.name for n in named))]
    for body in bodies:
        add_contact_sensor(spec, f"fall_contact_{body}", body, mujoco.mjtObj.mjOBJ_GEOM, FLOOR_GEOM)
    m = spec.compile()
    order = [m.actuator_trnid[i, 0] for i in range(m.nu)]
    names = actuator_joints(m)
    if names != meta["joint_names"]:
        raise ValueError(f"policy joint order {meta['joint_names']} does not match the model's {names}")
    # policy.json files exported before the PD-law option were trained with targets clamped to the joint range
    law = meta.get("pd_law", {"clamp_targets_to_joint_range": True})
    apply_pd_law(m, meta["kp"], meta["kd"], law["clamp_targets_to_joint_range"])
    solver = meta.get("solver")
    if solver:
        m.opt.iterations, m.opt.ls_iterations = solver["iterations"], solver["ls_iterations"]
    sensors = [int(m.sensor_adr[m.sensor(f"fall_contact_{b}").id]) for b in bodies]
    return m, m.jnt_qposadr[order], m.jnt_dofadr[order], sensors


def set_contact_properties(geom, props: dict | None) -> None:
    """Give ``geom`` the friction, condim and collision bits of ``policy.json``'s scene entry (None: MuJoCo's)."""
    if props:
        geom.friction = props["friction"]
        geom.condim, geom.contype, geom.conaffinity = props["condim"], props["contype"], props["conaffinity"]


class Controller:
    """The exported policy plus the observation it expects, built from MuJoCo's state."""

    def __init__(self, onnx_path: str, meta: dict) -> None:
        import onnxruntime as ort

        self.meta = meta
        self.sess = _session(ort, onnx_path)
        self.inputs = [i.name for i in self.sess.get_inputs()]
        if self.inputs not in (["obs"], ["obs", "history_in", "h_in"]):
            raise ValueError(f"{onnx_path}: inputs {self.inputs} need privileged state (a teacher?); export a student")
        ob = meta["observation"]
        self.dim = ob["terms"][-1]["end"]
        self.default = np.asarray(meta["default_joint_pos"], dtype=np.float32)
        self.actions = np.zeros_like(self.default)
        self.history = None
        shapes = {i.name: i.shape for i in self.sess.get_inputs()}
        self.h = np.zeros(shapes["h_in"], np.float32) if "h_in" in shapes else None
        if self.inputs[0] == "obs" and shapes["obs"][-1] != self.dim:
            raise ValueError(
                f"{onnx_path} takes {shapes['obs'][-1]} inputs but the proprioceptive observation has {self.dim}: "
                "it needs privileged state (a teacher?); export a student"
            )

    def observe(self, d: mujoco.MjData, qadr, dadr, command: np.ndarray) -> np.ndarray:
        """Build the policy's observation from MuJoCo's state, scaled and clipped as the metadata says.

        Args:
            d: The MuJoCo data.
            qadr: qpos indices of the policy's joints.
            dadr: qvel indices of the policy's joints.
            command: ``(vx, vy, wz)`` command, unscaled.

        Returns:
            The observation, shape (1, dim).

        Raises:
            ValueError: The policy observes a term that only the simulator has.
        """
        quat = d.qpos[3:7]
        inv = np.zeros(4)
        mujoco.mju_negQuat(inv, quat)
        gravity = np.zeros(3)
        mujoco.mju_rotVecQuat(gravity, np.array([0.0, 0.0, -1.0]), inv)
        ob = self.meta["observation"]
        values = {
            "base_ang_vel": d.qvel[3:6],
            "projected_gravity": gravity,
            "commands": command * np.asarray(ob.get("commands_scale", 1.0)),  # exports before 2026-12-16: scaled here
            "dof_pos": d.qpos[qadr] - self.default,
            "dof_vel": d.qvel[dadr],
            "actions": self.actions,
        }
        parts = []
        for term in ob["terms"]:
            if term["name"] not in values:
                raise ValueError(f"observation term {term['name']!r} is not available outside the simulator")
            clip = term.get("clip", ob["clip"])  # a term's own clip, else the observation's
            parts.append(np.clip(np.asarray(values[term["name"]], dtype=np.float32) * term["scale"], -clip, clip))
        return np.concatenate(parts).astype(np.float32)[None]

    def act(self, obs: np.ndarray) -> np.ndarray:
        """Run the policy on ``obs`` (carrying a recurrent policy's history and memory); returns the clipped actions."""
        if self.h is None:
            out = self.sess.run(None, {"obs": obs})[0]
        else:
            if self.history is None:  # like the env's reset: the history starts filled with the first observation
                self.history = np.repeat(obs[:, None], self.meta["observation"]["history_length"], axis=1)
            out, self.history, self.h = self.sess.run(None, {"obs": obs, "history_in": self.history, "h_in": self.h})
        clip = self.meta["clip_actions"]
        self.actions = np.clip(out[0], -clip, clip).astype(np.float32)
        return self.actions


def _session(ort, onnx_path: str):
    """The onnxruntime session of ``onnx_path``; a file it cannot load (its weights file missing, ...) is one line.

    Raises:
        FileNotFoundError: the ``<name>.data`` file that the export keeps the weights in is not beside it.
        ValueError: onnxruntime cannot load the file for another reason.
    """
    data = onnx_path + ".data"
    try:
        return ort.InferenceSession(onnx_path)
    except Exception as e:  # onnxruntime's own error types, several of them
        if not os.path.isfile(data):
            raise FileNotFoundError(
                f"{onnx_path} cannot be loaded: {os.path.basename(data)}, the file its weights are in, is not "
                "beside it (copy both files play.py exported)"
            ) from None
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise ValueError(f"onnxruntime cannot load {onnx_path}: {first}") from None


def read_metadata(path: str) -> dict:
    """The exported ``policy.json`` at ``path``; a truncated or foreign file is one line naming it.

    Raises:
        ValueError: not JSON, or not a JSON object.
    """
    try:
        with open(path) as f:
            meta = json.load(f)
    except json.JSONDecodeError as e:
        raise ValueError(f"{path} is not valid JSON (cut off, or not a policy.json?): {e}") from None
    if not isinstance(meta, dict):
        raise ValueError(f"{path} holds a JSON {type(meta).__name__}, not the object play.py writes")
    return meta


def run_episode(onnx_path: str, meta: dict, boxes: list, goal_x: float, speed: float, seconds: float) -> dict:
    """Run one episode of the exported policy in plain MuJoCo, walking forward at ``speed`` holding heading 0.

    The robot starts at rest in the default pose. After every control step the episode ends at a fall (non-finite
    state, a fall body on the floor, a tilt past the limit: :func:`fall_rule`) or on leaving the lane before the goal
    line; otherwise it runs ``seconds``. It passes when the base reaches ``goal_x`` on a step before that end.

    Args:
        onnx_path: The exported ``policy.onnx``.
        meta: Its ``policy.json``.
        boxes: ``(center, half_size)`` pairs of the obstacle boxes.
        goal_x: x the base must reach to pass.
        speed: Forward command [m/s].
        seconds: Episode length [s].

    Returns:
        ``passed``, ``max_x``, ``goal_x``, ``fell`` (with ``fell_by``: ``"contact"``, ``"tilt"`` or ``"nonfinite"``),
        ``left_lane``, ``steps`` (control steps run) and ``base_pos_per_s`` (the base position after each whole
        second, while the episode lasted).
    """
    m, qadr, dadr, sensors = build_model(meta, boxes)
    _, threshold, tilt_limit = fall_rule(meta)
    d = mujoco.MjData(m)
    d.qpos[0:3] = meta["init_base_pos"]
    d.qpos[3:7] = meta.get("init_base_quat", [1.0, 0.0, 0.0, 0.0])
    d.qpos[qadr] = meta["default_joint_pos"]
    d.ctrl[:] = meta["default_joint_pos"]
    ctl = Controller(onnx_path, meta)
    cmd = meta["commands"]
    max_x, passed, fell_by, left_lane, trace = float(d.qpos[0]), False, None, False, []
    lane = meta.get("lane_half_width")  # policy.json files exported before the lane rule have none
    y0 = float(d.qpos[1])
    hz, steps = round(meta["control_hz"]), int(seconds * meta["control_hz"])
    for step in range(1, steps + 1):
        w, x, y, z = d.qpos[3:7]
        yaw = math.atan2(2 * (w * z + x * y), w * w + x * x - y * y - z * z)
        wz = float(np.clip(cmd["heading_stiffness"] * math.remainder(-yaw, 2 * math.pi), *cmd["ang_vel_yaw_limits"]))
        a = ctl.act(ctl.observe(d, qadr, dadr, np.array([speed, 0.0, wz])))
        d.ctrl[:] = ctl.default + meta["action_scale"] * a
        for _ in range(meta["decimation"]):
            mujoco.mj_step(m, d)
        fell_by = fall_of(d, sensors, threshold, tilt_limit)
        if fell_by:
            break
        if lane is not None and d.qpos[0] < goal_x and abs(float(d.qpos[1]) - y0) > lane:  # went around it
            left_lane = True
            break
        max_x = max(max_x, float(d.qpos[0]))
        passed |= float(d.qpos[0]) >= goal_x
        if step % hz == 0:
            trace.append([float(v) for v in d.qpos[0:3]])
    return {
        "passed": passed,
        "max_x": round(max_x, 3),
        "goal_x": round(goal_x, 3),
        "fell": fell_by is not None,
        "fell_by": fell_by,
        "left_lane": left_lane,
        "steps": step if steps else 0,
        "base_pos_per_s": trace,
    }


def fall_of(d: mujoco.MjData, sensors: list[int], threshold: float, tilt_limit: float | None) -> str | None:
    """Why the state in ``d`` is a fall (``"nonfinite"``, ``"contact"``, ``"tilt"``), or None."""
    if not (np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()):
        return "nonfinite"
    if any(np.linalg.norm(d.sensordata[a + 1 : a + 4]) > threshold for a in sensors):
        return "contact"
    _, x, y, _ = d.qpos[3:7]
    if tilt_limit is not None and 2.0 * (x * x + y * y) - 1.0 > tilt_limit:  # projected gravity's z
        return "tilt"
    return None


def obstacle_cases(meta: dict, obstacle: str, level: str, side: str) -> dict:
    """``{name: (boxes, goal_x)}`` of ``--obstacle`` at ``--level`` (easy, hard, or a test level's index) and side.

    Raises:
        ValueError: an unknown obstacle or level, a side for a file without sided levels, or no geometry at all.
    """
    obstacles = meta.get("obstacles", {})
    if obstacle not in obstacles and obstacle != "all":
        raise ValueError(f"unknown obstacle {obstacle!r}; this policy.json has {sorted(obstacles)} (or 'none')")
    if not obstacles:
        raise ValueError("this policy.json has no obstacle geometry: use --obstacle none")
    names = list(obstacles) if obstacle == "all" else [obstacle]
    cases = {}
    for name in names:
        o = obstacles[name]
        if level in ("easy", "hard") and side == "left":
            cases[name] = (o["levels"][level]["boxes"], o["goal_x"])
            continue
        levels = o.get("test_levels")
        if levels is None:
            raise ValueError(f"--level {level} --side {side}: this policy.json (schema 1) has only easy and hard, left")
        k = {"easy": 0, "hard": len(levels) - 1}.get(level)
        if k is None:
            if not level.isdigit() or int(level) >= len(levels):
                raise ValueError(f"--level must be easy, hard or a test level in 0..{len(levels) - 1}, got {level!r}")
            k = int(level)
        boxes = levels[k].get("boxes_right", levels[k]["boxes"]) if side == "right" else levels[k]["boxes"]
        cases[name] = (boxes, o["goal_x"])
    return cases


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` (default: ``sys.argv``), run one episode per obstacle case and print the verdicts.

    Returns:
        The exit status: 0, or 1 after printing a one-line error.
    """
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--policy", required=True, help="exported policy.onnx (policy.json must lie beside it)")
    p.add_argument("--obstacle", default="all", help="an obstacle type, 'all', or 'none' for flat ground")
    p.add_argument("--level", default="easy", help="easy or hard end of the test range, or a test level's index")
    p.add_argument("--side", choices=("left", "right"), default="left", help="side of a one-sided obstacle")
    p.add_argument("--speed", type=float, default=0.8, help="forward command [m/s]")
    p.add_argument("--seconds", type=float, default=10.0)
    a = p.parse_args(argv)
    meta_path = os.path.join(os.path.dirname(os.path.abspath(a.policy)), "policy.json")
    try:
        check_options(a)  # --speed, --seconds: finite, in their ranges
        if not os.path.isfile(a.policy) or not os.path.isfile(meta_path):
            raise FileNotFoundError(f"need {a.policy} and {meta_path} (play.py writes both)")
        meta = read_metadata(meta_path)
        if a.obstacle == "none":
            cases = {"flat": ([], meta["init_base_pos"][0] + a.speed * a.seconds * 0.5)}
        else:
            cases = obstacle_cases(meta, a.obstacle, a.level, a.side)
        results = {
            name: run_episode(a.policy, meta, boxes, goal, a.speed, a.seconds) for name, (boxes, goal) in cases.items()
        }
    except KeyError as e:
        print(f"error: {meta_path} has no {e} (written by an older or another exporter?)", file=sys.stderr)
        return 1
    except (ValueError, FileNotFoundError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    for name, r in results.items():
        failure = (
            f"fell ({r['fell_by']})" if r["fell"] else ("left the lane" if r["left_lane"] else "did not get through")
        )
        verdict = "got through" + (f", then fell ({r['fell_by']})" if r["fell"] else "") if r["passed"] else failure
        print(f"{name:>10}: {verdict} (max x {r['max_x']:.2f} m, goal {r['goal_x']:.2f} m)")
    print(json.dumps(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
