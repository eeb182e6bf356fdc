"""rsl-rl's Distillation with the imagination loss ||p̂_t − p_t||² added to the L2 action imitation.

In rsl-rl's Distillation the student acts and the teacher labels (DAgger), with truncated BPTT for a recurrent
student.
``Distillation.update`` computes ``loss_fn(student_actions, teacher_actions)`` right after the student's forward
pass on each step's batch; the loss function here adds ``latent_coef`` times the squared error between the
student's imagined collision-domain latent (``student.aux["domain_estimate"]``) and the teacher's encoding of the
true collision domain of the same observations. No rsl-rl code is copied.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from rsl_rl.algorithms import Distillation


class DistillationLatent(Distillation):
    """Distillation with the latent (imagination) loss. ``latent_coef = 0`` gives rsl-rl's Distillation."""

    def __init__(
        self, student, teacher, storage, latent_coef: float = 1.0, domain_group: str = "collision_domain", **kwargs
    ) -> None:
        super().__init__(student, teacher, storage, **kwargs)
        if latent_coef < 0:
            raise ValueError(f"latent_coef must be non-negative, got {latent_coef}")
        self.latent_coef = float(latent_coef)
        self.domain_group = domain_group
        self._imitation = self.loss_fn
        self._latent_sum, self._latent_count = 0.0, 0
        if self.latent_coef > 0:
            self.loss_fn = self._imitation_and_latent

    def _imitation_and_latent(self, actions: torch.Tensor, teacher_actions: torch.Tensor) -> torch.Tensor:
        loss = self._imitation(actions, teacher_actions)
        obs = self.student.aux["obs"]
        with torch.no_grad():
            target = self.teacher.domain_encoder(obs[self.domain_group])
        latent = F.mse_loss(self.student.aux["domain_estimate"], target)
        self._latent_sum += float(latent.detach())
        self._latent_count += 1
        return loss + self.latent_coef * latent

    def update(self) -> dict[str, float]:
        """Run rsl-rl's distillation update; with the latent loss on, also report its mean as ``latent``."""
        self._latent_sum, self._latent_count = 0.0, 0
        out = super().update()
        if self._latent_count:
            out["latent"] = self._latent_sum / self._latent_count
        return out
