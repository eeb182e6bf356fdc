"""Batched quaternion and angle helpers for torch tensors.

All quaternions use MuJoCo's **scalar-first** ``(w, x, y, z)`` layout (Isaac Gym uses ``(x, y, z, w)``; do not mix
them). Every function works on any device and floating dtype and accepts arbitrary leading batch dimensions; the
shapes below are written for a single batch dimension ``N`` for readability. Where two tensor arguments are given,
their leading dimensions are broadcast against each other.

Rotation functions (:func:`quat_rotate`, :func:`quat_rotate_inverse`, :func:`projected_gravity`) assume unit
quaternions, like their MuJoCo counterparts; call :func:`normalize` first if in doubt.
"""

from __future__ import annotations

import math

import torch

__all__ = [
    "normalize",
    "projected_gravity",
    "quat_from_angle_axis",
    "quat_rotate",
    "quat_rotate_inverse",
    "rotation_map",
    "rotation_rows",
    "wrap_to_pi",
    "yaw_from_quat",
]


def _check_last_dim(x: torch.Tensor, size: int, name: str) -> None:
    """Raises a ValueError unless ``x`` is a tensor whose last dimension has length ``size``."""
    if not isinstance(x, torch.Tensor):
        raise TypeError(f"{name} must be a torch.Tensor, got {type(x).__name__}")
    if x.ndim == 0 or x.shape[-1] != size:
        raise ValueError(f"{name} must have shape (..., {size}), got {tuple(x.shape)}")


def _as_tensor_like(x: torch.Tensor | float, ref: torch.Tensor) -> torch.Tensor:
    """Converts a python scalar (or tensor) to a tensor on ``ref``'s device, in ``ref``'s dtype if not a tensor."""
    if isinstance(x, torch.Tensor):
        return x.to(device=ref.device)
    return torch.as_tensor(x, dtype=ref.dtype, device=ref.device)


