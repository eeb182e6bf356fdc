"""Per-env obstacle course state: obstacle type, curriculum level, side, and the resulting slot geometry.

Every env is its own MuJoCo-Warp world, so each gets one obstacle of its own type and difficulty in a fixed number
of box slots; the geometry is recomputed for reset envs only and written into the batched slot fields.
"""

from __future__ import annotations

import torch

from legged_traverse.terrain.obstacles import OBSTACLE_TYPES, Obstacle, level_values
from legged_traverse.utils.host_syncs import env_mask, per_env, put_rows

PARKED_CENTER = (0.0, 0.0, -10.0)  # unused slots: below the floor, out of every robot's reach
PARKED_HALF = (0.01, 0.01, 0.01)


def make_obstacles(cfg_obstacles) -> tuple[list[Obstacle], torch.Tensor]:
    """Obstacle instances with non-zero proportion, and their normalised proportions.

    Raises:
        KeyError: for an unknown obstacle name.
        ValueError: for negative proportions or proportions that do not sum to a positive value.
    """
    props = dict(cfg_obstacles.proportions)
    unknown = sorted(set(props) - set(OBSTACLE_TYPES))
    if unknown:
        raise KeyError(f"unknown obstacle type(s) {unknown}; known types: {sorted(OBSTACLE_TYPES)}")
    negative = {k: v for k, v in props.items() if float(v) < 0.0}
    if negative:
        raise ValueError(f"obstacles.proportions must be non-negative, got {negative}")
    total = sum(float(v) for v in props.values())
    if total <= 0.0:
        raise ValueError(f"obstacles.proportions must sum to a positive value, got {props}")
    overrides = dict(getattr(cfg_obstacles, "overrides", {}) or {})
    unknown_over = sorted(set(overrides) - set(props))
    if unknown_over:
        raise KeyError(f"obstacles.overrides names obstacle types not in proportions: {unknown_over}")
    names = [k for k, v in props.items() if float(v) > 0.0]
    obstacles = [OBSTACLE_TYPES[n](overrides.get(n)) for n in names]
    weights = torch.tensor([float(props[n]) for n in names]) / total
    return obstacles, weights


