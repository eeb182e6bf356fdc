"""Per-link precision, recall and F1 of the collision estimate ĉ_t against the labels c_t.

Pure functions on boolean tensors: :func:`confusion_counts` (rsl_ext's, which PPOAux's training metrics use too)
books one batch of (prediction, label) pairs per link, :func:`scores` turns summed counts into the three scores. A
score whose denominator is zero (no predicted positive for precision, no labelled positive for recall, both zero for
F1) is 0.0, as scikit-learn's ``zero_division=0``.
"""

from __future__ import annotations

import torch

from rsl_ext.algorithms.collision_counts import confusion_counts

__all__ = ["add_counts", "confusion_counts", "scores"]


def add_counts(total: dict[str, torch.Tensor] | None, counts: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    """``total`` + ``counts``, key by key (``total`` None: a copy of ``counts``)."""
    if total is None:
        return {k: v.clone() for k, v in counts.items()}
    return {k: total[k] + counts[k] for k in counts}


def scores(counts: dict[str, torch.Tensor]) -> dict[str, list[float]]:
    """Score confusion counts per link.

    Returns:
        ``precision`` tp/(tp+fp), ``recall`` tp/(tp+fn) and ``f1`` 2tp/(2tp+fp+fn), one float per link; 0.0 where
        the denominator is zero.
    """
    tp, fp, fn = (counts[k].double() for k in ("tp", "fp", "fn"))
    return {
        "precision": _ratio(tp, tp + fp),
        "recall": _ratio(tp, tp + fn),
        "f1": _ratio(2.0 * tp, 2.0 * tp + fp + fn),
    }


def _ratio(num: torch.Tensor, den: torch.Tensor) -> list[float]:
    return torch.where(den > 0, num / den.clamp(min=1e-12), torch.zeros_like(num)).tolist()
