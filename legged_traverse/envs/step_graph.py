"""The post-physics part of an env step replayed as one CUDA graph.

On a GPU at thousands of envs the torch code around the physics is bound by kernel launches (each of its few hundred
ops costs ~10 µs to launch whatever its size); replayed as one CUDA graph it costs one launch. The physics is already
a Warp graph of its own (:class:`~legged_traverse.sim.warp_sim.WarpSim`), and the actions are written eagerly before
it, so the graph holds everything from the health guard through the resets to the next observations
(:meth:`~legged_traverse.envs.legged_robot.LeggedRobot._post_physics_step`).

That part makes no host sync, keeps its state in place and writes host-decided settings only outside it
(``_write_host_settings``), which the CPU tests check (``tests/test_step_graph.py``). What is written outside the
graph must be written in place too: a caller that rebinds an env buffer, or calls the env's methods that recompute
its derived state (``place_robot``, an eager ``reset_idx``), calls :meth:`StepGraph.invalidate` so that the next step
captures again.
"""

from __future__ import annotations

from collections.abc import Callable

import torch


class StepGraph:
    """Runs ``step_fn`` eagerly ``warmup`` times (on a side stream), then captures it once and replays it.

    Args:
        step_fn: The function to replay (the env's ``_post_physics_step``): no arguments, results left in the
            env's buffers.
        warmup: Eager calls before the capture (lazily built buffers, kernel and library initialisation).
    """

    def __init__(self, step_fn: Callable[[], None], warmup: int = 3) -> None:
        if warmup < 1:
            raise ValueError(f"a step graph needs at least one warm-up call, got {warmup}")
        self.step_fn = step_fn
        self.warmup = warmup
        self._calls = 0
        self.graph: torch.cuda.CUDAGraph | None = None

    def __call__(self) -> None:
        """One step: eager during the warm-up, then the capture (and its first replay), then replays."""
        if self.graph is not None:
            self.graph.replay()
            return
        side, main = torch.cuda.Stream(), torch.cuda.current_stream()
        side.wait_stream(main)
        if self._calls < self.warmup:
            with torch.cuda.stream(side):
                self.step_fn()
            main.wait_stream(side)
            self._calls += 1
            return
        graph = torch.cuda.CUDAGraph()
        with torch.cuda.graph(graph):  # records the kernels without running them
            self.step_fn()
        self.graph = graph
        graph.replay()

    def invalidate(self) -> None:
        """Forget the graph: the next call warms up and captures again (after buffers were rebound outside it)."""
        self.graph, self._calls = None, 0
