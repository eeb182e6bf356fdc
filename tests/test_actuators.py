"""The joint PD law (legged_traverse/sim/actuators.py) on the Go2 model, in plain C MuJoCo and in MuJoCo-Warp."""

from __future__ import annotations

import mujoco
import mujoco_warp as mjw
import numpy as np
import pytest
import warp as wp

from legged_traverse.sim.actuators import apply_pd_law, pd_torque, torque_limits
from legged_traverse.tasks.flat.go2_flat_config import Go2FlatCfg

GO2_XML = Go2FlatCfg.asset.file
KP, KD = 20.0, 0.5
RATED = {"hip": 23.7, "thigh": 23.7, "calf": 45.43}  # shared/go2_facts.md


def go2(clamp: bool) -> tuple[mujoco.MjModel, np.ndarray, np.ndarray]:
    m = mujoco.MjModel.from_xml_path(GO2_XML)
    apply_pd_law(m, KP, KD, clamp)
    joints = m.actuator_trnid[:, 0]
    return m, m.jnt_qposadr[joints], m.jnt_dofadr[joints]


def standing(m, qadr) -> mujoco.MjData:
    d = mujoco.MjData(m)
    d.qpos[2] = 0.34
    d.qpos[qadr] = np.tile([0.0, 0.9, -1.5], 4)
    return d


def test_torque_limits_are_the_rated_ones():
    m, _, _ = go2(False)
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(m.nu)]
    expected = [RATED[n.split("_")[1]] for n in names]
    np.testing.assert_allclose(torque_limits(m), expected)


@pytest.mark.parametrize("clamp", [False, True])
def test_far_knee_target(clamp):
    """A knee at -1.5 rad told to extend to +1.0 rad (beyond its range, whose top is -0.84): legged_gym's law gives the
    rated 45.43 N m; the clamped target of the old law stops at 20 x (−0.838 + 1.5) ≈ 13 N m."""
    m, qadr, dadr = go2(clamp)
    d = standing(m, qadr)
    d.ctrl[:] = d.qpos[qadr]
    knee = 2  # FL_calf
    d.ctrl[knee] = 1.0
    mujoco.mj_forward(m, d)
    expected = KP * (-0.83776 + 1.5) if clamp else 45.43
    assert d.actuator_force[knee] == pytest.approx(expected, rel=1e-5)


def test_pd_formula_at_random_states():
    m, qadr, dadr = go2(False)
    rng = np.random.default_rng(0)
    for _ in range(5):
        d = standing(m, qadr)
        d.qpos[qadr] += rng.uniform(-0.3, 0.3, m.nu)
        d.qvel[dadr] = rng.uniform(-20, 20, m.nu)
        d.ctrl[:] = d.qpos[qadr] + rng.uniform(-4, 4, m.nu)
        mujoco.mj_forward(m, d)
        want = pd_torque(d.ctrl, d.qpos[qadr], d.qvel[dadr], KP, KD, torque_limits(m))
        np.testing.assert_allclose(d.actuator_force, want, rtol=1e-6, atol=1e-9)
        assert np.any(np.abs(want) >= torque_limits(m))  # some joints saturate: the clip is exercised


@pytest.mark.parametrize("clamp", [False, True])
def test_warp_matches_c_mujoco(clamp):
    m, qadr, dadr = go2(clamp)
    rng = np.random.default_rng(1)
    d = standing(m, qadr)
    d.qvel[dadr] = rng.uniform(-10, 10, m.nu)
    d.ctrl[:] = d.qpos[qadr] + rng.uniform(-3, 3, m.nu)
    with wp.ScopedDevice("cpu"):
        wm, wd = mjw.put_model(m), mjw.put_data(m, d)
        mjw.forward(wm, wd)
        warp_force = wd.actuator_force.numpy()[0]
    mujoco.mj_forward(m, d)
    np.testing.assert_allclose(warp_force, d.actuator_force, rtol=1e-5, atol=1e-5)


def test_env_follows_the_config():
    """The env writes the law into its model: with the default no target is clamped; the option brings the clamp."""
    from legged_traverse.registry import task_registry

    for clamp in (False, True):
        env_cfg, _ = task_registry.make_cfgs("go2_flat")
        env_cfg.env.num_envs = 1
        env_cfg.control.clamp_targets_to_joint_range = clamp
        env = task_registry.make_env("go2_flat", env_cfg, device="cpu", verbose=False)
        assert bool(env.scene.model.actuator_ctrllimited.any()) == clamp
        assert bool(env.sim.model.actuator_ctrllimited.numpy().any()) == clamp


def test_actuator_without_limit_is_refused():
    m = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body><joint name="j"/><geom size="0.1"/></body></worldbody>'
        '<actuator><position joint="j"/></actuator></mujoco>'
    )
    with pytest.raises(ValueError, match="forcerange"):
        apply_pd_law(m, KP, KD, False)
