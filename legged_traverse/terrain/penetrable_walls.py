"""Penetrable walls: a curriculum stage in which the walls of chosen obstacle types do not push back yet.

The boxes of these types are there for everything but the physics, so a teacher can learn a pose (the body rolled
through a narrow crack) before the walls push back.

Settings: ``cfg.obstacles.penetrable`` (``types``, ``solid_from_step``, ``solid_full_step``,
``penetration_link_radius``; a config without the group, or with ``types = []``, is off). At each reset an env of a
listed type draws "solid" with a probability that ramps linearly from 0 at ``solid_from_step`` to 1 at
``solid_full_step`` (the env's ``common_step_counter``, policy steps). A penetrable env keeps its boxes in the course
(collision domain h_t, goal line, evaluation), but its slot geoms are parked out of reach, so MuJoCo makes no contact
and the labels c_t stay 0; the reward term ``wall_penetration`` charges the depth by which spheres around the link
bodies reach into its boxes instead. With ``obstacles.curriculum = False`` (evaluation) every wall is solid.
"""

from __future__ import annotations

import torch

from legged_traverse.terrain.course import PARKED_CENTER, PARKED_HALF
from legged_traverse.terrain.obstacles import OBSTACLE_TYPES
from legged_traverse.terrain.penetration import sphere_penetration
from legged_traverse.utils.host_syncs import env_mask, put_rows

DEFAULT_LINK_RADIUS = 0.02  # [m] see Go2TraverseCfg.obstacles.penetrable


def penetrable_settings(cfg_obstacles) -> tuple[list[str], int, int, float]:
    """The checked settings ``(types, solid_from_step, solid_full_step, penetration_link_radius)``.

    They are read from ``cfg_obstacles.penetrable``; a config without the group gives
    ``([], 0, 0, DEFAULT_LINK_RADIUS)``.

    Raises:
        KeyError: for a type name that is no registered obstacle type.
        ValueError: for ``types`` that is not a list of names, a negative step or radius, or from > full.
    """
    group = getattr(cfg_obstacles, "penetrable", None)
    types = getattr(group, "types", [])
    if isinstance(types, str) or not all(isinstance(t, str) for t in types):
        raise ValueError(f"obstacles.penetrable.types must be a list of obstacle type names, got {types!r}")
    unknown = sorted(set(types) - set(OBSTACLE_TYPES))
    if unknown:
        known = sorted(OBSTACLE_TYPES)
        raise KeyError(f"obstacles.penetrable.types names unknown obstacle type(s) {unknown}; known types: {known}")
    start, full = getattr(group, "solid_from_step", 0), getattr(group, "solid_full_step", 0)
    radius = getattr(group, "penetration_link_radius", DEFAULT_LINK_RADIUS)
    for name, value in (("solid_from_step", start), ("solid_full_step", full), ("penetration_link_radius", radius)):
        if not float(value) >= 0.0:
            raise ValueError(f"obstacles.penetrable.{name} must be >= 0, got {value}")
    if int(start) > int(full):
        raise ValueError(f"obstacles.penetrable.solid_from_step ({start}) must not exceed solid_full_step ({full})")
    return list(types), int(start), int(full), float(radius)


def solid_probability(step: int, solid_from_step: int, solid_full_step: int) -> float:
    """Probability that a reset env of a listed type gets solid walls at policy step ``step``.

    It is 0 up to ``solid_from_step``, linear to 1 at ``solid_full_step``, 1 after (a step from 0 to 1 there if both are
    equal).
    """
    if step >= solid_full_step:
        return 1.0
    if step <= solid_from_step:
        return 0.0
    return (step - solid_from_step) / (solid_full_step - solid_from_step)


