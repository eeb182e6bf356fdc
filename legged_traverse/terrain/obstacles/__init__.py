"""Built-in obstacle types (importing this module registers them)."""

from legged_traverse.terrain.obstacles.barrier import Barrier
from legged_traverse.terrain.obstacles.base import OBSTACLE_TYPES, Obstacle, level_values
from legged_traverse.terrain.obstacles.crack import Crack
from legged_traverse.terrain.obstacles.highland import Highland
from legged_traverse.terrain.obstacles.tunnel import Tunnel

__all__ = ["OBSTACLE_TYPES", "Barrier", "Crack", "Highland", "Obstacle", "Tunnel", "level_values"]
