"""Show the obstacle course: ``python -m legged_traverse.scripts.show_course [--png docs/figures/course.png]``.

Builds ``go2_traverse`` with one env per (obstacle type, level) — easy, middle and hard by default — places each
env's obstacle from the same geometry description the simulator uses, lets the robots stand for a moment, and
writes any of: a rerun recording (``--rrd``), the course as a mesh file (``--mesh``, format by extension), and a
rendered overview picture (``--png``).
"""

from __future__ import annotations

import numpy as np
import torch

import legged_traverse.tasks  # noqa: F401
from legged_traverse.registry import task_registry
from legged_traverse.utils.cli import add_import_arg, new_parser, one_line_errors

SPACING = 2.0  # [m] between envs in the pictures


def build_showcase(task: str, levels: list[int], test_ranges: bool, device: str = "cpu"):
    """An env with one world per (type, level), its obstacle placed; returns (env, [(type, level, value)])."""
    cfg, _ = task_registry.make_cfgs(task)
    cfg.obstacles.use_test_ranges = test_ranges
    n_types = sum(1 for v in cfg.obstacles.proportions.values() if float(v) > 0)
    cfg.env.num_envs = n_types * len(levels)
    cfg.observations.add_noise = False
    cfg.events.push = None
    env = task_registry.make_env(task, cfg, device=device, verbose=False)
    course = env.course
    if any(not 0 <= lv < course.num_levels for lv in levels):
        raise ValueError(f"--levels must be in [0, {course.num_levels - 1}], got {levels}")
    course.type_idx[:] = torch.arange(n_types, device=env.device).repeat_interleave(len(levels))
    course.level[:] = torch.tensor(levels, device=env.device).repeat(n_types)
    ids = torch.arange(env.num_envs, device=env.device)
    course.rebuild(ids)
    env._write_slot_geometry(ids)
    values = course.difficulty()
    info = [
        (course.names[int(t)], int(lv), float(v))
        for t, lv, v in zip(course.type_idx, course.level, values, strict=True)
    ]
    return env, info


def render_png(env, info, path: str) -> None:
    """Matplotlib overview: one panel per env, obstacle boxes and the robot's trunk at its spawn point."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from legged_traverse.terrain.meshes import boxes_mesh

    types = list(dict.fromkeys(t for t, _, _ in info))
    cols = len(info) // len(types)
    fig = plt.figure(figsize=(4.2 * cols, 3.6 * len(types)))
    trunk = np.array(env.scene.model.geom_size[env.scene.model.geom("base_trunk").id])
    for k, (name, level, value) in enumerate(info):
        ax = fig.add_subplot(len(types), cols, k + 1, projection="3d")
        mesh = boxes_mesh(env.course.centers[k].cpu().numpy(), env.course.halves[k].cpu().numpy())
        if len(mesh.vertices):
            ax.add_collection3d(
                Poly3DCollection(
                    mesh.vertices[mesh.faces],
                    facecolor=(0.65, 0.5, 0.35, 0.55),
                    edgecolor=(0.3, 0.2, 0.1, 0.4),
                    linewidth=0.3,
                )
            )
        base = env.base_pos[k].cpu().numpy()
        robot = boxes_mesh(base[None], trunk[None])
        ax.add_collection3d(Poly3DCollection(robot.vertices[robot.faces], facecolor=(0.2, 0.4, 0.9, 0.8)))
        links = env.sim.data_view("xpos")[k].cpu().numpy()[1:]
        ax.scatter(links[:, 0], links[:, 1], links[:, 2], s=4, c="navy")
        ax.set_xlim(-0.5, 3.5)
        ax.set_ylim(-1.5, 1.5)
        ax.set_zlim(0.0, 1.0)
        ax.set_box_aspect((4.0, 3.0, 1.0))
        ax.view_init(elev=22, azim=-60)
        ax.set_title(f"{name}, level {level}: {value:.2f} m", fontsize=10)
        ax.tick_params(labelsize=6)
    fig.suptitle("go2_traverse obstacles (one world each); robot spawns at x = 0 facing +x", fontsize=12)
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def build_parser():
    """The arguments of show_course: the task, the levels, the ranges, and which of the three outputs to write."""
    p = new_parser(__doc__.splitlines()[0])
    p.add_argument("--task", default="go2_traverse", help="registered task name")
    add_import_arg(p)
    p.add_argument("--levels", type=int, nargs="+", default=[0, 5, 9], help="curriculum levels to show")
    p.add_argument("--test_ranges", action="store_true", help="use the test ranges of Table I")
    p.add_argument("--steps", type=int, default=25, help="env steps the robots stand before the snapshot")
    p.add_argument("--rrd", default=None, help="write a rerun recording here (default: none)")
    p.add_argument("--mesh", default=None, help="export the course mesh here, .obj/.stl/.glb/.ply (default: none)")
    p.add_argument("--png", default=None, help="render an overview picture here (default: none)")
    return p


@one_line_errors
def main(argv: list[str] | None = None) -> None:
    """Parse ``argv`` (default: ``sys.argv``), stand the robots, then write the recording, mesh or picture asked for."""
    a = build_parser().parse_args(argv)
    env, info = build_showcase(a.task, a.levels, a.test_ranges)
    recorder = None
    if a.rrd:
        from legged_traverse.recording.rerun_recorder import RerunRecorder

        recorder = RerunRecorder(a.rrd, env, num_envs=env.num_envs)
    zeros = torch.zeros(env.num_envs, env.num_actions)
    for t in range(a.steps):
        env.step(zeros)
        if recorder is not None:
            recorder.log_step(env, t)
    if recorder is not None:
        print(f"recording: {recorder.close()}")
    if a.mesh:
        from legged_traverse.terrain.meshes import export_course

        print(f"course mesh: {export_course(env.course, list(range(env.num_envs)), a.mesh, SPACING)}")
    if a.png:
        render_png(env, info, a.png)
        print(f"overview: {a.png}")
    for name, level, value in info:
        print(f"{name:>10} level {level}: {value:.3f} m")


if __name__ == "__main__":
    main()
