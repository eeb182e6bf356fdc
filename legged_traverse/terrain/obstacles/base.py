"""The obstacle base class: a config subclass plus a geometry builder.

An obstacle type is a subclass of :class:`Obstacle` with a ``name``, ``[easy, hard]`` difficulty ranges for training
and testing, and a ``boxes`` method that turns per-env difficulty values into axis-aligned boxes. That one geometry
description feeds every consumer: the MuJoCo slot geoms, the collision-domain occupancy grid, the collision labels
(through the contact sensors on those geoms) and the visualisation meshes.

Boxes live in the course frame: x forward along the commanded direction (the robot spawns at x = 0 facing +x),
y to the robot's left, z up from the ground. The obstacle's front edge is at ``start_x``.

Defining a subclass registers it under its ``name``, so a user's own module can add a type::

    class Stairs(Obstacle):
        name = "stairs"
        num_boxes = 3
        train_range = [0.05, 0.20]
        test_range = [0.10, 0.20]
        def boxes(self, value, side, start_x): ...
"""

from __future__ import annotations

import torch

from legged_traverse.utils.ranges import Range

OBSTACLE_TYPES: dict[str, type["Obstacle"]] = {}
# How far a difficulty value may go beyond the span of its type's declared train/test ranges (an override, a traced
# value): a factor, so a 5 m crack (ranges 0.28-0.38 m) is refused as a typo while a harder or easier study fits.
RANGE_FACTOR = 2.0


class Obstacle:
    """Base of every obstacle type.

    Attributes:
        name: Registry name used in ``cfg.obstacles.proportions``.
        num_boxes: Box slots this type needs.
        train_range: ``[easy, hard]`` difficulty values for training (the quantity is type-specific, in metres).
        test_range: ``[easy, hard]`` for evaluation.
        measures: What the difficulty value measures (for docs and error messages).
        harder_when_larger: Direction of difficulty: a range ``[easy, hard]`` must follow it.
    """

    name: str = ""
    num_boxes: int = 1
    train_range: list[float] = [0.0, 1.0]
    test_range: list[float] = [0.0, 1.0]
    measures: str = ""
    harder_when_larger: bool = True  # a higher step is harder; a narrower gap (smaller value) is harder
    length: float = 1.0  # [m] extent along x from the front edge
    pass_margin: float = 0.45  # [m] how far past the far edge the base must get to count as through (body half)

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        if not cls.name:
            raise TypeError(f"obstacle class {cls.__name__} needs a non-empty `name`")
        OBSTACLE_TYPES[cls.name] = cls

    def __init__(self, overrides: dict | None = None) -> None:
        for key, value in (overrides or {}).items():
            if not hasattr(self, key):
                raise KeyError(f"obstacle {self.name!r} has no setting {key!r}")
            setattr(self, key, value)
        self.validate()

    @classmethod
    def value_bounds(cls) -> tuple[float, float]:
        """``(low, high)`` a difficulty value may take: the declared ranges' span, widened by :data:`RANGE_FACTOR`."""
        values = [float(v) for v in (*cls.train_range, *cls.test_range)]
        return min(values) / RANGE_FACTOR, max(values) * RANGE_FACTOR

    @classmethod
    def value_range(cls) -> Range:
        """The :class:`~legged_traverse.utils.ranges.Range` of a difficulty value: :meth:`value_bounds`."""
        lo, hi = cls.value_bounds()
        around = f"{RANGE_FACTOR:g}x around its train/test ranges"
        return Range(low=lo, high=hi, meaning=f"obstacle {cls.name!r}: {cls.measures}; {around}")

    @classmethod
    def check_value(cls, value: float, key: str) -> None:
        """Raise ValueError (one line naming ``key``) for a difficulty value outside :meth:`value_range`."""
        cls.value_range().check(key, value)

    def validate(self) -> None:
        """Raise ValueError for impossible settings (called at start-up)."""
        for label in ("train_range", "test_range"):
            rng = getattr(self, label)
            if len(rng) != 2:
                raise ValueError(f"obstacle {self.name!r}: {label} must be [easy, hard], got {rng}")
            if min(rng) < 0.0:
                raise ValueError(
                    f"obstacle {self.name!r}: {label} = {list(rng)} has a negative value ({self.measures})"
                )
            easy, hard = float(rng[0]), float(rng[1])
            if (hard < easy) if self.harder_when_larger else (hard > easy):
                order = "easy <= hard" if self.harder_when_larger else "easy >= hard"
                raise ValueError(
                    f"obstacle {self.name!r}: {label} = {list(rng)} is reversed; it is [easy, hard] with {order} "
                    f"({self.measures})"
                )
            for v in rng:
                type(self).check_value(v, f"env.obstacles.overrides.{self.name}.{label}")
        if self.num_boxes < 1:
            raise ValueError(f"obstacle {self.name!r}: num_boxes must be at least 1")

    def goal_x(self, start_x: float) -> float:
        """Course x the base must reach for the obstacle to count as traversed (evaluation's success criterion)."""
        return start_x + self.length + self.pass_margin

    def boxes(self, value: torch.Tensor, side: torch.Tensor, start_x: float) -> tuple[torch.Tensor, torch.Tensor]:
        """Geometry for ``n`` envs.

        Args:
            value: Difficulty value per env, in the units of ``measures``. Shape: (n,).
            side: +1 or -1 per env (left/right for one-sided obstacles). Shape: (n,).
            start_x: x of the obstacle's front edge [m].

        Returns:
            ``(centers, half_sizes)``, each of shape (n, num_boxes, 3), in the course frame.
        """
        raise NotImplementedError


def level_values(rng: list[float], num_levels: int, device=None) -> torch.Tensor:
    """Difficulty value of each curriculum level, from easy (level 0) to hard. Shape: (num_levels,)."""
    if num_levels < 1:
        raise ValueError(f"num_levels must be at least 1, got {num_levels}")
    easy, hard = float(rng[0]), float(rng[1])
    if num_levels == 1:
        return torch.tensor([hard], device=device)
    return torch.linspace(easy, hard, num_levels, device=device)


def stack_boxes(*boxes: tuple[torch.Tensor, torch.Tensor]) -> tuple[torch.Tensor, torch.Tensor]:
    """Stack per-box (center (n, 3), half (n, 3)) pairs into (n, k, 3) tensors."""
    return torch.stack([b[0] for b in boxes], dim=1), torch.stack([b[1] for b in boxes], dim=1)


def vec3(like: torch.Tensor, x, y, z) -> torch.Tensor:
    """Broadcast per-env components into a (n, 3) tensor shaped like ``like`` (n,); each may be a float or (n,)."""
    return torch.stack([torch.as_tensor(c, dtype=like.dtype, device=like.device).expand_as(like) for c in (x, y, z)], 1)
