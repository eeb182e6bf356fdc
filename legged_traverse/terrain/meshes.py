"""Meshes of the obstacle boxes (trimesh), from the same geometry the simulator, labels and grid use."""

from __future__ import annotations

import numpy as np
import trimesh

from legged_traverse.terrain.course import PARKED_CENTER


def boxes_mesh(centers: np.ndarray, halves: np.ndarray, offset=(0.0, 0.0, 0.0)) -> trimesh.Trimesh:
    """One mesh of axis-aligned boxes (parked slots skipped).

    Args:
        centers: Shape: (b, 3).
        halves: Shape: (b, 3).
        offset: Translation added to every box (to lay several envs side by side).
    """
    parts = []
    for c, h in zip(np.asarray(centers, dtype=float), np.asarray(halves, dtype=float), strict=True):
        if c[2] <= PARKED_CENTER[2] / 2:
            continue
        box = trimesh.creation.box(extents=2.0 * h)
        box.apply_translation(c + np.asarray(offset))
        parts.append(box)
    if not parts:
        return trimesh.Trimesh()
    return trimesh.util.concatenate(parts)


def course_mesh(course, env_ids, spacing: float = 2.0) -> trimesh.Trimesh:
    """The obstacles of ``env_ids`` in one mesh, env k shifted by ``k * spacing`` along y."""
    meshes = [
        boxes_mesh(course.centers[i].cpu().numpy(), course.halves[i].cpu().numpy(), (0.0, k * spacing, 0.0))
        for k, i in enumerate(env_ids)
    ]
    meshes = [m for m in meshes if len(m.vertices)]
    return trimesh.util.concatenate(meshes) if meshes else trimesh.Trimesh()


def export_course(course, env_ids, path: str, spacing: float = 2.0) -> str:
    """Write the course of ``env_ids`` as a mesh file; the format follows the extension (.obj, .stl, .glb, .ply)."""
    mesh = course_mesh(course, env_ids, spacing)
    if not len(mesh.vertices):
        raise ValueError("no obstacle geometry to export for these envs")
    mesh.export(path)
    return path
