"""Per-link precision, recall and F1 of the collision estimate ĉ_t against the labels c_t.

Pure functions on boolean tensors: :func:`confusion_counts` books one batch of (prediction, label) pairs per link,
:func:`scores` turns summed counts into the three scores. A score whose denominator is zero (no predicted positive
for precision, no labelled positive for recall, both zero for F1) is 0.0, as scikit-learn's ``zero_division=0``.
"""

from __future__ import annotations

import torch


def confusion_counts(predicted: torch.Tensor, labels: torch.Tensor) -> dict[str, torch.Tensor]:
    """True positives, false positives and false negatives per link of (samples, links) boolean tensors.

    Returns:
        ``tp``, ``fp``, ``fn`` and ``positives`` (labelled positives, tp + fn), each a (links,) int64 tensor.

    Raises:
        ValueError: shapes that differ or are not (samples, links).
    """
    if predicted.shape != labels.shape or predicted.dim() != 2:
        raise ValueError(
            f"predictions {tuple(predicted.shape)} and labels {tuple(labels.shape)}: expected two (samples, links)"
        )
    p, y = predicted.bool(), labels.bool()
    tp = (p & y).sum(dim=0)
    fp = (p & ~y).sum(dim=0)
    fn = (~p & y).sum(dim=0)
    return {"tp": tp, "fp": fp, "fn": fn, "positives": tp + fn}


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
