"""Tests for the Go2 MJCF (resources/robots/go2/).

Fast checks of the model itself plus a MuJoCo-Warp (CPU) vs C MuJoCo consistency check.
The Warp test compiles kernels on first use (~20 s on CPU; cached in ~/.cache/warp afterwards).
"""

from pathlib import Path

import mujoco
import numpy as np
import pytest

GO2_DIR = Path(__file__).resolve().parents[1] / "resources" / "robots" / "go2"
GO2_XML = GO2_DIR / "go2.xml"
SCENE_XML = GO2_DIR / "scene_flat.xml"

LEGS = ("FL", "FR", "RL", "RR")  # kinematic-tree / dof / actuator order
PARTS = ("hip", "thigh", "calf")
HOME_LEG = (0.0, 0.9, -1.8)
BASE_GEOMS = ("base_trunk", "base_head", "base_chin")


def _scene():
    return mujoco.MjModel.from_xml_path(str(SCENE_XML))


def _home(m):
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    mujoco.mj_forward(m, d)
    return d


def test_total_mass():
    m = mujoco.MjModel.from_xml_path(str(GO2_XML))
    assert abs(m.body_mass.sum() - 15.2) < 0.05
    for leg in LEGS:  # foot mass is part of the calf
        assert m.body_mass[m.body(f"{leg}_foot").id] < 1e-3


def test_spec_loads():
    # the scene builder loads go2.xml through MjSpec and adds a floor itself
    spec = mujoco.MjSpec.from_file(str(GO2_XML))
    m = spec.compile()
    assert m.nq == 19 and m.nv == 18 and m.nu == 12
    assert m.opt.timestep == pytest.approx(0.005)
    assert m.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL
    assert m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_EULERDAMP


def test_names_and_order():
    m = mujoco.MjModel.from_xml_path(str(GO2_XML))
    bodies = ["world", "base"] + [f"{l}_{p}" for l in LEGS for p in PARTS + ("foot",)]
    assert [m.body(i).name for i in range(m.nbody)] == bodies
    joints = ["floating_base"] + [f"{l}_{p}_joint" for l in LEGS for p in PARTS]
    assert [m.joint(i).name for i in range(m.njnt)] == joints
    assert m.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    for i in range(m.nu):
        assert m.actuator(i).name == joints[i + 1].removesuffix("_joint")
        j = m.actuator_trnid[i, 0]
        assert m.jnt_dofadr[j] == i + 6 and m.jnt_qposadr[j] == i + 7
    for leg in LEGS:
        foot = m.body(f"{leg}_foot")
        assert foot.jntnum[0] == 0 and foot.parentid[0] == m.body(f"{leg}_calf").id
    assert m.site("imu").bodyid[0] == m.body("base").id


def test_every_link_has_collision_geom():
    m = mujoco.MjModel.from_xml_path(str(GO2_XML))
    links = ["base"] + [f"{l}_{p}" for l in LEGS for p in PARTS + ("foot",)]
    for name in links:
        b = m.body(name).id
        geoms = [g for g in range(m.ngeom) if m.geom_bodyid[g] == b]
        assert any(m.geom_contype[g] or m.geom_conaffinity[g] for g in geoms), name


def test_collision_filtering():
    # robot geoms never collide with each other, but collide with a default world geom (contype=conaffinity=1)
    m = mujoco.MjModel.from_xml_path(str(GO2_XML))
    for g1 in range(m.ngeom):
        for g2 in range(m.ngeom):
            assert not (m.geom_contype[g1] & m.geom_conaffinity[g2])
    assert all(m.geom_contype[g] & 1 for g in range(m.ngeom))
    fl = m.geom("FL_foot_geom")
    assert fl.type[0] == mujoco.mjtGeom.mjGEOM_SPHERE and fl.condim[0] == 3
    np.testing.assert_allclose(fl.friction, [0.8, 0.02, 0.01])


