"""Per-world obstacle slots vs. one shared course laid out in a grid: physics speed of both layouts.

``python -m legged_traverse.scripts.compare_layouts --num_envs 4096``

- ``slots``: every world holds one obstacle (box slots on a mocap body) at its own difficulty — what
  ``go2_traverse`` uses.
- ``grid``: every world holds the whole course (each of the task's obstacle types x ``--levels`` levels of static
  boxes on the world body, legged_gym-style) and each world's robot stands in its own cell of that grid.
Both use the same Go2 scene and the obstacle types the task (``--task``, default go2_traverse; ``--import`` loads a
user's) configures, with their geometry; robots stand under PD. Prints JSON, and writes it as
``layouts.json`` (with its provenance) to a new ``logs/analysis/<date>_compare_layouts/`` or ``--out_dir``.
"""

from __future__ import annotations

import json
import time
import types

import mujoco
import torch

import legged_traverse
import legged_traverse.tasks  # noqa: F401
from legged_traverse.eval.report_files import Outputs
from legged_traverse.registry import task_registry
from legged_traverse.sim.scene import build_scene
from legged_traverse.sim.warp_sim import SimOptions, WarpSim
from legged_traverse.terrain.course import ObstacleCourse
from legged_traverse.terrain.obstacles import Obstacle, level_values
from legged_traverse.utils.cli import (
    add_device_arg,
    add_import_arg,
    add_logs_root_arg,
    default_device,
    new_parser,
    one_line_errors,
)
from legged_traverse.utils.provenance import card_name, provenance

CELL = 4.0  # [m] grid pitch of the shared course


def _course_boxes(obstacles: list[Obstacle], levels: int):
    """All (type, level) obstacles of the course, each at its grid cell: list of (center, half) in world frame."""
    boxes = []
    for row, obstacle in enumerate(obstacles):
        for col, value in enumerate(level_values(obstacle.train_range, levels)):
            c, h = obstacle.boxes(value.view(1), torch.ones(1), 1.2)
            for k in range(c.shape[1]):
                boxes.append(((c[0, k] + torch.tensor([col * CELL, row * CELL, 0.0])).tolist(), h[0, k].tolist()))
    return boxes


def _grid_model(asset_file: str, obstacles: list[Obstacle], levels: int) -> mujoco.MjModel:
    spec = mujoco.MjSpec.from_file(asset_file)
    floor = spec.worldbody.add_geom()
    floor.name, floor.type, floor.size = "floor", mujoco.mjtGeom.mjGEOM_PLANE, [0.0, 0.0, 0.05]
    for i, (c, h) in enumerate(_course_boxes(obstacles, levels)):
        g = spec.worldbody.add_geom()
        g.name, g.type, g.pos, g.size = f"course_{i}", mujoco.mjtGeom.mjGEOM_BOX, c, h
    return spec.compile()


def _time(sim: WarpSim, steps: int, device: str) -> float:
    sim.step()
    if device.startswith("cuda"):
        torch.cuda.synchronize()
    t = time.perf_counter()
    for _ in range(steps):
        sim.step()
    if device.startswith("cuda"):
        torch.cuda.synchronize()
    sim.check_overflow()
    return steps * sim.options.decimation * sim.num_worlds / (time.perf_counter() - t)


def _stand(sim: WarpSim, m: mujoco.MjModel, xy: torch.Tensor | None) -> None:
    key = mujoco.MjData(m)
    sim.qpos[:] = torch.tensor(key.qpos, dtype=torch.float)
    sim.qpos[:, 2] = 0.30
    legs = torch.tensor([0.0, 0.9, -1.8] * 4)
    sim.qpos[:, 7:19] = legs
    sim.ctrl[:] = legs
    if xy is not None:
        sim.qpos[:, 0:2] = xy


