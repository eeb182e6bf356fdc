"""Speed of a task: ``python -m legged_traverse.scripts.benchmark --task go2_flat --num_envs 4096``.

``--num_envs`` takes one count or a comma-separated list (``4096,16384``): one line of JSON per count, each with
- ``physics_steps_per_s``: world-steps of MuJoCo-Warp alone (the captured decimation loop, no env logic),
- ``env_steps_per_s_physics``: the same in env steps (``physics_steps_per_s / decimation``),
- ``bare_physics_steps_per_s``: world-steps of the bare robot on the floor (no sensors, no obstacle slots, no
  per-world fields): the ceiling for the task's physics,
- ``env_steps_per_s_step``: env steps of ``env.step`` with random actions (physics + rewards + obs + resets),
- ``env_steps_per_s_ppo``: env steps of full PPO iterations with the task's own runner and networks,
- ``card``: the device's name; on obstacle tasks, ``collision_domain_ms``: one evaluation of the collision-domain
  grid for all envs.
The first call of each phase (kernel compile, graph capture) is excluded. The env's health flags are read once
before and once after the timed phases (``env.check_health()``), as the runner does once per iteration.
"""

from __future__ import annotations

import contextlib
import json
import sys
import time

import torch

import legged_traverse.tasks  # noqa: F401
from legged_traverse.registry import task_registry
from legged_traverse.runner_factory import make_runner
from legged_traverse.sim.scene import build_scene
from legged_traverse.sim.warp_sim import SimOptions, WarpSim
from legged_traverse.tasks.protocols import CollisionTask
from legged_traverse.utils.cli import (
    add_device_arg,
    add_import_arg,
    default_device,
    new_parser,
    one_line_errors,
    seed_everything,
)
from legged_traverse.utils.declared_ranges import RANGES, check_options
from legged_traverse.utils.provenance import card_name


def _sync(device: str) -> None:
    if device.startswith("cuda"):
        torch.cuda.synchronize()


def benchmark(task: str, num_envs: int, device: str, steps: int, iterations: int, step_graph: bool = False) -> dict:
    """Time ``task`` with ``num_envs`` envs on ``device``: physics alone, the bare robot, ``env.step`` and PPO.

    Args:
        task: a registered task name.
        num_envs: how many envs (worlds) to simulate.
        device: the torch device, e.g. ``"cuda:0"`` or ``"cpu"``.
        steps: env steps per timed phase.
        iterations: timed PPO iterations (after one untimed warm-up iteration).
        step_graph: replay the post-physics part of the step as a CUDA graph (``sim.cuda_graph_step``; CUDA only).

    Returns:
        The JSON line's fields (see the module docstring).
    """
    env_cfg, train_cfg = task_registry.make_cfgs(task)
    env_cfg.env.num_envs = num_envs
    env_cfg.sim.cuda_graph_step = bool(step_graph)
    seed_everything(0)
    t0 = time.perf_counter()
    env = task_registry.make_env(task, env_cfg, device=device, verbose=False)
    warm = 1 + (env.step_graph.warmup + 1 if env.step_graph is not None else 0)
    for _ in range(warm):  # compile, the physics graph's capture, the step graph's warm-up and capture
        env.step(torch.zeros(num_envs, env.num_actions, device=device))
    env.check_health()  # from here on the steps leave the overflow flags to us
    _sync(device)
    setup_s = time.perf_counter() - t0

    physics = _physics_steps_per_s(env.sim, steps, device)
    bare = _physics_steps_per_s(_bare_sim(env, device), steps, device)

    actions = torch.zeros(num_envs, env.num_actions, device=device)
    t = time.perf_counter()
    for _ in range(steps):
        actions.normal_(0.0, 0.5)
        env.step(actions)
    _sync(device)
    stepping = steps * num_envs / (time.perf_counter() - t)
    env.check_health()

    extra = _collision_domain_timing(env, device) if isinstance(env, CollisionTask) else {}

    with contextlib.redirect_stdout(sys.stderr):  # rsl-rl prints the networks: keep stdout one line of JSON
        runner = make_runner(env, train_cfg, log_dir=None, device=device)
    runner.learn(1)  # warm-up iteration
    _sync(device)
    t = time.perf_counter()
    runner.learn(iterations)
    _sync(device)
    ppo_s = time.perf_counter() - t
    ppo = iterations * train_cfg.runner.num_steps_per_env * num_envs / ppo_s
    env.check_health()

    card = card_name(device)
    return {
        "task": task,
        "num_envs": num_envs,
        "device": device,
        "card": card,
        "decimation": env.sim.options.decimation,
        "cuda_graph": env.sim.use_graph,
        "step_graph": env.step_graph is not None,
        "setup_s": round(setup_s, 2),
        "physics_steps_per_s": round(physics),
        "env_steps_per_s_physics": round(physics / env.sim.options.decimation),
        "bare_physics_steps_per_s": round(bare),
        "env_steps_per_s_step": round(stepping),
        "env_steps_per_s_ppo": round(ppo),
        "ppo_iteration_s": round(ppo_s / iterations, 4),
        "nonfinite_resets": int(env.nonfinite_total),
        **extra,
    }


