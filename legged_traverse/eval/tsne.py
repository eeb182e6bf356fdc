"""Fig. 6 of the paper: t-SNE of the student's imagined latent p̂_t and of the teacher's p_t.

The points are coloured by obstacle type.

:func:`collect_latents` rolls the student out and books, at the same states, both latents: p̂_t from the student
(its hybrid imagination model) and p_t from the teacher it was distilled from (its collision-domain encoder of the
true h_t). Only states whose collision domain holds some obstacle (h_t not empty) are kept unless ``near_only`` is
off: far from its obstacle every env's domain is empty and every latent the same point.
"""

from __future__ import annotations

import numpy as np
import torch

from legged_traverse.eval import report_files
from legged_traverse.eval.latent import domain_latent, first_episode_taps, imagined_latent, load_models
from legged_traverse.eval.obstacle_ranges import ranges_cfgs
from legged_traverse.eval.policies import PolicySpec
from legged_traverse.eval.protocol import EvalProtocol


def student_latents(protocol: EvalProtocol, spec: PolicySpec, near_only: bool = True) -> tuple[dict, list[str]]:
    """:func:`collect_latents` of the student ``spec`` under ``protocol`` (its task and run are the student's).

    Returns:
        (the latents, the course's obstacle type names, which ``latents["obstacle"]`` indexes).

    Raises:
        ValueError: a policy whose checkpoint holds no teacher (no student).
    """
    one = protocol.with_policy(spec)
    env, student, teacher, _, steps = load_models(one, *ranges_cfgs(one))
    if teacher is None:
        raise ValueError(f"policy {spec.name!r} is no student: its checkpoint holds no teacher")
    return collect_latents(env, student, teacher, steps, near_only), list(env.course.names)


def collect_latents(env, student, teacher, steps: int, near_only: bool = True) -> dict:
    """Roll ``student`` out and book both latents at the states it visits in each env's first episode.

    Returns:
        ``imagined`` (p̂_t) and ``teacher`` (p_t), (samples, latent) arrays, and each sample's ``obstacle`` type
        index.
    """
    imagined, encoded, types = [], [], []
    domain_group = teacher.obs_groups[3]

    def on_step(obs, alive):
        keep = alive & obs[domain_group].bool().any(dim=1) if near_only else alive
        if keep.any():
            imagined.append(imagined_latent(student)[keep].cpu())
            encoded.append(domain_latent(teacher, obs)[keep].cpu())
            types.append(env.course.type_idx[keep].cpu())

    first_episode_taps(env, student, steps, on_step)
    if not types:
        raise ValueError("no state to embed: no robot's collision domain reached its obstacle (a longer --episode_s?)")
    return {
        "imagined": torch.cat(imagined).numpy(),
        "teacher": torch.cat(encoded).numpy(),
        "obstacle": torch.cat(types).numpy(),
    }


def subsample(latents: dict, max_points: int, seed: int) -> dict:
    """At most ``max_points`` samples of ``latents``, drawn without replacement (the same ones from every array)."""
    n = len(latents["obstacle"])
    if n <= max_points:
        return latents
    pick = np.sort(np.random.default_rng(seed).choice(n, size=max_points, replace=False))
    return {k: v[pick] for k, v in latents.items()}


def embed(points: np.ndarray, seed: int) -> np.ndarray:
    """2-D t-SNE (scikit-learn) of ``points`` (samples, dims); the perplexity shrinks for few samples.

    Raises:
        ValueError: fewer than 5 samples.
    """
    from sklearn.manifold import TSNE

    if len(points) < 5:
        raise ValueError(f"t-SNE needs at least 5 samples, got {len(points)}")
    perplexity = min(30.0, (len(points) - 1) / 3.0)
    return TSNE(n_components=2, perplexity=perplexity, init="pca", random_state=seed).fit_transform(points)


def plot(
    panels: list[tuple[str, np.ndarray]],
    obstacle: np.ndarray,
    names: list[str],
    path: str,
    title: str = "",
    record: dict | None = None,
):
    """One scatter panel per (title, 2-D embedding), points coloured by obstacle type ``names[obstacle]``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(panels), figsize=(5.5 * len(panels), 5), squeeze=False)
    for ax, (panel_title, xy) in zip(axes[0], panels, strict=True):
        for k, name in enumerate(names):
            mine = obstacle == k
            if mine.any():
                ax.scatter(xy[mine, 0], xy[mine, 1], s=4, alpha=0.6, label=name)
        ax.set_title(panel_title)
        ax.set_xticks([])
        ax.set_yticks([])
    axes[0][0].legend(markerscale=3)
    report_files.save_figure(fig, path, title, record)
