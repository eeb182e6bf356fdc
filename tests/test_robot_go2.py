"""The Go2's facts (legged_traverse/robots/go2.py) agree with its model, every task on the Go2 takes them from there,
and no task or script imports another task's config."""

from __future__ import annotations

import ast
from pathlib import Path

import mujoco
import numpy as np
import pytest

import legged_traverse.tasks  # noqa: F401
from legged_traverse.registry import task_registry
from legged_traverse.robots import go2
from legged_traverse.sim.actuators import actuator_joints, apply_pd_law, per_actuator

PACKAGE = Path(__file__).resolve().parents[1] / "legged_traverse"


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(go2.MJCF)


def test_the_joints_bodies_and_torque_limits_are_the_models(model):
    assert actuator_joints(model) == go2.JOINTS
    for body in go2.LINK_BODIES:
        assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body) >= 0, body
    assert set(go2.FOOT_BODIES) < set(go2.LINK_BODIES) and set(go2.HIP_JOINTS) < set(go2.JOINTS)
    limits = [go2.TORQUE_LIMITS[j.split("_")[1]] for j in go2.JOINTS]
    np.testing.assert_allclose(model.actuator_forcerange[:, 1], limits)
    assert set(go2.DEFAULT_JOINT_ANGLES) == set(go2.STIFFNESS) == set(go2.DAMPING) == set(go2.JOINTS)


def test_the_gains_are_per_joint_and_reach_the_model_per_actuator(model):
    gains = {**go2.STIFFNESS, "RR_calf_joint": 30.0}
    apply_pd_law(model, per_actuator(model, gains, "kp"), per_actuator(model, go2.DAMPING, "kd"), False)
    assert model.actuator_gainprm[go2.JOINTS.index("RR_calf_joint"), 0] == 30.0
    assert model.actuator_gainprm[0, 0] == 20.0 and model.actuator_biasprm[0, 2] == -0.5
    with pytest.raises(KeyError, match=r"missing \['FL_hip_joint'\], unknown \['FL_hip'\]"):
        per_actuator(model, {**{k: v for k, v in gains.items() if k != "FL_hip_joint"}, "FL_hip": 1.0}, "kp")


@pytest.mark.parametrize("task", ["go2_flat", "go2_traverse", "go2_traverse_student"])
def test_every_go2_task_takes_the_robot_from_the_robot_module(task):
    cfg, _ = task_registry.make_cfgs(task)
    assert cfg.asset.file == go2.MJCF and list(cfg.asset.link_bodies) == go2.LINK_BODIES
    assert cfg.init_state.default_joint_angles == go2.DEFAULT_JOINT_ANGLES
    assert cfg.control.stiffness == go2.STIFFNESS and cfg.control.damping == go2.DAMPING
    assert isinstance(cfg, go2.Go2Cfg)


def test_the_env_holds_the_gains_it_wrote_into_the_model():
    cfg, _ = task_registry.make_cfgs("go2_flat")
    cfg.env.num_envs, cfg.events.motor_strength = 2, None
    cfg.control.stiffness = {**cfg.control.stiffness, "FL_calf_joint": 25.0}
    env = task_registry.make_env("go2_flat", cfg, verbose=False)
    kp = env.sim.model_view("actuator_gainprm")[:, :, 0]
    assert float(kp[0, env.joint_names.index("FL_calf_joint")]) == 25.0 and float(kp[1, 0]) == 20.0
    assert env.joint_kp.tolist() == [cfg.control.stiffness[j] for j in env.joint_names]


def imports_of(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    return names | {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}


def test_no_task_or_script_imports_another_tasks_config():
    for path in sorted((PACKAGE / "tasks").rglob("*.py")):
        task = path.relative_to(PACKAGE / "tasks").parts[0]
        others = {m for m in imports_of(path) if m.startswith("legged_traverse.tasks.") and f".tasks.{task}" not in m}
        assert not others, (path, others)
    for path in sorted((PACKAGE / "scripts").glob("*.py")):
        configs = {m for m in imports_of(path) if m.startswith("legged_traverse.tasks.") and m.endswith("_config")}
        assert not configs, (path, configs)
