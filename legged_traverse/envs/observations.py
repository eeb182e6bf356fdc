"""Observation terms and groups.

An observation group (``policy``, ``privileged``, …) is a list of named terms in the config. Each term is a pure
function of the env state with its own scale (from ``normalization.obs_scales``) and noise (from
``noise.noise_scales``), so a group's layout, scaling and noise all follow from its list of names — there are no
hard-coded index ranges. A term that takes parameters, ``fn(s, **params)``, gets them from
``observations.params.<term>`` (bound once, as a reward's are). Tasks register their own terms with
:func:`observation` (e.g. the traverse task's collision labels in
``legged_traverse/tasks/traverse/observations.py``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import torch

from legged_traverse.envs.terms import TermRegistry, bind_params
from legged_traverse.utils.config import class_to_dict


@dataclass(frozen=True)
class ObsTerm:
    """One observation term.

    Attributes:
        fn: ``fn(s, **params) -> Tensor`` of shape (num_envs, dim), unscaled.
        scale_key: Name in ``normalization.obs_scales``, or one name per column (``None``: scale 1).
        noise_key: Name in ``noise.noise_scales`` (``None``: noise-free).
    """

    fn: Callable[..., torch.Tensor]
    scale_key: str | tuple[str, ...] | None = None
    noise_key: str | None = None


OBS_TERMS: TermRegistry[ObsTerm] = TermRegistry("observation")


def observation(name: str, fn: Callable[..., torch.Tensor], scale_key=None, noise_key=None) -> ObsTerm:
    """Register the observation term ``name`` (see :class:`ObsTerm`); a task module calls this for its own terms.

    Raises:
        DuplicateTermError: if ``name`` is taken.
    """
    return OBS_TERMS.add(name, ObsTerm(fn, scale_key, noise_key))


# proprioception
observation("base_ang_vel", lambda s: s.base_ang_vel, "ang_vel", "ang_vel")
observation("projected_gravity", lambda s: s.projected_gravity, None, "gravity")
observation("commands", lambda s: s.commands[:, :3], ("lin_vel", "lin_vel", "ang_vel"))  # vx, vy, yaw rate
observation("dof_pos", lambda s: s.dof_pos - s.default_dof_pos, "dof_pos", "dof_pos")
observation("dof_vel", lambda s: s.dof_vel, "dof_vel", "dof_vel")
observation("actions", lambda s: s.actions)
# privileged physics (domain randomisation draws)
observation("friction", lambda s: s.dr_friction.unsqueeze(1))
observation("added_mass", lambda s: s.dr_added_mass.unsqueeze(1))
observation("com_displacement", lambda s: s.dr_com_displacement)
observation("motor_strength", lambda s: s.dr_motor_strength)
# labels (no actor reads them)
observation("base_lin_vel", lambda s: s.base_lin_vel)  # [m/s], unscaled: the velocity estimator's target


class ObservationGroup:
    """Concatenation of named terms with scale, noise and clipping.

    Args:
        terms: Term names (keys of :data:`OBS_TERMS`).
        cfg: The env config (reads ``normalization``, ``noise`` and ``observations.params``).
        noisy: Whether this group gets sensor noise (the policy group; never labels).

    Raises:
        KeyError: an unknown term, or a term's parameters missing or unknown.
    """

    def __init__(self, name: str, terms: list[str], cfg, noisy: bool) -> None:
        OBS_TERMS.lookup(terms, f"observation group {name!r}")
        self.name = name
        self.terms = list(terms)
        self.noisy = noisy and bool(cfg.noise.add_noise)
        self.clip = float(cfg.normalization.clip_observations)
        scales = cfg.normalization.obs_scales
        noise = cfg.noise.noise_scales
        params = class_to_dict(getattr(cfg.observations, "params", {})) or {}
        self._fn = {t: bind_params(OBS_TERMS[t].fn, params.get(t), f"observations.params.{t}") for t in terms}
        self._scale = {t: term_scale(scales, OBS_TERMS[t].scale_key) for t in terms}
        self._noise = {
            t: float(getattr(noise, OBS_TERMS[t].noise_key, 0.0)) * float(cfg.noise.noise_level)
            if OBS_TERMS[t].noise_key and self.noisy
            else 0.0
            for t in terms
        }
        self._columns: tuple[torch.Tensor | None, torch.Tensor | None] | None = None  # on the first compute

    def compute(self, s) -> torch.Tensor:
        """Shape: (num_envs, dim).

        The terms are concatenated, then scaled and given noise as a whole (a few ops per group, not per term); the
        noise of each noisy term is drawn in term order, as one draw per term would be.
        """
        parts = [self._fn[t](s) for t in self.terms]
        x = torch.cat(parts, dim=1) if len(parts) > 1 else parts[0]
        if self._columns is None:
            self._columns = self._column_factors([p.shape[1] for p in parts], x.device)
        scale, noise = self._columns
        if scale is not None:
            x = x * scale
        if noise is not None:
            x = x + self._unit_noise(parts) * noise
        return torch.clip(x, -self.clip, self.clip)

    def _column_factors(self, dims: list[int], device) -> tuple[torch.Tensor | None, torch.Tensor | None]:
        """Per-column scale and noise amplitude (noise x scale) of the group; ``None`` where all are 1 or 0."""
        scale, noise = [], []
        for t, d in zip(self.terms, dims, strict=True):
            term_scale = torch.as_tensor(self._scale[t], dtype=torch.float).expand(d)
            scale.append(term_scale)
            noise.append(self._noise[t] * term_scale)
        scale, noise = torch.cat(scale).to(device), torch.cat(noise).to(device)
        self._zero = torch.zeros((), device=device)  # the noise-free columns' draw, expanded (a view, no kernel)
        return (None if bool((scale == 1.0).all()) else scale), (noise if bool((noise > 0.0).any()) else None)

    def _unit_noise(self, parts: list[torch.Tensor]) -> torch.Tensor:
        """U(-1, 1) for the columns of noisy terms, 0 for the others: one draw, split term by term (n, dim)."""
        n = parts[0].shape[0]
        sizes = [p.shape[1] for t, p in zip(self.terms, parts, strict=True) if self._noise[t] > 0.0]
        flat = torch.empty(n * sum(sizes), device=parts[0].device).uniform_(-1.0, 1.0)
        noisy = iter(flat.split([n * d for d in sizes]))
        columns = [
            next(noisy).view(n, p.shape[1]) if self._noise[t] > 0.0 else self._zero.expand(n, p.shape[1])
            for t, p in zip(self.terms, parts, strict=True)
        ]
        return torch.cat(columns, dim=1) if len(columns) > 1 else columns[0]

    def term_scales(self) -> dict[str, float | list[float]]:
        """Each term's scale: one number, or one per column (``commands``: vx, vy, yaw rate)."""
        return {t: v.tolist() if isinstance(v, torch.Tensor) else v for t, v in self._scale.items()}

    def layout(self, s) -> list[tuple[str, int, int]]:
        """(term, start, end) column ranges of the group, for docs, export metadata and debugging."""
        out, start = [], 0
        for t in self.terms:
            d = self._fn[t](s).shape[1]
            out.append((t, start, start + d))
            start += d
        return out


def term_scale(scales, key: str | tuple[str, ...] | None) -> float | torch.Tensor:
    """A term's scale: 1, one ``obs_scales`` value, or a row of them (one per column)."""
    if key is None:
        return 1.0
    if isinstance(key, str):
        return float(getattr(scales, key, 1.0))
    return torch.tensor([float(getattr(scales, k, 1.0)) for k in key])
