"""Reward normalisation (Table V: "Reward Normalization: yes") by the running spread of the discounted return.

Each reward is divided by a running standard deviation of the discounted return, so the value targets keep a scale
of about one whatever the reward terms' weights.

The return is accumulated per env, ``G_t = gamma G_{t-1} + r_t``, and restarts at an episode's end; its moments are
rsl-rl's :class:`~rsl_rl.modules.EmpiricalNormalization` (summed over ranks under torchrun). Moments and running
returns are in the state dict, so a checkpoint carries them (a resume with another env count restarts the returns
only). No step reads a value on the host.
"""

from __future__ import annotations

import torch
from rsl_rl.modules import EmpiricalNormalization
from torch import nn


class ReturnScaler(nn.Module):
    """``r / max(std(G), eps)``, with ``G`` the running discounted return of each env.

    Args:
        num_envs: Envs in a rollout batch.
        gamma: The discount of the returns (PPO's).
        eps: Lower bound of the divisor (a reward is never scaled up more than ``1 / eps``).
    """

    def __init__(self, num_envs: int, gamma: float, eps: float = 1e-2) -> None:
        super().__init__()
        if not 0.0 <= gamma <= 1.0:
            raise ValueError(f"gamma must be in [0, 1], got {gamma}")
        self.gamma, self.eps = float(gamma), float(eps)
        self.moments = EmpiricalNormalization(shape=[], eps=0.0)
        self.register_buffer("returns", torch.zeros(num_envs))

    @property
    def std(self) -> torch.Tensor:
        """The divisor: the running standard deviation of the returns, at least ``eps``."""
        return self.moments.std.clamp(min=self.eps)

    def forward(self, rewards: torch.Tensor, dones: torch.Tensor) -> torch.Tensor:
        """Scaled ``rewards`` of one step; the statistics learn from it in training mode."""
        returns = self.returns * self.gamma + rewards
        if self.training:
            self.moments.update(returns)
        self.returns = torch.where(dones.bool(), torch.zeros_like(returns), returns)
        return rewards / self.std

    def load_state_dict(self, state_dict, strict: bool = True, assign: bool = False):
        """Load as ``nn.Module`` does; running returns saved for another env count restart at zero instead."""
        state = dict(state_dict)
        if "returns" in state and state["returns"].shape != self.returns.shape:
            state["returns"] = torch.zeros_like(self.returns)  # another env count: the running returns restart
        return super().load_state_dict(state, strict=strict, assign=assign)
