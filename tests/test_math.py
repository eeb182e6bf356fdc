"""Tests for legged_traverse.utils.math against MuJoCo's reference quaternion routines."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
import torch
from quaternions import quat_conjugate, quat_from_euler_xyz, quat_mul

from legged_traverse.utils.math import (
    normalize,
    projected_gravity,
    quat_from_angle_axis,
    quat_rotate,
    quat_rotate_inverse,
    rotation_map,
    rotation_rows,
    wrap_to_pi,
    yaw_from_quat,
)

N = 100
ATOL = 1e-10


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


def _random_quats(rng: np.random.Generator, n: int = N) -> np.ndarray:
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _mj(fn, out_size: int, *args: np.ndarray) -> np.ndarray:
    """Applies a MuJoCo ``fn(out, *args)`` row by row."""
    n = len(args[0])
    out = np.zeros((n, out_size))
    for i in range(n):
        fn(out[i], *(np.ascontiguousarray(a[i]) for a in args))
    return out


def _t(x: np.ndarray) -> torch.Tensor:
    return torch.from_numpy(np.asarray(x, dtype=np.float64))


def test_quat_mul_matches_mujoco(rng: np.random.Generator) -> None:
    a, b = _random_quats(rng), _random_quats(rng)
    expected = _mj(mujoco.mju_mulQuat, 4, a, b)
    np.testing.assert_allclose(quat_mul(_t(a), _t(b)).numpy(), expected, atol=ATOL)


def test_quat_conjugate_matches_mujoco(rng: np.random.Generator) -> None:
    q = _random_quats(rng)
    expected = _mj(mujoco.mju_negQuat, 4, q)
    np.testing.assert_allclose(quat_conjugate(_t(q)).numpy(), expected, atol=ATOL)


def test_quat_rotate_matches_mujoco(rng: np.random.Generator) -> None:
    q = _random_quats(rng)
    v = rng.normal(size=(N, 3)) * 3.0
    expected = _mj(mujoco.mju_rotVecQuat, 3, v, q)
    np.testing.assert_allclose(quat_rotate(_t(q), _t(v)).numpy(), expected, atol=ATOL)


def test_quat_rotate_inverse_matches_mujoco(rng: np.random.Generator) -> None:
    q = _random_quats(rng)
    v = rng.normal(size=(N, 3)) * 3.0
    q_conj = _mj(mujoco.mju_negQuat, 4, q)
    expected = _mj(mujoco.mju_rotVecQuat, 3, v, q_conj)
    result = quat_rotate_inverse(_t(q), _t(v))
    np.testing.assert_allclose(result.numpy(), expected, atol=ATOL)
    # Round trip.
    np.testing.assert_allclose(quat_rotate(_t(q), result).numpy(), v, atol=ATOL)


def test_quat_rotate_matches_sandwich_product(rng: np.random.Generator) -> None:
    q = _t(_random_quats(rng))
    v = _t(rng.normal(size=(N, 3)))
    v_quat = torch.cat((torch.zeros(N, 1, dtype=v.dtype), v), dim=-1)
    sandwich = quat_mul(quat_mul(q, v_quat), quat_conjugate(q))
    np.testing.assert_allclose(quat_rotate(q, v).numpy(), sandwich[:, 1:].numpy(), atol=ATOL)


def test_quat_from_angle_axis_matches_mujoco(rng: np.random.Generator) -> None:
    axis = rng.normal(size=(N, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    angle = rng.uniform(-2 * math.pi, 2 * math.pi, size=N)
    expected = np.zeros((N, 4))
    for i in range(N):
        mujoco.mju_axisAngle2Quat(expected[i], axis[i], angle[i])
    np.testing.assert_allclose(quat_from_angle_axis(_t(angle), _t(axis)).numpy(), expected, atol=ATOL)
    # Non-unit axes are normalised.
    np.testing.assert_allclose(quat_from_angle_axis(_t(angle), _t(axis * 2.5)).numpy(), expected, atol=ATOL)


def test_quat_from_angle_axis_scalar_angle_broadcasts() -> None:
    axis = torch.tensor([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    q = quat_from_angle_axis(math.pi / 2, axis)
    c = math.cos(math.pi / 4)
    expected = torch.tensor([[c, 0.0, 0.0, c], [c, c, 0.0, 0.0]])
    torch.testing.assert_close(q, expected)


@pytest.mark.parametrize(("seq", "extrinsic"), [("xyz", False), ("XYZ", True)])
def test_quat_from_euler_xyz_matches_mujoco(rng: np.random.Generator, seq: str, extrinsic: bool) -> None:
    euler = rng.uniform(-math.pi, math.pi, size=(N, 3))
    expected = np.zeros((N, 4))
    for i in range(N):
        mujoco.mju_euler2Quat(expected[i], euler[i], seq)
    e = _t(euler)
    result = quat_from_euler_xyz(e[:, 0], e[:, 1], e[:, 2], extrinsic=extrinsic)
    np.testing.assert_allclose(result.numpy(), expected, atol=ATOL)


def test_quat_from_euler_xyz_matches_axis_angle_composition(rng: np.random.Generator) -> None:
    euler = _t(rng.uniform(-math.pi, math.pi, size=(N, 3)))
    r, p, y = euler.unbind(-1)
    ex, ey, ez = (torch.eye(3, dtype=torch.float64)[i].expand(N, 3) for i in range(3))
    qx, qy, qz = quat_from_angle_axis(r, ex), quat_from_angle_axis(p, ey), quat_from_angle_axis(y, ez)
    torch.testing.assert_close(quat_from_euler_xyz(r, p, y), quat_mul(quat_mul(qx, qy), qz))
    torch.testing.assert_close(quat_from_euler_xyz(r, p, y, extrinsic=True), quat_mul(quat_mul(qz, qy), qx))


def test_yaw_from_yaw_only_quaternion() -> None:
    yaw = torch.linspace(-math.pi + 1e-6, math.pi, 101, dtype=torch.float64)
    zeros = torch.zeros_like(yaw)
    q = quat_from_euler_xyz(zeros, zeros, yaw)
    torch.testing.assert_close(yaw_from_quat(q), yaw)
    # Insensitive to quaternion sign and scale.
    torch.testing.assert_close(yaw_from_quat(-3.0 * q), yaw)


def test_yaw_is_heading_of_body_x_axis(rng: np.random.Generator) -> None:
    q = _t(_random_quats(rng))
    x_world = quat_rotate(q, torch.tensor([1.0, 0.0, 0.0], dtype=torch.float64).expand(N, 3))
    expected = torch.atan2(x_world[:, 1], x_world[:, 0])
    torch.testing.assert_close(yaw_from_quat(q), expected)
    # It is the yaw of the extrinsic X-Y-Z convention.
    euler = _t(rng.uniform(-1.5, 1.5, size=(N, 3)))
    q_ext = quat_from_euler_xyz(euler[:, 0], euler[:, 1], euler[:, 2], extrinsic=True)
    torch.testing.assert_close(yaw_from_quat(q_ext), euler[:, 2])


def test_wrap_to_pi_edge_cases() -> None:
    x = torch.tensor(
        [0.0, math.pi, -math.pi, 2 * math.pi, -2 * math.pi, 1.5 * math.pi, -1.5 * math.pi, 0.5], dtype=torch.float64
    )
    expected = torch.tensor([0.0, math.pi, math.pi, 0.0, 0.0, -0.5 * math.pi, 0.5 * math.pi, 0.5], dtype=torch.float64)
    torch.testing.assert_close(wrap_to_pi(x), expected)
    # Odd multiples of pi land on +-pi (either is the same angle, rounding decides).
    odd = wrap_to_pi(torch.tensor([3 * math.pi, -3 * math.pi, 101 * math.pi], dtype=torch.float64))
    torch.testing.assert_close(odd.abs(), torch.full((3,), math.pi, dtype=torch.float64))


def test_wrap_to_pi_range_and_equivalence(rng: np.random.Generator) -> None:
    for dtype in (torch.float32, torch.float64):
        x = torch.from_numpy(rng.uniform(-50.0, 50.0, size=1000)).to(dtype)
        w = wrap_to_pi(x)
        assert w.dtype == dtype
        assert bool((w > -math.pi - 1e-6).all()) and bool((w <= math.pi + 1e-6).all())
        torch.testing.assert_close(torch.sin(w), torch.sin(x), atol=1e-4, rtol=0.0)
        torch.testing.assert_close(torch.cos(w), torch.cos(x), atol=1e-4, rtol=0.0)


def test_wrap_to_pi_integer_input() -> None:
    w = wrap_to_pi(torch.tensor([4, -4]))
    assert w.is_floating_point()
    torch.testing.assert_close(w, torch.tensor([4 - 2 * math.pi, 2 * math.pi - 4], dtype=w.dtype))


def test_projected_gravity() -> None:
    identity = torch.tensor([[1.0, 0.0, 0.0, 0.0]])
    torch.testing.assert_close(projected_gravity(identity), torch.tensor([[0.0, 0.0, -1.0]]))
    # Pitched nose-down by 90 degrees about y: gravity points along body +x.
    q = quat_from_angle_axis(torch.tensor([math.pi / 2]), torch.tensor([[0.0, 1.0, 0.0]]))
    torch.testing.assert_close(projected_gravity(q), torch.tensor([[1.0, 0.0, 0.0]]))


def test_projected_gravity_matches_rotate_inverse(rng: np.random.Generator) -> None:
    q = _t(_random_quats(rng))
    g = torch.tensor([0.0, 0.0, -1.0], dtype=torch.float64).expand(N, 3)
    torch.testing.assert_close(projected_gravity(q), quat_rotate_inverse(q, g))


def test_normalize(rng: np.random.Generator) -> None:
    x = _t(rng.normal(size=(N, 4)) * 5.0)
    n = normalize(x)
    torch.testing.assert_close(torch.linalg.vector_norm(n, dim=-1), torch.ones(N, dtype=torch.float64))
    torch.testing.assert_close(n * torch.linalg.vector_norm(x, dim=-1, keepdim=True), x)
    assert torch.isfinite(normalize(torch.zeros(2, 4))).all()


def test_float32_extra_batch_dims_and_broadcasting(rng: np.random.Generator) -> None:
    q = torch.from_numpy(_random_quats(rng, 24)).float().reshape(2, 3, 4, 4)
    v = torch.from_numpy(rng.normal(size=(24, 3))).float().reshape(2, 3, 4, 3)
    r = quat_rotate(q, v)
    assert r.shape == (2, 3, 4, 3) and r.dtype == torch.float32
    torch.testing.assert_close(quat_rotate_inverse(q, r), v, atol=1e-5, rtol=1e-5)
    assert quat_mul(q, q[0, 0, 0]).shape == (2, 3, 4, 4)
    assert projected_gravity(q).shape == (2, 3, 4, 3)
    assert yaw_from_quat(q).shape == (2, 3, 4)
    # A single vector broadcasts against a batch of quaternions.
    ez = torch.tensor([0.0, 0.0, 1.0])
    torch.testing.assert_close(quat_rotate(q, ez), quat_rotate(q, ez.expand(2, 3, 4, 3)))


def test_bad_shapes_raise() -> None:
    with pytest.raises(ValueError, match=r"\(\.\.\., 4\)"):
        quat_mul(torch.zeros(3, 3), torch.zeros(3, 4))
    with pytest.raises(ValueError, match=r"\(\.\.\., 3\)"):
        quat_rotate(torch.zeros(3, 4), torch.zeros(3, 4))
    with pytest.raises(TypeError):
        quat_conjugate(np.zeros((3, 4)))  # type: ignore[arg-type]


@pytest.mark.skipif(not torch.cuda.is_available(), reason="CUDA not available")
def test_cuda_device() -> None:
    q = normalize(torch.randn(8, 4, device="cuda"))
    v = torch.randn(8, 3, device="cuda")
    assert quat_rotate(q, v).device.type == "cuda"
    assert projected_gravity(q).device.type == "cuda"
    assert quat_from_euler_xyz(v[:, 0], v[:, 1], v[:, 2]).device.type == "cuda"


def test_roll_from_gravity_reads_the_roll_of_a_rolled_base():
    from legged_traverse.utils.math import projected_gravity, quat_from_angle_axis, roll_from_gravity

    angles = torch.tensor([-0.7, 0.0, 0.3, 1.2])
    q = quat_from_angle_axis(angles, torch.tensor([1.0, 0.0, 0.0]).expand(4, 3))
    torch.testing.assert_close(roll_from_gravity(projected_gravity(q)), angles)


def test_rotation_rows_are_the_rotation_and_gravity_in_the_body_frame(rng):
    q = normalize(torch.tensor(rng.normal(size=(64, 4))))
    v = torch.tensor(rng.normal(size=(64, 3)))
    rows = rotation_rows(q)
    torch.testing.assert_close((v.unsqueeze(1) @ rows[:, :3]).squeeze(1), quat_rotate_inverse(q, v))
    for k in range(3):  # row k: world axis k in the body frame
        axis = torch.zeros(64, 3, dtype=q.dtype)
        axis[:, k] = 1.0
        torch.testing.assert_close(rows[:, k], quat_rotate_inverse(q, axis))
    torch.testing.assert_close(rows[:, 3], projected_gravity(q))
    torch.testing.assert_close(rotation_rows(q, rotation_map(q.dtype, q.device)), rows)


def test_a_strided_selector_is_a_view_only_where_asked():
    from legged_traverse.utils.views import selector

    assert selector([2, 3, 4]) == slice(2, 5)
    assert isinstance(selector([0, 3, 6, 9]), torch.Tensor)  # by default a gather: the reader gets a copy
    assert selector([0, 3, 6, 9], strided=True) == slice(0, 10, 3)
    x = torch.arange(12.0).view(1, 12)
    assert x[:, selector([0, 3, 6, 9], strided=True)].tolist() == [[0.0, 3.0, 6.0, 9.0]]
    assert isinstance(selector([0, 3, 7], strided=True), torch.Tensor)  # not evenly spaced
    assert isinstance(selector([9, 6, 3], strided=True), torch.Tensor)  # decreasing: not a slice
