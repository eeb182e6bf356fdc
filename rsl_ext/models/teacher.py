"""The paper's teacher actor (Table I): estimators and privileged encoders inside one rsl-rl model.

Inputs (observation groups, in the order of the model's obs set): proprioception o_t (``policy``), its history
(``history``, K steps, oldest first), the privileged physics g_t (``privileged``) and the collision domain h_t
(``collision_domain``). The policy MLP [512, 256, 128] reads (o_t, p_t, ĉ_t, e_t, v̂_t):

- p_t = collision-domain encoder MLP [256, 128, 64] (h_t),
- ĉ_t = sigmoid(collision estimator (o_{t-9..t})), per link,
- e_t = privileged encoder MLP [64, 32] (g_t); ê_t = privileged estimator (o_{t-4..t}) is trained towards it (ROA),
- v̂_t = velocity estimator MLP [128, 64] (o_t).

Estimates enter the policy detached: they are trained by their own supervised losses (``PPOAux``), so the policy
learns to use the estimate it will have at deployment. Everything lives in this one module, so checkpoints, the
observation normaliser and TorchScript/ONNX export cover the estimators.
"""

from __future__ import annotations

import copy

import torch
import torch.nn as nn
from rsl_rl.models import MLPModel
from rsl_rl.modules import EmpiricalNormalization
from tensordict import TensorDict

from rsl_ext.models.estimators import CollisionEstimator, HistoryCNN, mlp, policy_head, resolve_inputs


class TeacherModel(MLPModel):
    """Teacher actor: privileged encoders, proprioceptive estimators and the policy MLP.

    Extra keyword settings (all in the train config's ``actor`` group):

    Args:
        groups: Names of the (proprio, history, privileged, domain) observation groups.
        num_links: Links the collision estimator predicts (default: size of the ``collision_labels`` group).
        domain_encoder_dims, domain_latent_dim: hidden layers (Table I) and output size of the collision-domain encoder.
        privileged_encoder_dims, privileged_latent_dim: hidden layers (Table I), output size of the privileged encoder.
        velocity_dims: hidden layers of the velocity estimator (output: 3).
        collision_steps, privileged_steps: history steps read by the two 1-D CNN estimators.
        collision_estimate: False leaves the collision estimator out (the paper's "w/o Col" ablation): no ĉ_t in
            the policy's input, no ``collision_logits`` in ``aux`` (so no BCE loss).
    """

    def __init__(
        self,
        obs: TensorDict,
        obs_groups: dict[str, list[str]],
        obs_set: str,
        output_dim: int,
        hidden_dims: tuple[int, ...] | list[int] = (512, 256, 128),
        activation: str = "elu",
        obs_normalization: bool = True,
        distribution_cfg: dict | None = None,
        groups: tuple[str, str, str, str] = ("policy", "history", "privileged", "collision_domain"),
        num_links: int | None = None,
        domain_encoder_dims: tuple[int, ...] | list[int] = (256, 128, 64),
        domain_latent_dim: int = 32,
        privileged_encoder_dims: tuple[int, ...] | list[int] = (64, 32),
        privileged_latent_dim: int = 8,
        velocity_dims: tuple[int, ...] | list[int] = (128, 64),
        collision_steps: int = 10,
        privileged_steps: int = 5,
        collision_estimate: bool = True,
    ) -> None:
        nn.Module.__init__(self)
        self.obs_groups = list(groups)
        self.group_dims, self.proprio_dim, self.history_steps, self.num_links = resolve_inputs(
            "TeacherModel", obs, obs_groups, obs_set, groups, num_links, max(collision_steps, privileged_steps)
        )
        self.obs_dim = sum(self.group_dims)
        num_links = self.num_links

        self.obs_normalization = obs_normalization
        self.obs_normalizer = EmpiricalNormalization(self.proprio_dim) if obs_normalization else nn.Identity()
        self.domain_encoder = mlp(self.group_dims[3], domain_latent_dim, list(domain_encoder_dims), activation)
        self.privileged_encoder = mlp(
            self.group_dims[2], privileged_latent_dim, list(privileged_encoder_dims), activation
        )
        self.privileged_estimator = HistoryCNN(
            self.proprio_dim, privileged_steps, privileged_latent_dim, kernels=(2, 2)
        )
        self.collision_estimator = (
            CollisionEstimator(self.proprio_dim, num_links, steps=collision_steps) if collision_estimate else None
        )
        self.velocity_estimator = mlp(self.proprio_dim, 3, list(velocity_dims), activation)
        c_hat_dim = num_links if collision_estimate else 0
        self.latent_dim = self.proprio_dim + domain_latent_dim + c_hat_dim + privileged_latent_dim + 3

        self.distribution, self.mlp = policy_head(
            self.latent_dim, output_dim, hidden_dims, activation, distribution_cfg
        )
        self.aux: dict[str, torch.Tensor] = {}

    # ------------------------------------------------------------------ inference
    def _latent_parts(self, proprio, history, privileged, domain) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        o = self.obs_normalizer(proprio)
        hist = self.obs_normalizer(history.reshape(history.shape[0], self.history_steps, self.proprio_dim))
        p = self.domain_encoder(domain)
        e = self.privileged_encoder(privileged)
        v_hat = self.velocity_estimator(o)
        e_hat = self.privileged_estimator(hist)
        aux = {"velocity": v_hat, "priv_latent": e, "priv_estimate": e_hat, "domain_latent": p}
        if self.collision_estimator is None:
            return torch.cat([o, p, e, v_hat.detach()], dim=-1), aux
        logits = self.collision_estimator(hist)
        latent = torch.cat([o, p, torch.sigmoid(logits).detach(), e, v_hat.detach()], dim=-1)
        return latent, {"collision_logits": logits, **aux}

    def get_latent(self, obs: TensorDict, masks=None, hidden_state=None) -> torch.Tensor:
        """The policy MLP's input (o_t, p_t, ĉ_t, e_t, v̂_t); keeps the estimators' outputs in ``aux`` (their losses)."""
        latent, self.aux = self._latent_parts(*(obs[g] for g in self.obs_groups))
        return latent

    def update_normalization(self, obs: TensorDict) -> None:
        """Update the proprioceptive observation normaliser from ``obs`` (when normalisation is on)."""
        if self.obs_normalization:
            self.obs_normalizer.update(obs[self.obs_groups[0]])  # type: ignore[operator]

    def _get_latent_dim(self) -> int:
        return self.latent_dim

    # ------------------------------------------------------------------ export
    def as_jit(self) -> nn.Module:
        """A deterministic copy on one flat input (the groups concatenated in order), for TorchScript."""
        return _TeacherExport(self)

    def as_onnx(self, verbose: bool = False) -> nn.Module:
        """The same export as :meth:`as_jit`, for ONNX (``verbose`` is unused)."""
        return _TeacherExport(self)


