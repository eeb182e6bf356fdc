"""legged_gym-style entry point: ``python play.py --task=go2_flat --load_run RUN``."""

from legged_traverse.scripts.play import main

if __name__ == "__main__":
    main()