def _physics_steps_per_s(sim: WarpSim, steps: int, device: str) -> float:
    """World-steps per second of ``sim`` alone (its first step, compile and capture, untimed)."""
    sim.step()
    _sync(device)
    t = time.perf_counter()
    for _ in range(steps):
        sim.step()
    _sync(device)
    return steps * sim.options.decimation * sim.num_worlds / (time.perf_counter() - t)


def _bare_sim(env, device: str) -> WarpSim:
    """The task's robot (its PD gains included) standing on the floor and nothing else.

    No contact sensors, no obstacle slots, no per-world fields.
    """
    c = env.cfg
    scene = build_scene(c.asset.file, [], c.sim.dt, int(c.sim.solver_iterations), int(c.sim.ls_iterations))
    env._configure_model(scene.model)
    bare = WarpSim(scene.model, SimOptions(**{**vars(env.sim.options), "batched_fields": ()}))
    bare.qpos.copy_(env.safe_qpos[:, : bare.qpos.shape[1]].expand_as(bare.qpos))  # the start pose
    bare.ctrl.copy_(env.default_dof_pos.expand_as(bare.ctrl))
    return bare


def _collision_domain_timing(env, device: str, reps: int = 50) -> dict:
    """Milliseconds per evaluation of the collision-domain occupancy h_t for all envs."""
    from legged_traverse.tasks.traverse.collision import occupancy
    from legged_traverse.utils.math import yaw_from_quat

    def once():
        return occupancy(
            env.base_pos, yaw_from_quat(env.base_quat), env.domain_offsets, env.course.centers, env.course.halves
        )

    once()
    _sync(device)
    t = time.perf_counter()
    for _ in range(reps):
        once()
    _sync(device)
    return {
        "collision_domain_ms": round(1e3 * (time.perf_counter() - t) / reps, 3),
        "collision_domain_points": int(env.domain_offsets.shape[0]),
        "links_in_collision_mean": round(float(env.collision_labels.float().sum(1).mean()), 3),
    }


def build_parser():
    """The arguments of benchmark: the task, the env counts, the device, the timed steps and iterations."""
    p = new_parser(__doc__.splitlines()[0])
    p.add_argument("--task", default="go2_flat", help="registered task name")
    add_import_arg(p)
    p.add_argument("--num_envs", default="4096", help="one count or a comma-separated list, e.g. 4096,16384")
    add_device_arg(p)
    p.add_argument("--steps", type=int, default=200, help="steps per timed phase")
    p.add_argument("--iterations", type=int, default=5, help="timed PPO iterations")
    p.add_argument("--step_graph", action="store_true", help="replay the post-physics step as a CUDA graph")
    return p


@one_line_errors
def main(argv: list[str] | None = None) -> None:
    """Benchmark ``--task`` at each count of ``--num_envs``; prints one JSON line per count."""
    a = build_parser().parse_args(argv)
    check_options(a)  # --steps, --iterations: whole numbers >= 1
    counts = _env_counts(a.num_envs)
    device = default_device(a.device)
    for n in counts:
        print(json.dumps(benchmark(a.task, n, device, a.steps, a.iterations, a.step_graph)), flush=True)


def _env_counts(text: str) -> list[int]:
    """``"4096,16384"`` -> [4096, 16384]; ValueError for a non-number or a count outside ``--num_envs``'s range."""
    try:
        counts = [int(part) for part in text.split(",")]
    except ValueError:
        raise ValueError(f"--num_envs takes counts separated by commas (e.g. 4096,16384), got {text!r}") from None
    for n in counts:
        RANGES.check("--num_envs", n)
    return counts


if __name__ == "__main__":
    main()
