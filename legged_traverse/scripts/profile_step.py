"""Where the time of an env step and of a PPO iteration goes.

``python -m legged_traverse.scripts.profile_step --task go2_traverse --num_envs 4096``.

Per env step (random actions): physics; physics state read (with the collision labels); state update; events;
terminations; rewards; resets (with the curriculum and course rewrites, and the episode logs); observations (each
group, the history, the collision domain); and the host syncs the step makes (counted in a separate pass). Per PPO
iteration (the task's own runner and networks): rollout inference, env steps, storage, returns, the auxiliary
estimator pass and the PPO update; the host syncs of a whole iteration, the runner's included (run without a
log directory, so rsl-rl's logger makes none); and the kernel-launching ops of one PPO update, its optimizer steps
left out (``update_ops``). ``--set`` changes a setting as train.py's does, e.g. to compare
``train.algorithm.aux_cfg={..., 'fused': True}`` (the task's whole dict, ``fused`` set) with the default.

Sections are timed by wrapping methods of the env/algorithm *instances* from here, so the env's own code carries no
instrumentation. On CUDA a section is a pair of CUDA events (GPU time between them); on CPU, ``perf_counter``.
``ms`` is inclusive, ``self_ms`` leaves out the sections nested in it. Prints JSON, or a markdown table with
``--format md``.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
import time
from typing import Iterator, Sequence

import torch

import legged_traverse.tasks  # noqa: F401
from legged_traverse.registry import task_registry
from legged_traverse.runner_factory import make_runner
from legged_traverse.tasks.traverse import collision
from legged_traverse.utils.cli import (
    add_device_arg,
    add_import_arg,
    default_device,
    new_parser,
    one_line_errors,
    seed_everything,
)
from legged_traverse.utils.declared_ranges import check_options
from legged_traverse.utils.host_syncs import count_host_syncs
from legged_traverse.utils.op_count import counting_update_ops
from legged_traverse.utils.patching import MethodPatches
from legged_traverse.utils.provenance import card_name
from legged_traverse.utils.run_setup import apply_run_options

# (owner attribute path relative to the env, method, section name); owners missing on a task are skipped.
ENV_SECTIONS = (
    ("", "step", "env.step"),
    ("sim", "step", "physics"),
    ("", "_post_physics_step", "post-physics (the graph's part)"),
    ("", "_guard_physics", "physics guard"),
    ("", "_read_physics_state", "state read"),
    ("", "_read_joint_state", "joint state read"),
    ("", "_update_state", "state update"),
    ("", "_apply_events", "events"),
    ("", "_check_termination", "terminations"),
    ("", "_compute_reward", "rewards"),
    ("", "_log_step", "step log"),
    ("", "_reset", "resets"),
    ("", "_end_episodes", "episode ends (curriculum, log)"),
    ("", "_reset_physics", "reset physics"),
    ("", "_run_reset_events", "reset events"),
    ("course", "update_levels", "curriculum"),
    ("course", "rebuild", "course rebuild"),
    ("", "_write_slot_geometry", "course slot write"),
    ("", "_compute_observations", "observations"),
    ("", "_push_history", "history"),
    ("", "_book_log", "log booking"),
)
MODULE_SECTIONS = ((collision, "occupancy", "collision domain"), (collision, "link_collisions", "collision labels"))
ALG_SECTIONS = (
    ("act", "rollout inference"),
    ("process_env_step", "storage"),
    ("compute_returns", "returns"),
    ("update", "update"),  # self_ms: PPO's own pass; the aux pass is its child
    ("_aux_update", "aux estimator pass"),
)


class SectionTimer:
    """Times named sections (CUDA events on CUDA, ``perf_counter`` on CPU) and undoes its method wrappers."""

    def __init__(self, device: torch.device) -> None:
        self.cuda = device.type == "cuda"
        self.records: list[list] = []  # [name, start, end, parent index]
        self.stack: list[int] = []
        self._patches = MethodPatches()

    def _now(self):
        if not self.cuda:
            return time.perf_counter()
        event = torch.cuda.Event(enable_timing=True)
        event.record()
        return event

    @contextlib.contextmanager
    def section(self, name: str) -> Iterator[None]:
        """Time the ``with`` block as section ``name``, nested in the section open around it."""
        record = [name, self._now(), None, self.stack[-1] if self.stack else None]
        self.stack.append(len(self.records))
        self.records.append(record)
        try:
            yield
        finally:
            self.stack.pop()
            record[2] = self._now()

    def wrap(self, owner, method: str, name: str) -> None:
        """Time every call of ``owner.method`` as section ``name`` (an instance attribute shadows the method)."""

        def timing(original):
            def timed(*args, **kwargs):
                with self.section(name):
                    return original(*args, **kwargs)

            return timed

        self._patches.wrap(owner, method, timing)

    def unwrap(self) -> None:
        """Restore every method :meth:`wrap` replaced, newest first."""
        self._patches.undo()

    def reset(self) -> None:
        """Drop the recorded sections (the wrapped methods stay wrapped)."""
        self.records.clear()

    def summary(self, per: int) -> dict[str, dict[str, float]]:
        """Milliseconds per ``per`` (steps or iterations): inclusive ``ms``, ``self_ms`` and ``calls`` per section."""
        if self.cuda:
            torch.cuda.synchronize()
        spans = [
            (s.elapsed_time(e) if self.cuda else 1e3 * (e - s)) if e is not None else 0.0 for _, s, e, _ in self.records
        ]
        own = list(spans)
        for i, (_, _, _, parent) in enumerate(self.records):
            if parent is not None:
                own[parent] -= spans[i]
        out: dict[str, dict[str, float]] = {}
        for i, (name, _, _, _) in enumerate(self.records):
            row = out.setdefault(name, {"ms": 0.0, "self_ms": 0.0, "calls": 0.0})
            row["ms"] += spans[i] / per
            row["self_ms"] += own[i] / per
            row["calls"] += 1.0 / per
        return {k: {f: round(v, 4) for f, v in row.items()} for k, row in out.items()}


def _owner(env, path: str):
    owner = env
    for part in filter(None, path.split(".")):
        owner = getattr(owner, part, None)
    return owner


def _sync(device: torch.device) -> None:
    if device.type == "cuda":
        torch.cuda.synchronize(device)


def profile(task: str, num_envs: int, device: str, steps: int, iterations: int, settings: Sequence[str] = ()) -> dict:
    """Profile ``steps`` env steps under random actions and ``iterations`` PPO iterations of ``task``.

    Args:
        task: Registered task name.
        num_envs: Number of envs.
        device: Torch device.
        steps: Timed env steps (and steps of the host-sync count).
        iterations: Timed PPO iterations.
        settings: ``--set`` settings (``env.<path>=<value>`` or ``train.<path>=<value>``), applied in order.

    Returns:
        Wall times, per-section times (see :meth:`SectionTimer.summary`) and host-sync counts, per env step and per
        PPO iteration.
    """
    env_cfg, train_cfg = task_registry.make_cfgs(task)
    apply_run_options(env_cfg, train_cfg, argparse.Namespace(num_envs=num_envs), settings)
    seed_everything(0)
    env = task_registry.make_env(task, env_cfg, device=device, verbose=False)
    dev = torch.device(device)
    actions = torch.zeros(num_envs, env.num_actions, device=dev)
    env.step(actions)  # compile + capture
    env.check_health()  # the caller owns the overflow read, as the runner will: steps stay free of host syncs

    with count_host_syncs() as syncs:
        for _ in range(steps):
            actions.normal_(0.0, 0.5)
            env.step(actions)

    timer = SectionTimer(dev)
    for path, method, name in ENV_SECTIONS:
        owner = _owner(env, path)
        if owner is not None and hasattr(owner, method):
            timer.wrap(owner, method, name)
    for module, function, name in MODULE_SECTIONS:
        timer.wrap(module, function, name)
    for group_name, group in env.obs_groups.items():
        timer.wrap(group, "compute", f"observations/{group_name}")
    _sync(dev)
    t = time.perf_counter()
    for _ in range(steps):
        actions.normal_(0.0, 0.5)
        env.step(actions)
    _sync(dev)
    wall_ms = 1e3 * (time.perf_counter() - t) / steps
    step_sections = timer.summary(per=steps)
    timer.reset()

    with contextlib.redirect_stdout(sys.stderr):  # rsl-rl prints the networks: keep stdout for the table
        runner = make_runner(env, train_cfg, log_dir=None, device=device)
    runner.learn(1)  # warm-up
    with count_host_syncs() as iteration_syncs, counting_update_ops(runner.alg) as update_ops:
        runner.learn(1)  # the runner's own host syncs (the rollout's finite check, PPO's loss .item() calls)
    for method, name in ALG_SECTIONS:
        if hasattr(runner.alg, method):
            timer.wrap(runner.alg, method, name)
    timer.reset()
    _sync(dev)
    t = time.perf_counter()
    runner.learn(iterations)
    _sync(dev)
    iteration_s = (time.perf_counter() - t) / iterations
    iteration_sections = timer.summary(per=iterations)
    timer.unwrap()
    env.check_health()

    card = card_name(str(dev))
    return {
        "task": task,
        "num_envs": num_envs,
        "device": device,
        "card": card,
        "timer": "cuda events" if dev.type == "cuda" else "perf_counter",
        "steps": steps,
        "iterations": iterations,
        "host_syncs_per_step": syncs.total / steps,
        "host_sync_calls": dict(syncs.calls),
        "env_step_wall_ms": round(wall_ms, 4),
        "env_step": step_sections,
        "host_syncs_per_iteration": iteration_syncs.total,
        "host_sync_calls_per_iteration": dict(iteration_syncs.calls),
        "update_ops": update_ops.total,
        "ppo_iteration_wall_s": round(iteration_s, 4),
        "ppo_iteration": iteration_sections,
    }


def markdown(result: dict) -> str:
    """The result as two markdown tables (per env step, per PPO iteration) under a one-line header."""
    lines = [
        f"**{result['task']}**, {result['num_envs']} envs, {result['card']} ({result['timer']}): "
        f"{result['env_step_wall_ms']} ms per env step (wall), {result['host_syncs_per_step']} host syncs per step, "
        f"{result['ppo_iteration_wall_s']} s per PPO iteration (wall), {result['host_syncs_per_iteration']} host syncs "
        f"per PPO iteration (runner included), {result['update_ops']} kernel-launching ops per PPO update (its "
        "optimizer steps left out)",
    ]
    for title, key in (("per env step", "env_step"), ("per PPO iteration", "ppo_iteration")):
        lines += ["", f"| section ({title}) | ms | self ms | calls |", "|---|---:|---:|---:|"]
        rows = sorted(result[key].items(), key=lambda kv: -kv[1]["ms"])
        lines += [f"| {k} | {v['ms']} | {v['self_ms']} | {v['calls']} |" for k, v in rows]
    return "\n".join(lines)


def build_parser():
    """The arguments of profile_step: the task, the envs, the device, the timed steps and iterations, the format."""
    p = new_parser(__doc__.splitlines()[0])
    p.add_argument("--task", default="go2_traverse", help="registered task name")
    add_import_arg(p)
    p.add_argument("--num_envs", type=int, default=4096, help="number of parallel envs")
    add_device_arg(p)
    p.add_argument("--steps", type=int, default=50, help="timed env steps (and steps of the host-sync count)")
    p.add_argument("--iterations", type=int, default=3, help="timed PPO iterations")
    p.add_argument("--format", choices=("json", "md"), default="json", help="JSON, or a markdown table")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one config setting, repeatable, as train.py's --set, e.g. train.algorithm.entropy_coef=0.005",
    )
    return p


@one_line_errors
def main(argv: list[str] | None = None) -> None:
    """Parse ``argv`` (default: ``sys.argv``), profile, and print JSON or (``--format md``) markdown."""
    a = build_parser().parse_args(argv)
    check_options(a)  # --num_envs, --steps, --iterations: whole numbers >= 1
    result = profile(a.task, a.num_envs, default_device(a.device), a.steps, a.iterations, a.set)
    print(json.dumps(result) if a.format == "json" else markdown(result))


if __name__ == "__main__":
    main()