class ObstacleCourse:
    """Obstacle type, level and geometry of every env.

    Args:
        cfg_obstacles: The task's ``obstacles`` config group.
        num_envs: Number of envs.
        device: Torch device.
    """

    def __init__(self, cfg_obstacles, num_envs: int, device) -> None:
        c = cfg_obstacles
        self.cfg = c
        self.device = device
        self.num_envs = num_envs
        self.obstacles, weights = make_obstacles(c)
        self.names = [o.name for o in self.obstacles]
        self.num_levels = int(c.num_levels)
        if not 0 <= int(c.max_init_level) < self.num_levels:
            raise ValueError(f"obstacles.max_init_level must be in [0, {self.num_levels - 1}], got {c.max_init_level}")
        self.num_slots = max(o.num_boxes for o in self.obstacles)
        ranges = [o.test_range if c.use_test_ranges else o.train_range for o in self.obstacles]
        self.values = torch.stack([level_values(r, self.num_levels, device) for r in ranges])  # (types, levels)

        # Deterministic split of envs by proportion (like legged_gym's terrain columns): env i -> a type.
        edges = torch.cumsum(weights, 0).to(device)
        frac = (torch.arange(num_envs, device=device, dtype=torch.float) + 0.5) / num_envs
        self.type_idx = torch.searchsorted(edges, frac).clamp(max=len(self.obstacles) - 1)
        goals = torch.tensor([o.goal_x(float(c.start_x)) for o in self.obstacles], device=device)
        self.goal_x = goals[self.type_idx]  # x past which each env's obstacle counts as traversed (types are fixed)
        self.level = torch.randint(0, int(c.max_init_level) + 1, (num_envs,), device=device)
        self.side = torch.ones(num_envs, device=device)
        self._parked_center = torch.tensor(PARKED_CENTER, device=device)
        self._one, self._minus_one = torch.ones((), device=device), -torch.ones((), device=device)
        self._one_level, self._minus_one_level = self._one.long(), self._minus_one.long()
        self._parked_half = torch.tensor(PARKED_HALF, device=device)
        self.type_onehot = torch.nn.functional.one_hot(self.type_idx, len(self.obstacles)).T.float()  # (types, envs)
        self._type_count = self.type_onehot.sum(dim=1).clamp(min=1.0)  # envs per type (fixed)
        self._box_table = self._make_box_table()  # (types * levels * 2 sides, 2, slots, 3): centres, half sizes
        self._row_of_type = self.type_idx * (2 * self.num_levels)  # the first table row of each env's type
        # each env's boxes, (n, 2, slots, 3): ``centers`` and ``halves`` are views of it, so a rebuild is one write
        self.boxes = torch.empty(num_envs, 2, self.num_slots, 3, device=device)
        self.centers, self.halves = self.boxes.unbind(1)  # each (n, slots, 3)
        self.rebuild(torch.arange(num_envs, device=device))

    def _make_box_table(self) -> torch.Tensor:
        """The boxes of every type at every level on either side, unused slots parked.

        An obstacle's geometry is a function of its value and side alone (``Obstacle.boxes``), and both are discrete
        (a level, +1 or -1), so the whole course is one table, computed once; a reset looks its rows up.

        Returns:
            The centres (``[:, 0]``) and half sizes (``[:, 1]``) of the boxes. Shape: (types * levels * 2, 2, slots, 3),
            row ``(type * levels + level) * 2 + (side > 0)``.

        Raises:
            ValueError: An obstacle's ``boxes()`` returned arrays of the wrong shape.
        """
        rows = 2 * self.num_levels
        side = torch.tensor([-1.0, 1.0], device=self.device).repeat(self.num_levels)  # level-major, side-minor
        centers = self._parked_center.expand(len(self.obstacles), rows, self.num_slots, 3).clone()
        halves = self._parked_half.expand(len(self.obstacles), rows, self.num_slots, 3).clone()
        for k, obstacle in enumerate(self.obstacles):
            c, h = obstacle.boxes(self.values[k].repeat_interleave(2), side, float(self.cfg.start_x))
            if c.shape != (rows, obstacle.num_boxes, 3) or h.shape != c.shape:
                raise ValueError(
                    f"obstacle {obstacle.name!r}: boxes() returned {tuple(c.shape)}/{tuple(h.shape)}, expected "
                    f"(n, {obstacle.num_boxes}, 3)"
                )
            centers[k, :, : obstacle.num_boxes], halves[k, :, : obstacle.num_boxes] = c, h
        return torch.stack([centers.flatten(0, 1), halves.flatten(0, 1)], dim=1)

    def type_boxes(self, k: int) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Type ``k``'s rows of the course's box table (:meth:`_make_box_table`), its own box slots only.

        Returns:
            ``(values, centers, halves)``: each row's difficulty value, shape (levels * 2,), and its boxes, each of
            shape (levels * 2, num_boxes, 3); row ``level * 2 + (side > 0)``.
        """
        rows = slice(2 * self.num_levels * k, 2 * self.num_levels * (k + 1))
        n = self.obstacles[k].num_boxes
        table = self._box_table[rows, :, :n]
        return self.values[k].repeat_interleave(2), table[:, 0], table[:, 1]

    def difficulty(self, env_ids: torch.Tensor | None = None) -> torch.Tensor:
        """Difficulty value of each env's obstacle (type-specific units). Shape: (n,)."""
        t, lv = (self.type_idx, self.level) if env_ids is None else (self.type_idx[env_ids], self.level[env_ids])
        return self.values[t, lv]

    def rebuild(self, envs: torch.Tensor) -> None:
        """Recompute the slot geometry of ``envs``, with a new side draw for one-sided obstacles.

        Every env's boxes are looked up in the course's table by its type, level and side, and kept for ``envs``: no
        host sync, and a few ops whatever the number of types.

        Args:
            envs: A boolean mask over all envs, or env ids.
        """
        if envs.dtype != torch.bool and len(envs) == 0:
            return
        n, mask = self.num_envs, env_mask(envs, self.num_envs)
        drawn = torch.where(torch.rand(n, device=self.device) < 0.5, self._minus_one, self._one)
        put_rows(mask, drawn, self.side)
        row = torch.add(self._row_of_type, self.level, alpha=2) + (self.side > 0)
        put_rows(mask, self._box_table[row], self.boxes)

    def update_levels(self, envs: torch.Tensor, travelled: torch.Tensor, commanded: torch.Tensor) -> None:
        """Apply the paper's velocity-travel curriculum to finished episodes.

        An env that travelled more than ``travel_fraction_up`` of its commanded distance moves one level harder,
        otherwise one level easier; envs commanded to stand keep their level. Past the hardest level an env is
        sent to a random level (legged_gym), so the hardest obstacles never absorb every env.

        Args:
            envs: A boolean mask over all envs (then ``travelled`` and ``commanded`` are per env), or env ids (then
                they are per id).
            travelled: Distance each episode travelled [m].
            commanded: Distance each episode was commanded to travel [m].
        """
        if (envs.dtype != torch.bool and len(envs) == 0) or not self.cfg.curriculum:
            return
        mask = env_mask(envs, self.num_envs)
        travelled, commanded = per_env(envs, travelled, self.num_envs), per_env(envs, commanded, self.num_envs)
        moving = commanded > 1e-3
        up = travelled > float(self.cfg.travel_fraction_up) * commanded
        new = self.level + torch.where(up, self._one_level, self._minus_one_level) * moving
        overflow = new >= self.num_levels
        new = torch.where(overflow, torch.randint_like(new, 0, self.num_levels), new.clamp(min=0))
        put_rows(mask, new, self.level)

    def state_dict(self) -> dict:
        """The curriculum's progress (each env's type and level, and the type names), for checkpoints."""
        return {"names": list(self.names), "type_idx": self.type_idx.cpu(), "level": self.level.cpu()}

    def load_state_dict(self, state: dict) -> None:
        """Resume the curriculum from a :meth:`state_dict`.

        Each env gets a level drawn from the saved levels of its own obstacle type, so the level distribution carries
        over to any number of envs and to another mix of types (types match by name). Types absent from ``state``
        keep their levels. Call :meth:`rebuild` afterwards.
        """
        saved_type, saved_level = state["type_idx"].to(self.device), state["level"].to(self.device)
        saved_names = list(state.get("names", self.names))  # checkpoints before names were kept: same order
        for k, name in enumerate(self.names):
            if name not in saved_names:
                continue
            pool = saved_level[saved_type == saved_names.index(name)].clamp(0, self.num_levels - 1)
            mine = (self.type_idx == k).nonzero().flatten()
            if len(pool) and len(mine):
                self.level[mine] = pool[torch.randint(0, len(pool), (len(mine),), device=self.device)]

    def mean_level_per_type(self) -> dict[str, torch.Tensor]:
        """Mean curriculum level of each type (for logging)."""
        mean = (self.type_onehot @ self.level.float()) / self._type_count  # no host sync
        return {name: mean[k] for k, name in enumerate(self.names)}