def test_home_keyframe_feet_touch_ground():
    m = _scene()
    d = _home(m)
    np.testing.assert_allclose(d.qpos[7:], np.tile(HOME_LEG, 4))
    np.testing.assert_allclose(d.ctrl, np.tile(HOME_LEG, 4))
    for leg in LEGS:
        g = m.geom(f"{leg}_foot_geom").id
        z = d.geom_xpos[g][2] - m.geom_size[g][0]
        assert abs(z) < 2e-3, (leg, z)
    # all 4 feet (and only the feet) touch the floor
    touching = {m.geom(d.contact[i].geom[1]).name for i in range(d.ncon)} | {
        m.geom(d.contact[i].geom[0]).name for i in range(d.ncon)
    }
    assert touching == {"floor"} | {f"{leg}_foot_geom" for leg in LEGS}


def test_stands_under_pd():
    """5 s of PD holding the home pose (kp=20, kv=0.5).

    With kp=20 the legs sag noticeably under the 15.2 kg body (settles near 0.19 m, rear knees touching the
    floor); the test checks that the robot does not collapse or tip: base above 0.17 m, upright, the trunk
    never touching the floor.
    """
    m = _scene()
    d = _home(m)
    floor = m.geom("floor").id
    base_geoms = {m.geom(n).id for n in BASE_GEOMS}
    zmin, zmax, upmax = np.inf, -np.inf, -np.inf
    for _ in range(int(round(5.0 / m.opt.timestep))):
        mujoco.mj_step(m, d)
        assert np.all(np.isfinite(d.qpos))
        z = d.qpos[2]
        zmin, zmax = min(zmin, z), max(zmax, z)
        # projected gravity in the base frame: R^T (0, 0, -1); z component = -R[2, 2]
        upmax = max(upmax, -d.xmat[m.body("base").id].reshape(3, 3)[2, 2])
        for c in d.contact[: d.ncon]:
            pair = {int(c.geom[0]), int(c.geom[1])}
            assert not (floor in pair and pair & base_geoms), "trunk touched the floor"
    assert zmin > 0.17 and zmax < 0.34, (zmin, zmax)
    assert upmax < -0.95, upmax
    assert np.abs(d.qvel).max() < 0.05  # settled


def test_warp_cpu_matches_c_mujoco():
    wp = pytest.importorskip("warp")
    mjw = pytest.importorskip("mujoco_warp")

    mjm = _scene()
    mjd = _home(mjm)
    rng = np.random.default_rng(0)
    mjd.ctrl[:] += rng.uniform(-0.1, 0.1, mjm.nu)
    qpos0, qvel0, ctrl0 = mjd.qpos.copy(), mjd.qvel.copy(), mjd.ctrl.copy()

    nstep = 100
    ref = np.empty((nstep, mjm.nq))
    for i in range(nstep):
        mujoco.mj_step(mjm, mjd)
        ref[i] = mjd.qpos

    with wp.ScopedDevice("cpu"):
        m = mjw.put_model(mjm)
        m.opt.warn_overflow = 0  # 4 solver iterations is the intended setting; C MuJoCo also stops at 4
        d = mjw.make_data(mjm, nworld=1, nconmax=32, njmax=128)
        d.qpos.assign(qpos0[None].astype(np.float32))
        d.qvel.assign(qvel0[None].astype(np.float32))
        d.ctrl.assign(ctrl0[None].astype(np.float32))
        out = np.empty_like(ref)
        for i in range(nstep):
            mjw.step(m, d)
            out[i] = d.qpos.numpy()[0]
        nacon = int(d.nacon.numpy()[0])

    assert nacon == mjd.ncon  # same contact set at the end
    assert np.all(np.isfinite(out))
    # Warp runs in float32; observed max |dq| is ~1e-4 after 100 steps (with foot contacts).
    err = np.abs(out - ref).max()
    print(f"warp-vs-C max |dq| = {err:.2e}")
    assert err < 5e-4, err
    assert np.abs(ref[-1] - qpos0).max() > 1e-2  # the comparison is over non-trivial motion
