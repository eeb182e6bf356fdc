"""legged_traverse: legged_gym-style RL for legged robots on MuJoCo-Warp."""

from legged_traverse.paths import LOGS_DIR, ROOT_DIR

__all__ = ["LOGS_DIR", "ROOT_DIR"]
__version__ = "0.1.0"
