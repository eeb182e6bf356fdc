"""Confusion counts of a per-link collision estimate against its labels.

One function for the training metrics that PPOAux logs and for the evaluation's precision / recall / F1
(``legged_traverse.eval.estimator_metrics``), so both count the same way.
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
