"""The PD law of the joints, written into a MuJoCo model (C MuJoCo and MuJoCo-Warp alike).

MuJoCo computes, every physics step, ``tau = gain * ctrl + bias0 + bias1 * q + bias2 * qd`` for each actuator and then
clips it to the actuator's ``forcerange``. With ``gain = kp``, ``bias = (0, -kp, -kd)`` that is legged_gym's
``tau = clip(kp (q* - q) - kd qd, -tau_max, tau_max)`` with ``ctrl = q*``, provided the target itself is not clamped.
A position actuator clamps ``ctrl`` to its ``ctrlrange`` (the joint range) when ``ctrllimited``; the option
``clamp_targets`` keeps that behaviour for policies trained with it.
"""

from __future__ import annotations

import mujoco
import numpy as np

# The PD law's parameters that do not depend on the gains: (model field, column, value).
PD_LAW_CONSTANTS = (("actuator_biasprm", 0, 0.0),)


def pd_gain_columns(kp, kd, strength=1.0) -> tuple[tuple[str, int, object], ...]:
    """The PD law's gain-dependent actuator parameters as ``(model field, column, value)``: its layout's one place.

    ``gain0 = kp``, ``bias1 = -kp``, ``bias2 = -kd`` (``bias0`` is :data:`PD_LAW_CONSTANTS`'), each scaled by
    ``strength``. ``kp``, ``kd`` and ``strength`` broadcast: scalars, one per joint, or one per world and joint (the
    motor-strength randomisation, which writes them into each world's copy of the fields).
    """
    return (
        ("actuator_gainprm", 0, kp * strength),
        ("actuator_biasprm", 1, -kp * strength),
        ("actuator_biasprm", 2, -kd * strength),
    )


def apply_pd_law(m: mujoco.MjModel, kp, kd, clamp_targets: bool) -> None:
    """Set every actuator of ``m`` to the PD law with gains ``kp``/``kd`` and the model's torque limits.

    Raises:
        ValueError: an actuator without a torque limit (``forcerange``): the law needs one per joint.
    """
    if m.nu and not np.all(m.actuator_forcelimited):
        free = np.flatnonzero(~m.actuator_forcelimited)
        names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, int(i)) for i in free]
        raise ValueError(f"actuators {names} have no forcerange: the PD law clips each torque at the motor's limit")
    for field, column, value in PD_LAW_CONSTANTS + pd_gain_columns(kp, kd):
        getattr(m, field)[:, column] = value
    m.actuator_ctrllimited[:] = bool(clamp_targets)


def torque_limits(m: mujoco.MjModel) -> np.ndarray:
    """Per-actuator torque limit [N m] (the upper end of ``forcerange``). Shape: (nu,)."""
    return np.asarray(m.actuator_forcerange[:, 1], dtype=np.float64).copy()


def pd_torque(q_target, q, qd, kp: float, kd: float, limits) -> np.ndarray:
    """The law itself, for checks and deploy loops: ``clip(kp (q* - q) - kd qd, -limits, limits)``."""
    tau = kp * (np.asarray(q_target) - np.asarray(q)) - kd * np.asarray(qd)
    return np.clip(tau, -np.asarray(limits), np.asarray(limits))
