"""WarpSim against plain C MuJoCo on tiny models, per-world fields, overflow and non-finite detection (CPU Warp)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
import torch
from mujoco_warp._src.types import OverflowType

from legged_traverse.sim.warp_sim import SimOptions, SimOverflowError, WarpSim

ARM_XML = """
<mujoco>
  <option timestep="0.005" cone="pyramidal" iterations="20" ls_iterations="20"/>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 1"/>
    <body name="link" pos="0 0 1">
      <joint name="hinge" type="hinge" axis="0 1 0" damping="0.1"/>
      <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03" mass="1"/>
    </body>
    <body name="box" pos="0.6 0 0.3">
      <freejoint/>
      <geom type="box" size="0.05 0.05 0.05" mass="0.5"/>
    </body>
  </worldbody>
  <actuator><position joint="hinge" kp="20" kv="0.5"/></actuator>
</mujoco>
"""

BOX_XML = """
<mujoco>
  <worldbody>
    <geom type="plane" size="0 0 1"/>
    <body pos="0 0 0.049"><freejoint/><geom type="box" size="0.05 0.05 0.05"/></body>
  </worldbody>
</mujoco>
"""


def _c_rollout(m: mujoco.MjModel, ctrl: float, steps: int) -> np.ndarray:
    d = mujoco.MjData(m)
    d.ctrl[:] = ctrl
    for _ in range(steps):
        mujoco.mj_step(m, d)
    return d.qpos.copy()


def test_matches_c_mujoco_with_decimation():
    m = mujoco.MjModel.from_xml_string(ARM_XML)
    sim = WarpSim(m, SimOptions(num_worlds=2, device="cpu", decimation=4, nconmax=16, njmax=64))
    sim.ctrl[:, 0] = torch.tensor([0.5, -0.3])
    for _ in range(25):  # 100 physics steps: the box lands, the arm swings
        sim.step()
    for w, ctrl in enumerate((0.5, -0.3)):
        expected = _c_rollout(m, ctrl, 100)
        np.testing.assert_allclose(sim.qpos[w].numpy(), expected, atol=2e-3)
    assert abs(float(sim.qpos[0, 3]) - 0.05) < 2e-3  # the box rests on the floor (centre at its half size)


def test_batched_field_gives_each_world_its_own_physics():
    m = mujoco.MjModel.from_xml_string(ARM_XML)
    link = m.body("link").id
    sim = WarpSim(m, SimOptions(num_worlds=2, device="cpu", decimation=1, batched_fields=("body_mass",)))
    masses = (1.0, 3.0)
    for w, mass in enumerate(masses):
        sim.model_view("body_mass")[w, link] = mass
    sim.ctrl[:, 0] = 0.8
    for _ in range(60):
        sim.step()
    hinge = m.joint("hinge").qposadr[0]
    finals = []
    for w, mass in enumerate(masses):
        ref = mujoco.MjModel.from_xml_string(ARM_XML)
        ref.body_mass[link] = mass
        expected = _c_rollout(ref, 0.8, 60)
        finals.append(float(sim.qpos[w, hinge]))
        assert finals[-1] == pytest.approx(expected[hinge], abs=2e-3)
    assert abs(finals[0] - finals[1]) > 1e-2  # the worlds really differ


def test_unbatched_field_write_is_refused():
    sim = WarpSim(mujoco.MjModel.from_xml_string(ARM_XML), SimOptions(num_worlds=1, device="cpu"))
    with pytest.raises(ValueError, match="not batched"):
        sim.model_view("body_mass")


def test_contact_overflow_is_an_error_not_silence():
    m = mujoco.MjModel.from_xml_string(BOX_XML)
    sim = WarpSim(m, SimOptions(num_worlds=2, device="cpu", decimation=1, nconmax=1, njmax=64))
    sim.step()  # a box on a plane makes 4 contacts; only 2 fit in the pool
    with pytest.raises(SimOverflowError, match="nconmax"):
        sim.check_overflow()
    sim.clear_overflow()
    sim.check_overflow()  # cleared


def test_an_epa_horizon_overflow_is_counted_not_fatal():
    m = mujoco.MjModel.from_xml_string(BOX_XML)
    sim = WarpSim(m, SimOptions(num_worlds=3, device="cpu", nconmax=8))
    sim.step()
    sim.data_view("overflow")[1] |= int(OverflowType.EPA_HORIZON)  # what EPA sets when its horizon runs out
    assert int(sim.check_overflow()) == 1
    assert int(sim.check_overflow()) == 0  # counted once, then cleared
    sim.data_view("overflow")[0] |= int(OverflowType.EPA_HORIZON | OverflowType.NARROWPHASE)
    with pytest.raises(SimOverflowError, match="NARROWPHASE"):  # a real buffer overflow beside it still stops
        sim.check_overflow()


def test_enough_contacts_no_overflow():
    sim = WarpSim(mujoco.MjModel.from_xml_string(BOX_XML), SimOptions(num_worlds=2, device="cpu", nconmax=8))
    sim.step()
    sim.check_overflow()


def test_nonfinite_worlds_are_flagged():
    sim = WarpSim(mujoco.MjModel.from_xml_string(ARM_XML), SimOptions(num_worlds=3, device="cpu"))
    sim.qvel[1, 0] = float("nan")
    sim.qpos[2, 0] = float("inf")
    assert sim.nonfinite_worlds().tolist() == [False, True, True]


def test_bad_options():
    m = mujoco.MjModel.from_xml_string(ARM_XML)
    with pytest.raises(ValueError, match="num_worlds"):
        WarpSim(m, SimOptions(num_worlds=0))
    with pytest.raises(ValueError, match="decimation"):
        WarpSim(m, SimOptions(num_worlds=1, decimation=0))
