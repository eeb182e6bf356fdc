"""Package metadata of legged_traverse (with rsl_ext), for ``pip install -e .``."""

from setuptools import find_packages, setup

setup(
    name="legged_traverse",
    version="0.1.0",
    description="legged_gym-style RL for legged robots on MuJoCo-Warp: Go2 traversing 3-D obstacles by proprioception",
    packages=find_packages(include=["legged_traverse", "legged_traverse.*", "rsl_ext", "rsl_ext.*"]),
    python_requires=">=3.10",
    install_requires=[
        # torch: install it first (CPU build for CI, the CUDA build on GPU machines); any of 2.11–2.13 works.
        "torch>=2.11,<2.14",
        "mujoco==4.0.1",
        "mujoco-warp==4.0.0",
        "warp-lang==1.19.0",
        "rsl-rl-lib>=5.5,<5.6",
        "tensordict>=0.10",
        "trimesh>=4.0",
        "scipy>=1.10",  # trimesh builds vertex normals with scipy.sparse; without it every mesh logs a traceback
        "numpy>=1.26",
        "tensorboard>=2.14",
        "onnx>=1.16",
        "onnxscript>=0.2",
        "matplotlib>=3.8",
    ],
    extras_require={
        # rerun is imported lazily: only `play.py --rerun` and the show scripts need it.
        "viz": ["rerun-sdk>=0.20"],
        # sim2sim / deployment: the exported ONNX policy runs on onnxruntime, with mujoco and numpy only.
        "deploy": ["onnxruntime>=1.18"],
        # the analysis scripts (table2, estimator_accuracy, tsne_latent) import them lazily, for figures and t-SNE.
        "analysis": ["scikit-learn>=1.3", "matplotlib>=3.7"],
        "test": ["pytest>=8", "rerun-sdk>=0.20", "onnxruntime>=1.18", "scikit-learn>=1.3", "matplotlib>=3.7"],
    },
)
