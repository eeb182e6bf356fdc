"""The PD law of the joints, written into a MuJoCo model (C MuJoCo and MuJoCo-Warp alike).

MuJoCo computes, every physics step, ``tau = gain * ctrl + bias0 + bias1 * q + bias2 * qd`` for each actuator and then
clips it to the actuator's ``forcerange``. With ``gain = kp``, ``bias = (0, -kp, -kd)`` that is legged_gym's
``tau = clip(kp (q* - q) - kd qd, -tau_max, tau_max)`` with ``ctrl = q*``, provided the target itself is not clamped.
A position actuator clamps ``ctrl`` to its ``ctrlrange`` (the joint range) when ``ctrllimited``; the option
``clamp_targets`` keeps that behaviour for policies trained with it. The gains are per joint: one number for every
actuator, or one per actuator in the model's order.
"""

from __future__ import annotations

from collections.abc import Mapping

import mujoco
import numpy as np


def actuator_joints(m: mujoco.MjModel) -> list[str]:
    """The joint each actuator of ``m`` drives, in actuator order."""
    return [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, int(j)) for j in m.actuator_trnid[:, 0]]


def per_actuator(m: mujoco.MjModel, gains: Mapping[str, float], where: str) -> np.ndarray:
    """``gains`` (joint name to value) in actuator order. Shape: (nu,).

    Raises:
        KeyError: a joint of an actuator without a value, or a value for a joint no actuator drives.
    """
    joints = actuator_joints(m)
    missing = [j for j in joints if j not in gains]
    unknown = sorted(set(gains) - set(joints))
    if missing or unknown:
        raise KeyError(f"{where} must give every actuated joint one value: missing {missing}, unknown {unknown}")
    return np.array([float(gains[j]) for j in joints], dtype=np.float64)


def apply_pd_law(m: mujoco.MjModel, kp, kd, clamp_targets: bool) -> None:
    """Set every actuator of ``m`` to the PD law with gains ``kp``/``kd`` and the model's torque limits.

    Args:
        m: The model, changed in place.
        kp: [N m/rad] one number for every actuator, or one per actuator in actuator order.
        kd: [N m s/rad] likewise.
        clamp_targets: Clamp the target to the joint range first (the law of the policies trained before 2026-12-16).

    Raises:
        ValueError: an actuator without a torque limit (``forcerange``): the law needs one per joint.
    """
    if m.nu and not np.all(m.actuator_forcelimited):
        free = np.flatnonzero(~m.actuator_forcelimited)
        names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, int(i)) for i in free]
        raise ValueError(f"actuators {names} have no forcerange: the PD law clips each torque at the motor's limit")
    kp = np.broadcast_to(np.asarray(kp, dtype=np.float64), (m.nu,))
    kd = np.broadcast_to(np.asarray(kd, dtype=np.float64), (m.nu,))
    m.actuator_gainprm[:, 0] = kp
    m.actuator_biasprm[:, 0] = 0.0
    m.actuator_biasprm[:, 1] = -kp
    m.actuator_biasprm[:, 2] = -kd
    m.actuator_ctrllimited[:] = bool(clamp_targets)


def torque_limits(m: mujoco.MjModel) -> np.ndarray:
    """Per-actuator torque limit [N m] (the upper end of ``forcerange``). Shape: (nu,)."""
    return np.asarray(m.actuator_forcerange[:, 1], dtype=np.float64).copy()


def pd_torque(q_target, q, qd, kp, kd, limits) -> np.ndarray:
    """The law itself, for checks and deploy loops: ``clip(kp (q* - q) - kd qd, -limits, limits)`` (gains per joint)."""
    tau = np.asarray(kp) * (np.asarray(q_target) - np.asarray(q)) - np.asarray(kd) * np.asarray(qd)
    return np.clip(tau, -np.asarray(limits), np.asarray(limits))
