"""Observation terms and groups.

An observation term is a pure function of the env state; its config is the group ``observations.terms.<name>``,
which holds everything about it: its ``scale`` (one number, or one per column; default 1), its ``noise`` (the
half-width of uniform sensor noise before the scale, in noisy groups only; default 0), its ``clip`` (default
``observations.clip``) and the function's keyword parameters. ``None`` turns a term off: it leaves every group.
An observation group (``policy``, ``privileged``, …) is a list of term names in ``observations.groups``, so a group's
layout, scaling and noise all follow from its list of names — there are no hard-coded index ranges. Tasks register
their own terms with ``@observation`` (e.g. the traverse task's collision labels in
``legged_traverse/tasks/traverse/observations.py``).
"""

from __future__ import annotations

import torch

from legged_traverse.envs.terms import BoundTerm, TermRegistry
from legged_traverse.utils.config import class_to_dict

OBS_TERMS: TermRegistry = TermRegistry("observation", settings=("scale", "noise", "clip"))
observation = OBS_TERMS.register  # ``@observation``: register the function as the observation term of its name


# proprioception
@observation
def base_ang_vel(s) -> torch.Tensor:
    """Base angular velocity in the base frame [rad/s]."""
    return s.base_ang_vel


@observation
def projected_gravity(s) -> torch.Tensor:
    """Unit gravity in the base frame."""
    return s.projected_gravity


@observation
def commands(s) -> torch.Tensor:
    """The command: v_x, v_y [m/s] and yaw rate [rad/s]."""
    return s.commands[:, :3]


@observation
def dof_pos(s) -> torch.Tensor:
    """Joint angles less the default pose [rad]."""
    return s.dof_pos - s.default_dof_pos


@observation
def dof_vel(s) -> torch.Tensor:
    """Joint velocities [rad/s]."""
    return s.dof_vel


@observation
def actions(s) -> torch.Tensor:
    """The last actions, clipped (before the action scale)."""
    return s.actions


# privileged physics: the domain randomisation draws (``dr``, by event)
@observation
def friction(s) -> torch.Tensor:
    """The friction factor of every geom."""
    return s.dr["friction"].unsqueeze(1)


@observation
def added_mass(s) -> torch.Tensor:
    """The mass added to the base [kg]."""
    return s.dr["added_mass"].unsqueeze(1)


@observation
def com_displacement(s) -> torch.Tensor:
    """The base's centre-of-mass shift [m]."""
    return s.dr["com_displacement"]


@observation
def motor_strength(s) -> torch.Tensor:
    """Each motor's factor on its PD gains."""
    return s.dr["motor_strength"]


# labels (no actor reads them)
@observation
def base_lin_vel(s) -> torch.Tensor:
    """Base linear velocity in the base frame [m/s], unscaled: the velocity estimator's target."""
    return s.base_lin_vel


def make_groups(cfg) -> dict[str, ObservationGroup]:
    """The observation groups of the env config ``cfg`` (its ``observations`` group), in their order.

    A term set to ``None`` leaves every group; a group all of whose terms are off is left out.

    Raises:
        KeyError: an unknown term, a group naming a term that ``observations.terms`` does not configure, a noisy
            group that does not exist, a history without a ``policy`` group, or a term's parameters missing or unknown.
        ValueError: a negative ``history_length``.
    """
    o = cfg.observations
    spec = class_to_dict(o.terms)
    bound = OBS_TERMS.resolve(spec, "observations.terms")
    groups = {name: terms for name, terms in class_to_dict(o.groups).items() if terms is not None}
    noisy = set(o.noisy_groups)
    if sorted(noisy - set(groups)):
        raise KeyError(f"observations.noisy_groups names unknown groups {sorted(noisy - set(groups))}")
    made = {}
    for name, terms in groups.items():
        missing = [t for t in terms if t not in spec]
        if missing:
            raise KeyError(f"observations.groups.{name} lists {missing}, which observations.terms does not configure")
        on = {t: bound[t] for t in terms if t in bound}
        if on:
            made[name] = ObservationGroup(name, on, o, noisy=name in noisy)
    if int(o.history_length) < 0:
        raise ValueError(f"observations.history_length must be non-negative, got {o.history_length}")
    if int(o.history_length) and "policy" not in made:
        raise KeyError("observations.history_length needs a 'policy' group to stack")
    return made


