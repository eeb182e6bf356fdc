"""legged_gym-style entry point: ``python train.py --task=go2_flat``.

Runs ``legged_traverse.scripts.train``.
"""

import runpy

if __name__ == "__main__":
    runpy.run_module("legged_traverse.scripts.train", run_name="__main__")
