"""Quaternion builders that only the tests need: MuJoCo's product and conjugate, and Euler-angle poses.

They build reference rotations and robot poses for the tests; the package itself never composes quaternions.
"""

from __future__ import annotations

import torch

from legged_traverse.utils.math import _as_tensor_like, _check_last_dim


def quat_mul(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Hamilton product ``a * b`` (same as ``mujoco.mju_mulQuat``): applying the result rotates by ``b`` then ``a``.

    Args:
        a: Left quaternions (w, x, y, z). Shape: (N, 4).
        b: Right quaternions (w, x, y, z). Shape: (N, 4).

    Returns:
        Products (w, x, y, z). Shape: (N, 4).
    """
    _check_last_dim(a, 4, "a")
    _check_last_dim(b, 4, "b")
    a, b = torch.broadcast_tensors(a, b)
    aw, ax, ay, az = a.unbind(-1)
    bw, bx, by, bz = b.unbind(-1)
    w = aw * bw - ax * bx - ay * by - az * bz
    x = aw * bx + ax * bw + ay * bz - az * by
    y = aw * by - ax * bz + ay * bw + az * bx
    z = aw * bz + ax * by - ay * bx + az * bw
    return torch.stack((w, x, y, z), dim=-1)


def quat_conjugate(q: torch.Tensor) -> torch.Tensor:
    """Quaternion conjugate (same as ``mujoco.mju_negQuat``); the inverse rotation for unit quaternions.

    Args:
        q: Quaternions (w, x, y, z). Shape: (N, 4).

    Returns:
        Conjugates (w, -x, -y, -z). Shape: (N, 4).
    """
    _check_last_dim(q, 4, "q")
    return torch.cat((q[..., :1], -q[..., 1:]), dim=-1)


def quat_from_euler_xyz(
    roll: torch.Tensor | float,
    pitch: torch.Tensor | float,
    yaw: torch.Tensor | float,
    extrinsic: bool = False,
) -> torch.Tensor:
    """Builds quaternions from roll/pitch/yaw Euler angles about the x, y and z axes.

    Convention (default, ``extrinsic=False``): **intrinsic x-y'-z''**, identical to MuJoCo's default
    ``eulerseq="xyz"`` and to ``mujoco.mju_euler2Quat(quat, [roll, pitch, yaw], "xyz")``:
    ``q = q_x(roll) * q_y(pitch) * q_z(yaw)``, i.e. rotate about body x, then the new body y, then the new body z.

    With ``extrinsic=True``: **extrinsic X-Y-Z** (= intrinsic z-y'-x'', the usual aerospace roll-pitch-yaw and
    Isaac Gym / legged_gym's ``quat_from_euler_xyz`` convention, apart from the component order), identical to
    ``mujoco.mju_euler2Quat(quat, euler, "XYZ")``: ``q = q_z(yaw) * q_y(pitch) * q_x(roll)``. In this convention the
    yaw angle is the heading returned by :func:`yaw_from_quat`.

    The two conventions agree when at most one of the angles is nonzero; in general they differ.

    Args:
        roll: Rotation angles about x in radians. Shape: (N,).
        pitch: Rotation angles about y in radians. Shape: (N,).
        yaw: Rotation angles about z in radians. Shape: (N,).
        extrinsic: Use the extrinsic X-Y-Z convention instead of MuJoCo's intrinsic x-y-z.

    Returns:
        Unit quaternions (w, x, y, z). Shape: (N, 4).
    """
    ref = next((t for t in (roll, pitch, yaw) if isinstance(t, torch.Tensor)), None)
    if ref is None:
        ref = torch.zeros((), dtype=torch.get_default_dtype())
    roll, pitch, yaw = (_as_tensor_like(t, ref) for t in (roll, pitch, yaw))
    roll, pitch, yaw = torch.broadcast_tensors(roll, pitch, yaw)
    cr, sr = torch.cos(0.5 * roll), torch.sin(0.5 * roll)
    cp, sp = torch.cos(0.5 * pitch), torch.sin(0.5 * pitch)
    cy, sy = torch.cos(0.5 * yaw), torch.sin(0.5 * yaw)
    if extrinsic:
        # q_z(yaw) * q_y(pitch) * q_x(roll)
        w = cr * cp * cy + sr * sp * sy
        x = sr * cp * cy - cr * sp * sy
        y = cr * sp * cy + sr * cp * sy
        z = cr * cp * sy - sr * sp * cy
    else:
        # q_x(roll) * q_y(pitch) * q_z(yaw)
        w = cr * cp * cy - sr * sp * sy
        x = sr * cp * cy + cr * sp * sy
        y = cr * sp * cy - sr * cp * sy
        z = cr * cp * sy + sr * sp * cy
    return torch.stack((w, x, y, z), dim=-1)
