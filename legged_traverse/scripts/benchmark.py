"""Speed of a task: ``python -m legged_traverse.scripts.benchmark --task go2_flat --num_envs 4096``.

Prints JSON with
- ``physics_steps_per_s``: world-steps of MuJoCo-Warp alone (the captured decimation loop, no env logic),
- ``env_steps_per_s_stepping``: env steps of ``env.step`` with random actions (physics + rewards + obs + resets),
- ``env_steps_per_s_ppo``: env steps of full PPO iterations (rollout with the policy + PPO update),
- on obstacle tasks, ``collision_domain_ms``: one evaluation of the collision-domain grid for all envs.
The first call of each phase (kernel compile, graph capture) is excluded.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
import time

import torch

import legged_traverse.envs  # noqa: F401
from legged_traverse.registry import task_registry
from legged_traverse.utils.cli import default_device, one_line_errors, seed_everything
from legged_traverse.utils.runner_factory import make_runner


def _sync(device: str) -> None:
    if device.startswith("cuda"):
        torch.cuda.synchronize()


def benchmark(task: str, num_envs: int, device: str, steps: int, iterations: int) -> dict:
    env_cfg, train_cfg = task_registry.make_cfgs(task)
    env_cfg.env.num_envs = num_envs
    seed_everything(0)
    t0 = time.perf_counter()
    env = task_registry.make_env(task, env_cfg, device=device, verbose=False)
    env.step(torch.zeros(num_envs, env.num_actions, device=device))  # compile + capture
    _sync(device)
    setup_s = time.perf_counter() - t0

    t = time.perf_counter()
    for _ in range(steps):
        env.sim.step()
    _sync(device)
    physics = steps * env.sim.options.decimation * num_envs / (time.perf_counter() - t)

    actions = torch.zeros(num_envs, env.num_actions, device=device)
    t = time.perf_counter()
    for _ in range(steps):
        actions.normal_(0.0, 0.5)
        env.step(actions)
    _sync(device)
    stepping = steps * num_envs / (time.perf_counter() - t)

    extra = _collision_domain_timing(env, device) if hasattr(env, "collision_domain") else {}

    with contextlib.redirect_stdout(sys.stderr):  # rsl-rl prints the networks: keep stdout one line of JSON
        runner = make_runner(env, train_cfg, log_dir=None, device=device)
    runner.learn(1)  # warm-up iteration
    _sync(device)
    t = time.perf_counter()
    runner.learn(iterations)
    _sync(device)
    ppo_s = time.perf_counter() - t
    ppo = iterations * train_cfg.runner.num_steps_per_env * num_envs / ppo_s

    card = torch.cuda.get_device_name(torch.device(device)) if device.startswith("cuda") else "cpu"
    return {
        "task": task,
        "num_envs": num_envs,
        "device": device,
        "card": card,
        "decimation": env.sim.options.decimation,
        "cuda_graph": env.sim.use_graph,
        "setup_s": round(setup_s, 2),
        "physics_steps_per_s": round(physics),
        "env_steps_per_s_stepping": round(stepping),
        "env_steps_per_s_ppo": round(ppo),
        "ppo_iteration_s": round(ppo_s / iterations, 4),
        "nonfinite_resets": int(env.nonfinite_total),
        **extra,
    }


def _collision_domain_timing(env, device: str, reps: int = 50) -> dict:
    """Milliseconds per evaluation of the collision-domain occupancy h_t for all envs."""
    from legged_traverse.envs.collision import occupancy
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


@one_line_errors
def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--task", default="go2_flat")
    p.add_argument("--num_envs", type=int, default=4096)
    p.add_argument("--device", default=None)
    p.add_argument("--steps", type=int, default=200, help="steps per timed phase")
    p.add_argument("--iterations", type=int, default=5, help="timed PPO iterations")
    a = p.parse_args(argv)
    if a.num_envs < 1:
        raise ValueError(f"--num_envs must be at least 1, got {a.num_envs}")
    print(json.dumps(benchmark(a.task, a.num_envs, default_device(a.device), a.steps, a.iterations)))


if __name__ == "__main__":
    main()