class PenetrableWalls:
    """Which envs' walls are penetrable now (``penetrable``, (n,) bool), their parking and their penetration depth.

    Args:
        cfg_obstacles: The task's ``obstacles`` config group (checked with :func:`penetrable_settings`).
        type_idx: Each env's obstacle type, an index into ``names``. Shape: (n,).
        names: The course's obstacle type names.
        link_body_ids: Model body ids of the links whose spheres are tested. Shape: (links,).
    """

    def __init__(self, cfg_obstacles, type_idx: torch.Tensor, names: list[str], link_body_ids: torch.Tensor) -> None:
        types, self.solid_from_step, self.solid_full_step, self.radius = penetrable_settings(cfg_obstacles)
        dev = type_idx.device
        self.link_body_ids = link_body_ids
        self.listed_names = [name for name in names if name in types]
        listed = torch.tensor([name in types for name in names], dtype=torch.bool, device=dev)
        self.listed_env = listed[type_idx]  # (n,) envs of a listed type (types are fixed per env)
        # off: nothing drawn, nothing parked, so the env is bit-identical to one without the stage
        self.active = bool(self.listed_names) and bool(cfg_obstacles.curriculum)
        self.penetrable = torch.zeros_like(self.listed_env)
        self._solid_p = torch.zeros((), device=dev)  # the ramp's probability at the current step (set_step)
        self._no_depth = torch.zeros(self.listed_env.shape[0], device=dev)  # what depth() gives while off
        self._type_masks = {name: (type_idx == names.index(name)).float() for name in self.listed_names}
        self._parked_center = torch.tensor(PARKED_CENTER, device=dev)
        self._parked_half = torch.tensor(PARKED_HALF, device=dev)
        self.set_step(0)

    def set_step(self, step: int) -> None:
        """Set the solid-wall probability of later redraws to that of policy step ``step`` (on the device)."""
        if self.active:
            self._solid_p.fill_(solid_probability(int(step), self.solid_from_step, self.solid_full_step))

    def redraw(self, envs: torch.Tensor, step: int | None = None) -> None:
        """New solid/penetrable draws for ``envs`` (a boolean mask over all envs, or env ids).

        At policy step ``step`` (``None``: the step last given to :meth:`set_step`). Drawn for every env and kept for
        ``envs`` (no host sync; the probability is read on the device, so a replayed CUDA graph follows the ramp).
        """
        if not self.active:
            return
        if step is not None:
            self.set_step(step)
        mask = env_mask(envs, self.listed_env.shape[0])
        solid = torch.rand(mask.shape[0], device=mask.device) < self._solid_p
        put_rows(mask, self.listed_env & ~solid, self.penetrable)

    def physical_boxes(self, centers: torch.Tensor, halves: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The boxes the physics gets.

        These are the course's ``centers`` / ``halves`` (n, slots, 3), with every slot of a penetrable env parked
        (``PARKED_CENTER`` / ``PARKED_HALF``).
        """
        if not self.active:
            return centers, halves
        park = self.penetrable.view(-1, 1, 1)
        return torch.where(park, self._parked_center, centers), torch.where(park, self._parked_half, halves)

    def depth(self, body_pos: torch.Tensor, centers: torch.Tensor, halves: torch.Tensor) -> torch.Tensor:
        """Summed depth [m] by which the link spheres reach into the course boxes, in penetrable envs; 0 in the others.

        Args:
            body_pos: World positions of every body (the sim's ``xpos``). Shape: (n, nbody, 3).
            centers: Course box centres. Shape: (n, slots, 3).
            halves: Course box half sizes. Shape: (n, slots, 3).

        Returns:
            Shape: (n,).
        """
        if not self.active:
            return self._no_depth
        links = body_pos[:, self.link_body_ids]
        return sphere_penetration(links, self.radius, centers, halves) * self.penetrable.float()

    def solid_fraction_per_type(self) -> dict[str, torch.Tensor]:
        """Share of each listed type's envs whose walls are solid now (for logging; no host sync)."""
        solid = (~self.penetrable).float()
        return {name: (m * solid).sum() / m.sum().clamp(min=1.0) for name, m in self._type_masks.items()}