class _TeacherExport(nn.Module):
    """Deterministic teacher on one flat input: the model's groups concatenated in order."""

    is_recurrent: bool = False

    def __init__(self, model: TeacherModel) -> None:
        super().__init__()
        for part in (
            "obs_normalizer",
            "domain_encoder",
            "privileged_encoder",
            "collision_estimator",
            "velocity_estimator",
            "mlp",
        ):
            setattr(self, part, copy.deepcopy(getattr(model, part)))  # collision_estimator may be None
        self.history_steps, self.proprio_dim = model.history_steps, model.proprio_dim
        self.dims = list(model.group_dims)
        self.input_size = model.obs_dim
        self.deterministic_output = (
            model.distribution.as_deterministic_output_module() if model.distribution is not None else nn.Identity()
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        a, b, c = self.dims[0], self.dims[0] + self.dims[1], self.dims[0] + self.dims[1] + self.dims[2]
        o = self.obs_normalizer(x[:, :a])
        hist = self.obs_normalizer(x[:, a:b].reshape(x.shape[0], self.history_steps, self.proprio_dim))
        parts = [o, self.domain_encoder(x[:, c:])]
        if self.collision_estimator is not None:
            parts.append(torch.sigmoid(self.collision_estimator(hist)))
        parts += [self.privileged_encoder(x[:, b:c]), self.velocity_estimator(o)]
        latent = torch.cat(parts, dim=-1)
        return self.deterministic_output(self.mlp(latent))

    @torch.jit.export
    def reset(self) -> None:
        pass

    def get_dummy_inputs(self) -> tuple[torch.Tensor]:
        return (torch.zeros(1, self.input_size),)

    @property
    def input_names(self) -> list[str]:
        return ["obs"]

    @property
    def output_names(self) -> list[str]:
        return ["actions"]
