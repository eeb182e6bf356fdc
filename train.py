"""legged_gym-style entry point: ``python train.py --task=go2_flat``."""

from legged_traverse.scripts.train import main

if __name__ == "__main__":
    main()
