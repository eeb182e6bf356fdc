"""legged_gym-style entry point: ``python play.py --task=go2_flat --load_run RUN``.

Runs ``legged_traverse.scripts.play``.
"""

import runpy

if __name__ == "__main__":
    runpy.run_module("legged_traverse.scripts.play", run_name="__main__")
