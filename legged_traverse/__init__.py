"""legged_traverse: legged_gym-style RL for legged robots on MuJoCo-Warp."""

import os

ROOT_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LOGS_DIR = os.path.join(ROOT_DIR, "logs")
__version__ = "0.1.0"
