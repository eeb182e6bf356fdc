"""How each env's first episode ends."""

from __future__ import annotations

import torch


class FirstEpisodes:
    """How each env's first episode ends, booked step by step.

    An episode either passed its obstacle's goal line, or fell (a termination contact, a tilt, or leaving the lane)
    before the time-out.
    """

    def __init__(self, env) -> None:
        self.env = env
        self.alive = torch.ones(env.num_envs, dtype=torch.bool, device=env.device)
        self.passed = torch.zeros_like(self.alive)
        self.fell = torch.zeros_like(self.alive)
        self.fell_by_contact = torch.zeros_like(self.alive)
        self.left_lane = torch.zeros_like(self.alive)

    def update(self, dones: torch.Tensor, extras: dict) -> torch.Tensor:
        """Book one step of every env.

        Args:
            dones: Which envs ended an episode this step.
            extras: The step's extras; ``extras["time_outs"]`` marks the dones that were time-outs.

        Returns:
            ``alive``: the envs whose state is still their first episode's (after a done it is the next episode's
            start).
        """
        env, ended = self.env, self.env.termination_results  # a term that is off ends nothing
        live = self.alive & ~dones
        self.passed |= live & (env.base_pos[:, 0] >= env.course.goal_x)
        falls = self.alive & dones & ~extras["time_outs"]
        self.fell |= falls
        if "base_contact" in ended:
            self.fell_by_contact |= falls & ended["base_contact"]
        if "lane" in ended:
            self.left_lane |= falls & ended["lane"]
        self.alive = live
        return live
