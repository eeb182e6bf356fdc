"""Writing an analysis's outputs: rows as CSV and a matplotlib figure as PNG.

Shared by Table II, the estimator accuracy and the t-SNE.
"""

from __future__ import annotations

import csv
import os


def write_csv(rows: list[dict], fields: tuple[str, ...], path: str) -> None:
    """``rows`` as CSV with a header line of ``fields`` (each row a dict with those keys)."""
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fields)
        writer.writeheader()
        writer.writerows(rows)


def save_figure(fig, path: str, title: str | None = None) -> None:
    """Give ``fig`` its ``title`` (if any), lay it out, write it to ``path`` (folders made as needed) and close it."""
    import matplotlib.pyplot as plt

    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