def _broadcast_quat_vec(q: torch.Tensor, v: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Validates quaternions (..., 4) and vectors (..., 3) and broadcasts their leading dimensions together."""
    _check_last_dim(q, 4, "q")
    _check_last_dim(v, 3, "v")
    batch = torch.broadcast_shapes(q.shape[:-1], v.shape[:-1])
    return q.expand(*batch, 4), v.expand(*batch, 3)


def normalize(x: torch.Tensor, eps: float = 1e-9) -> torch.Tensor:
    """Scales vectors (e.g. quaternions) to unit Euclidean norm along the last dimension.

    Args:
        x: Vectors to normalise. Shape: (N, D), e.g. (N, 4) for quaternions.
        eps: Lower bound on the norm, so zero vectors map to zero instead of NaN.

    Returns:
        Unit vectors. Shape: (N, D).
    """
    if not isinstance(x, torch.Tensor):
        raise TypeError(f"x must be a torch.Tensor, got {type(x).__name__}")
    return x / torch.linalg.vector_norm(x, dim=-1, keepdim=True).clamp_min(eps)


def quat_rotate(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """Rotates vectors by unit quaternions, i.e. maps body-frame vectors to the world frame (``mju_rotVecQuat``).

    Args:
        q: Unit quaternions (w, x, y, z) giving the body orientation in the world. Shape: (N, 4).
        v: Vectors expressed in the body frame. Shape: (N, 3).

    Returns:
        The same vectors expressed in the world frame. Shape: (N, 3).
    """
    q, v = _broadcast_quat_vec(q, v)
    w = q[..., :1]
    u = q[..., 1:]
    t = 2.0 * torch.linalg.cross(u, v, dim=-1)
    return v + w * t + torch.linalg.cross(u, t, dim=-1)


def quat_rotate_inverse(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """Rotates vectors by the inverse of unit quaternions, i.e. maps world-frame vectors to the body frame.

    Args:
        q: Unit quaternions (w, x, y, z) giving the body orientation in the world. Shape: (N, 4).
        v: Vectors expressed in the world frame. Shape: (N, 3).

    Returns:
        The same vectors expressed in the body frame. Shape: (N, 3).
    """
    q, v = _broadcast_quat_vec(q, v)
    w = q[..., :1]
    u = q[..., 1:]
    t = 2.0 * torch.linalg.cross(u, v, dim=-1)
    return v - w * t + torch.linalg.cross(u, t, dim=-1)


def quat_from_angle_axis(angle: torch.Tensor | float, axis: torch.Tensor) -> torch.Tensor:
    """Builds quaternions rotating by ``angle`` (right-hand rule) about ``axis`` (``mju_axisAngle2Quat``).

    The axis is normalised internally, so it need not have unit length (a zero axis gives a non-unit result).

    Args:
        angle: Rotation angles in radians. Shape: (N,) (or a python float).
        axis: Rotation axes. Shape: (N, 3).

    Returns:
        Unit quaternions (w, x, y, z). Shape: (N, 4).
    """
    _check_last_dim(axis, 3, "axis")
    angle = _as_tensor_like(angle, axis)
    half = 0.5 * angle
    axis = normalize(axis)
    w = torch.cos(half).unsqueeze(-1)
    xyz = torch.sin(half).unsqueeze(-1) * axis
    w = w.expand(*xyz.shape[:-1], 1)
    return torch.cat((w, xyz), dim=-1)


def yaw_from_quat(q: torch.Tensor) -> torch.Tensor:
    """Heading angle: the angle of the body x-axis projected onto the world xy plane, measured from world x.

    Equals the yaw of the extrinsic X-Y-Z (z-y'-x'') Euler decomposition. The result does not depend on the
    quaternion's norm or sign. If the body x-axis is vertical the heading is undefined and 0 is returned.

    Args:
        q: Quaternions (w, x, y, z). Shape: (N, 4).

    Returns:
        Heading angles in radians, in (-pi, pi]. Shape: (N,).
    """
    _check_last_dim(q, 4, "q")
    w, x, y, z = q.unbind(-1)
    ww, xx, yy, zz = (q * q).unbind(-1)
    # World-frame body x-axis = first column of the rotation matrix, scaled by |q|^2 (halved: atan2 needs the ratio).
    heading_x = (ww + xx) - (yy + zz)
    heading_y = w * z + x * y
    return torch.atan2(heading_y + heading_y, heading_x)


def wrap_to_pi(x: torch.Tensor) -> torch.Tensor:
    """Wraps angles to the interval (-pi, pi] (same interval as ``atan2``; ``pi`` and ``-pi`` both map to ``pi``).

    Args:
        x: Angles in radians, any shape. Integer tensors are converted to the default float dtype.

    Returns:
        Wrapped angles, same shape as ``x``.
    """
    if not isinstance(x, torch.Tensor):
        raise TypeError(f"x must be a torch.Tensor, got {type(x).__name__}")
    if not x.is_floating_point():
        x = x.to(torch.get_default_dtype())
    r = torch.remainder(x, 2.0 * math.pi)  # in [0, 2pi), up to rounding
    return torch.where(r > math.pi, r - 2.0 * math.pi, r)


def projected_gravity(q: torch.Tensor) -> torch.Tensor:
    """Unit gravity direction ``(0, 0, -1)`` expressed in the body frame, i.e. ``quat_rotate_inverse(q, [0, 0, -1])``.

    Args:
        q: Unit quaternions (w, x, y, z) giving the body orientation in the world. Shape: (N, 4).

    Returns:
        Gravity direction in the body frame; ``(0, 0, -1)`` for an upright body. Shape: (N, 3).
    """
    _check_last_dim(q, 4, "q")
    w, x, y, z = q.unbind(-1)
    # Minus the third row of the rotation matrix R(q) (body -> world), i.e. -R^T e_z.
    gx = 2.0 * (w * y - x * z)
    gy = -2.0 * (w * x + y * z)
    gz = 2.0 * (x * x + y * y) - 1.0
    return torch.stack((gx, gy, gz), dim=-1)


def rotation_map(dtype: torch.dtype, device) -> torch.Tensor:
    """The constant (16, 12) map from the products ``q_i q_j`` of a unit quaternion to the rows of R(q) and -R_2.

    Each entry of ``R`` is a sum of such products (``1 = w² + x² + y² + z²``), so ``R`` is one matrix product away.
    """
    terms = {  # (row, column): {(i, j): coefficient} over q = (w, x, y, z)
        (0, 0): {(0, 0): 1, (1, 1): 1, (2, 2): -1, (3, 3): -1},
        (0, 1): {(1, 2): 2, (0, 3): -2},
        (0, 2): {(1, 3): 2, (0, 2): 2},
        (1, 0): {(1, 2): 2, (0, 3): 2},
        (1, 1): {(0, 0): 1, (1, 1): -1, (2, 2): 1, (3, 3): -1},
        (1, 2): {(2, 3): 2, (0, 1): -2},
        (2, 0): {(1, 3): 2, (0, 2): -2},
        (2, 1): {(2, 3): 2, (0, 1): 2},
        (2, 2): {(0, 0): 1, (1, 1): -1, (2, 2): -1, (3, 3): 1},
    }
    m = torch.zeros(16, 12, dtype=torch.float64)
    for (row, col), coefficients in terms.items():
        for (i, j), c in coefficients.items():
            m[4 * i + j, 3 * row + col] = c
            m[4 * i + j, 9 + col] -= c if row == 2 else 0  # the fourth row: -R_2, gravity in the body frame
    return m.to(dtype=dtype, device=device)


def rotation_rows(q: torch.Tensor, table: torch.Tensor | None = None) -> torch.Tensor:
    """The rows of the rotation matrix R(q) (body -> world) and -R_2, in two kernels. Shape: (N, 4) -> (N, 4, 3).

    Row ``k < 3`` is ``R^T e_k`` read as a row (world axis ``k`` in the body frame); row 3 is gravity ``(0, 0, -1)`` in
    the body frame (:func:`projected_gravity`). A world vector ``v`` in the body frame is ``v @ R``, i.e.
    ``v[..., None, :] @ rotation_rows(q)[..., :3, :]``. ``table`` is :func:`rotation_map`'s matrix, passed in
    to keep a hot loop free of the small host-to-device copy. Assumes unit quaternions, as MuJoCo keeps them.
    """
    _check_last_dim(q, 4, "q")
    if table is None:
        table = rotation_map(q.dtype, q.device)
    products = (q.unsqueeze(-1) * q.unsqueeze(-2)).flatten(-2)  # (N, 16): q_i q_j
    return (products @ table).unflatten(-1, (4, 3))


def roll_from_gravity(gravity: torch.Tensor) -> torch.Tensor:
    """Base roll [rad] from the gravity direction in the base frame (:func:`projected_gravity`).

    ``atan2(-g_y, -g_z)``, positive for the left side up. Shape: (..., 3) -> (...).
    """
    _check_last_dim(gravity, 3, "gravity")
    return torch.atan2(-gravity[..., 1], -gravity[..., 2])
