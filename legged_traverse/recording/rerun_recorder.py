"""Rollout recordings for rerun (``.rrd`` files).

They hold bodies, skeleton, trunk box, command arrow, floor contacts and, on obstacle tasks, the obstacle meshes, the
occupied collision-domain points and the links flagged as colliding.

rerun-sdk is imported here only, when a recording is asked for, so training runs without it.
"""

from __future__ import annotations

import os

import numpy as np
import torch

from legged_traverse.tasks.protocols import CollisionTask, ObstacleTask
from legged_traverse.utils.math import quat_rotate

ENV_SPACING = 2.0  # [m] every env is its own world at the origin; recordings lay them side by side along y
_LEG_CHAIN = ("hip", "thigh", "calf", "foot")


def _import_rerun():
    try:
        import rerun as rr
    except ImportError:
        raise ImportError("recording needs rerun-sdk: pip install 'rerun-sdk>=0.20' (or the [viz] extra)") from None
    return rr


class RerunRecorder:
    """Writes a few envs of a rollout to ``path``.

    Args:
        path: The ``.rrd`` file to write.
        env: A :class:`~legged_traverse.envs.legged_robot.LeggedRobot`.
        num_envs: How many envs (the first ones) to record.
    """

    def __init__(self, path: str, env, num_envs: int = 4) -> None:
        rr = _import_rerun()
        self.rr = rr
        self.path = path
        self.n = max(1, min(num_envs, env.num_envs))
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        self.rec = rr.RecordingStream("legged_traverse")
        self.rec.save(path)
        m = env.scene.model
        self.link_names = list(env.link_names)
        self.link_body_ids = torch.tensor([m.body(n).id for n in self.link_names], dtype=torch.long)
        self.legs = sorted({n.split("_")[0] for n in self.link_names if "_" in n})
        self.chain_idx = [
            [self.link_names.index("base")] + [self.link_names.index(f"{leg}_{p}") for p in _LEG_CHAIN]
            for leg in self.legs
        ]
        trunk = m.geom("base_trunk").id if "base_trunk" in {m.geom(i).name for i in range(m.ngeom)} else None
        self.trunk_half = m.geom_size[trunk].tolist() if trunk is not None else [0.19, 0.05, 0.06]
        self.offsets = np.stack([np.array([0.0, ENV_SPACING * i, 0.0]) for i in range(self.n)])
        self.rec.log(
            "world/ground",
            rr.Boxes3D(
                centers=[[2.0, ENV_SPACING * (self.n - 1) / 2, -0.005]],
                half_sizes=[[4.5, ENV_SPACING * self.n / 2 + 0.5, 0.005]],
                colors=[[120, 120, 120]],
            ),
            static=True,
        )

    def _log_obstacles(self, env, step: int) -> None:
        """Obstacle meshes of envs that are new or were reset since the last step (geometry changes on reset)."""
        if not isinstance(env, ObstacleTask):
            return
        course = env.course
        from legged_traverse.terrain.meshes import boxes_mesh

        fresh = range(self.n) if step == 0 else [i for i in range(self.n) if int(env.episode_length_buf[i]) == 0]
        for i in fresh:
            mesh = boxes_mesh(course.centers[i].cpu().numpy(), course.halves[i].cpu().numpy(), self.offsets[i])
            name = course.names[int(course.type_idx[i])]
            label = f"{name} {float(course.difficulty()[i]):.2f} m (level {int(course.level[i])})"
            if len(mesh.vertices):
                self.rec.log(
                    f"world/env{i}/obstacle",
                    self.rr.Mesh3D(
                        vertex_positions=mesh.vertices,
                        triangle_indices=mesh.faces,
                        vertex_normals=mesh.vertex_normals,
                        albedo_factor=[150, 120, 90],
                    ),
                )
            self.rec.log(f"world/env{i}/obstacle_label", self.rr.TextDocument(label))

    def _log_collisions(self, env, xpos: np.ndarray) -> None:
        """Occupied collision-domain points and the links flagged as colliding (c_t)."""
        if not isinstance(env, CollisionTask):
            return
        from legged_traverse.tasks.traverse.collision import grid_points
        from legged_traverse.utils.math import yaw_from_quat

        yaw = yaw_from_quat(env.base_quat[: self.n]).cpu()
        pts = grid_points(env.base_pos[: self.n].cpu(), yaw, env.domain_offsets.cpu()).numpy()
        occupied = env.collision_domain[: self.n].cpu().numpy()
        labels = env.collision_labels[: self.n].cpu().numpy()
        for i in range(self.n):
            self.rec.log(
                f"world/env{i}/collision_domain",
                self.rr.Points3D(pts[i][occupied[i]] + self.offsets[i], radii=0.012, colors=[[250, 200, 30]]),
            )
            self.rec.log(
                f"world/env{i}/colliding_links",
                self.rr.Points3D(
                    xpos[i][labels[i]],
                    radii=0.04,
                    colors=[[255, 0, 200]],
                    labels=[n for n, hit in zip(self.link_names, labels[i], strict=True) if hit],
                ),
            )

    def log_step(self, env, step: int) -> None:
        """Log the state of the recorded envs after ``env.step``."""
        rr, n = self.rr, self.n
        self.rec.set_time("step", sequence=step)
        self._log_obstacles(env, step)
        xpos = env.sim.data_view("xpos")[:n][:, self.link_body_ids].cpu().numpy() + self.offsets[:, None, :]
        quat = env.base_quat[:n].cpu()
        contact = (env.link_floor_force[:n] > env.cfg.asset.contact_force_threshold).cpu().numpy()
        cmd_body = torch.zeros(n, 3)
        cmd_body[:, :2] = env.commands[:n, :2].cpu()
        cmd_world = quat_rotate(quat, cmd_body).numpy()
        vel_world = quat_rotate(quat, env.base_lin_vel[:n].cpu()).numpy()
        for i in range(n):
            base = f"world/env{i}"
            self.rec.log(f"{base}/links", rr.Points3D(xpos[i], radii=0.015, labels=self.link_names, show_labels=False))
            self.rec.log(f"{base}/skeleton", rr.LineStrips3D([xpos[i][c] for c in self.chain_idx], radii=0.008))
            w, x, y, z = quat[i].tolist()
            self.rec.log(
                f"{base}/trunk",
                rr.Boxes3D(
                    centers=[xpos[i][0]], half_sizes=[self.trunk_half], quaternions=[rr.Quaternion(xyzw=[x, y, z, w])]
                ),
            )
            self.rec.log(
                f"{base}/command", rr.Arrows3D(origins=[xpos[i][0]], vectors=[cmd_world[i]], colors=[[40, 160, 255]])
            )
            self.rec.log(
                f"{base}/velocity", rr.Arrows3D(origins=[xpos[i][0]], vectors=[vel_world[i]], colors=[[255, 160, 40]])
            )
            hit = xpos[i][contact[i]]
            self.rec.log(f"{base}/contacts", rr.Points3D(hit, radii=0.03, colors=[[230, 40, 40]]))
            err = float(torch.norm(env.commands[i, :2] - env.base_lin_vel[i, :2]))
            self.rec.log(f"metrics/env{i}/lin_vel_error", rr.Scalars(err))
        self._log_collisions(env, xpos)

    def close(self) -> str:
        """Flush and return the recording's path."""
        self.rec.flush()
        self.rec.disconnect()
        return self.path