class ObservationGroup:
    """Concatenation of named terms with scale, noise and clipping.

    Args:
        name: The group's name.
        terms: The group's terms in order, bound (:meth:`TermRegistry.resolve`), with their settings.
        settings: The ``observations`` config group (``add_noise``, ``noise_level``, ``clip``).
        noisy: Whether this group gets sensor noise (the policy group; never labels).
    """

    def __init__(self, name: str, terms: dict[str, BoundTerm], settings, noisy: bool) -> None:
        self.name = name
        self.terms = list(terms)
        self.noisy = noisy and bool(settings.add_noise)
        level = float(settings.noise_level)
        self._fn = {t: b.fn for t, b in terms.items()}
        self._scale = {t: b.settings.get("scale", 1.0) for t, b in terms.items()}
        self._noise = {t: float(b.settings.get("noise", 0.0)) * level if self.noisy else 0.0 for t, b in terms.items()}
        self._clip = {t: float(b.settings.get("clip", settings.clip)) for t, b in terms.items()}
        self._columns: tuple | None = None  # (scale, noise, (low, high) clip) per column, on the first compute

    def compute(self, s) -> torch.Tensor:
        """Shape: (num_envs, dim).

        The terms are concatenated, then scaled, given noise and clipped as a whole (a few ops per group, not per
        term); the noise of each noisy term is drawn in term order, as one draw per term would be.
        """
        parts = [self._fn[t](s) for t in self.terms]
        x = torch.cat(parts, dim=1) if len(parts) > 1 else parts[0]
        if self._columns is None:
            self._columns = self._column_factors([p.shape[1] for p in parts], x.device)
        scale, noise, (low, high) = self._columns
        if scale is not None:
            x = x * scale
        if noise is not None:
            x = x + self._unit_noise(parts) * noise
        return torch.clip(x, low, high)

    def _column_factors(self, dims: list[int], device) -> tuple:
        """Per-column scale, noise amplitude (noise x scale) and clip bounds.

        ``None`` where every scale is 1 or every noise 0; one number for the clip where every term has the same.

        Raises:
            ValueError: a term's scale with another number of values than the term has columns.
        """
        scale, noise, clip = [], [], []
        for t, d in zip(self.terms, dims, strict=True):
            given = torch.as_tensor(self._scale[t], dtype=torch.float)
            if given.dim() > 1 or given.numel() not in (1, d):
                raise ValueError(f"observations.terms.{t}.scale has {given.numel()} values; the term has {d} columns")
            term_scale = given.expand(d)
            scale.append(term_scale)
            noise.append(self._noise[t] * term_scale)
            clip.append(torch.full((d,), self._clip[t]))
        scale, noise = torch.cat(scale).to(device), torch.cat(noise).to(device)
        self._zero = torch.zeros((), device=device)  # the noise-free columns' draw, expanded (a view, no kernel)
        clips = set(self._clip.values())
        high = clips.pop() if len(clips) == 1 else torch.cat(clip).to(device)
        return (
            None if bool((scale == 1.0).all()) else scale,
            noise if bool((noise > 0.0).any()) else None,
            (-high, high),
        )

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
        return {t: [float(v) for v in s] if isinstance(s, (list, tuple)) else float(s) for t, s in self._scale.items()}

    def term_clips(self) -> dict[str, float]:
        """Each term's clip: its values are clipped to +-this after its scale."""
        return dict(self._clip)

    def layout(self, s) -> list[tuple[str, int, int]]:
        """(term, start, end) column ranges of the group, for docs, export metadata and debugging."""
        out, start = [], 0
        for t in self.terms:
            d = self._fn[t](s).shape[1]
            out.append((t, start, start + d))
            start += d
        return out