def compare(num_envs: int, levels: int, steps: int, device: str, task: str = "go2_traverse") -> dict:
    """Time ``steps`` physics steps of ``num_envs`` standing robots in the slots layout and in the grid layout.

    Args:
        num_envs: Number of worlds.
        levels: Difficulty levels per obstacle type in the grid layout.
        steps: Physics steps to time per layout.
        device: Torch device.
        task: The obstacle task whose configured obstacle types (``obstacles.proportions``) make the course.

    Returns:
        The physics steps per second and geoms per world of each layout, with the device and card.

    Raises:
        ValueError: a task without obstacles.
    """
    cfg, _ = task_registry.make_cfgs(task)
    if not hasattr(cfg, "obstacles"):
        raise ValueError(f"task {task!r} has no obstacles to lay out")
    course = ObstacleCourse(types.SimpleNamespace(**vars(cfg.obstacles)), num_envs, device)
    obstacles = course.obstacles
    out = {
        "task": task,
        "obstacle_types": [o.name for o in obstacles],
        "num_envs": num_envs,
        "device": device,
        "card": card_name(device),
    }

    # slots: the task's scene and its own course code
    scene = build_scene(cfg.asset.file, list(cfg.asset.link_bodies), 0.005, 4, 8, obstacle_slots=course.num_slots)
    fields = ("geom_pos", "geom_size", "geom_rbound", "geom_aabb")
    sim = WarpSim(
        scene.model, SimOptions(num_worlds=num_envs, device=device, nconmax=64, njmax=320, batched_fields=fields)
    )
    slots = torch.tensor(scene.slot_geoms, device=device)
    rows, cols = torch.arange(num_envs, device=device).unsqueeze(1), slots.unsqueeze(0)
    sim.model_view("geom_pos")[rows, cols] = course.centers
    sim.model_view("geom_size")[rows, cols] = course.halves
    sim.model_view("geom_rbound")[rows, cols] = torch.norm(course.halves, dim=-1)
    sim.model_view("geom_aabb")[rows, cols, 1] = course.halves
    _stand(sim, scene.model, None)
    out["slots_physics_steps_per_s"] = round(_time(sim, steps, device))
    out["slots_geoms_per_world"] = int(scene.model.ngeom)
    del sim

    # grid: the whole course in every world, robots spread over the cells
    m = _grid_model(cfg.asset.file, obstacles, levels)
    sim = WarpSim(m, SimOptions(num_worlds=num_envs, device=device, nconmax=64, njmax=320))
    cell = torch.arange(num_envs, device=device) % (len(obstacles) * levels)
    xy = torch.stack([(cell % levels).float() * CELL, (cell // levels).float() * CELL], dim=1)
    _stand(sim, m, xy)
    out["grid_physics_steps_per_s"] = round(_time(sim, steps, device))
    out["grid_geoms_per_world"] = int(m.ngeom)
    return out


def build_parser():
    """compare_layouts' arguments: the envs, the grid's levels, the timed steps, the device and the output folder."""
    p = new_parser(__doc__.splitlines()[0])
    p.add_argument("--task", default="go2_traverse", help="obstacle task whose obstacle types make the course")
    p.add_argument("--num_envs", type=int, default=4096, help="worlds (standing robots)")
    p.add_argument("--levels", type=int, default=10, help="difficulty levels per obstacle type in the grid layout")
    p.add_argument("--steps", type=int, default=100, help="physics steps timed per layout")
    add_device_arg(p)
    p.add_argument(
        "--out_dir",
        default=None,
        help="where layouts.json goes (default: a new <logs_root>/analysis/<date>_compare_layouts/)",
    )
    add_logs_root_arg(p)
    add_import_arg(p)
    return p


@one_line_errors
def main(argv: list[str] | None = None) -> dict:
    """Parse ``argv`` (default: ``sys.argv``), compare the two layouts, print the result as JSON and write it."""
    a = build_parser().parse_args(argv)
    device = default_device(a.device)
    result = compare(a.num_envs, a.levels, a.steps, device, a.task)
    record = provenance("legged_traverse.scripts.compare_layouts", argv, None, device)
    out = Outputs.for_run(a.out_dir, a.logs_root or legged_traverse.LOGS_DIR, "compare_layouts", record)
    with open(out.path("layouts.json"), "w") as f:
        json.dump({**result, "provenance": record}, f)
        f.write("\n")
    print(json.dumps(result))
    out.finish()
    return result


if __name__ == "__main__":
    main()
