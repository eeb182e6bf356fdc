"""The paper's estimator and encoder networks (Table I), as plain torch modules.

Every history input is (batch, steps, obs_dim), oldest step first.
"""

from __future__ import annotations

import torch
import torch.nn as nn
from rsl_rl.modules import MLP
from rsl_rl.utils import resolve_class


def mlp(input_dim: int, output_dim: int, hidden_dims: list[int], activation: str = "elu") -> MLP:
    """rsl-rl's MLP (linear layers with activations between them, a linear output)."""
    return MLP(input_dim, output_dim, list(hidden_dims), activation)


def resolve_inputs(
    model: str, obs, obs_groups: dict, obs_set: str, groups, num_links: int | None, history_steps_needed: int
) -> tuple[list[int], int, int, int]:
    """Check a model's observation groups and read their sizes (proprio first, its history second).

    Returns:
        (group sizes, proprio size, history steps, number of links).

    Raises:
        ValueError: missing groups, a history that is not whole proprio steps or is too short, unknown link count.
    """
    missing = [g for g in groups if g not in obs_groups[obs_set]]
    if missing:
        raise ValueError(f"{model}: obs set {obs_set!r} lacks the groups {missing} (has {obs_groups[obs_set]})")
    dims = [int(obs[g].shape[-1]) for g in groups]
    proprio = dims[0]
    if dims[1] % proprio:
        raise ValueError(f"{model}: history size {dims[1]} is not a multiple of the proprio size {proprio}")
    steps = dims[1] // proprio
    if history_steps_needed > steps:
        raise ValueError(f"{model}: estimators need {history_steps_needed} history steps, the history has {steps}")
    if num_links is None:
        if "collision_labels" not in obs:
            raise ValueError(f"{model} needs num_links or a 'collision_labels' observation group")
        num_links = int(obs["collision_labels"].shape[-1])
    return dims, proprio, steps, num_links


def policy_head(latent_dim: int, output_dim: int, hidden_dims, activation: str, distribution_cfg: dict | None):
    """The action MLP and its output distribution, set up as rsl-rl's MLPModel does. Returns (distribution, mlp)."""
    distribution = None
    mlp_output_dim = output_dim
    if distribution_cfg is not None:
        dist_class, dist_cfg = resolve_class(distribution_cfg)
        distribution = dist_class(output_dim, **dist_cfg)
        mlp_output_dim = distribution.input_dim
    head = mlp(latent_dim, mlp_output_dim, list(hidden_dims), activation)
    if distribution is not None:
        distribution.init_mlp_weights(head)
    return distribution, head


class HistoryCNN(nn.Module):
    """Linear embedding of each step, 1-D convolutions over time, flatten, linear output.

    Args:
        obs_dim: Size of one step's observation.
        steps: Number of history steps the network reads.
        output_dim: Size of the output.
        channels: Embedding / convolution channels.
        kernels: Kernel size of each convolution (one layer per entry); each shortens the sequence by ``k - 1``.

    Shape: (batch, steps, obs_dim) -> (batch, output_dim).
    """

    def __init__(
        self, obs_dim: int, steps: int, output_dim: int, channels: int = 32, kernels: tuple[int, ...] = (3, 3, 3)
    ) -> None:
        super().__init__()
        length = steps - sum(k - 1 for k in kernels)
        if length < 1:
            raise ValueError(f"{steps} history steps are too few for convolutions with kernels {kernels}")
        self.steps = steps
        self.embed = nn.Sequential(nn.Linear(obs_dim, channels), nn.ELU())
        layers: list[nn.Module] = []
        for k in kernels:
            layers += [nn.Conv1d(channels, channels, kernel_size=k), nn.ELU()]
        self.convs = nn.Sequential(*layers)
        self.head = nn.Linear(channels * length, output_dim)

    def forward(self, history: torch.Tensor) -> torch.Tensor:
        """Encode the last ``steps`` steps of ``history`` (it may hold more)."""
        x = self.embed(history[:, -self.steps :])  # (b, steps, c)
        x = self.convs(x.transpose(1, 2))  # (b, c, length)
        return self.head(x.flatten(1))


def collision_kernels(steps: int) -> tuple[int, ...]:
    """The three temporal kernel sizes of a collision estimator reading ``steps`` steps.

    Kernels of 3 (the paper's estimator, 10 steps) as far as the history allows, the rest pointwise: 10 or more steps
    give (3, 3, 3), 5 give (3, 3, 1), one step (the "w/o H.O" ablation) gives (1, 1, 1), an MLP on o_t.

    Raises:
        ValueError: For fewer than one step.
    """
    if steps < 1:
        raise ValueError(f"a collision estimator reads at least one step, got {steps}")
    wide = min(3, (steps - 1) // 2)
    return tuple(3 if i < wide else 1 for i in range(3))


class CollisionEstimator(nn.Module):
    """ĉ_t: per-link collision probability from the last ``steps`` proprioceptive steps (10 in the paper).

    Linear, three 1-D convolutions over time, linear, sigmoid. ``forward`` returns logits; train them with
    BCE-with-logits, read ``sigmoid`` at use.

    Shape: (batch, steps, obs_dim) -> (batch, num_links).
    """

    def __init__(self, obs_dim: int, num_links: int, steps: int = 10, channels: int = 32) -> None:
        super().__init__()
        self.net = HistoryCNN(obs_dim, steps, num_links, channels, kernels=collision_kernels(steps))

    def forward(self, history: torch.Tensor) -> torch.Tensor:
        """Per-link collision logits from the last ``steps`` steps of ``history``."""
        return self.net(history)
