"""Writing an analysis's outputs: where they go, rows as CSV, a matplotlib figure as PNG, and what made them.

Shared by Table II, the estimator accuracy, the t-SNE and the layout comparison. An analysis writes into one folder,
``--out_dir`` if given, else a fresh ``<logs_root>/analysis/<date>_<script>/`` (never into the repository unasked:
``--out_dir docs/results`` is how the project refreshes its own files), prints every path it wrote, and records
each file's provenance (commit, command, seed, device, card) in that folder's ``provenance.json``.
"""

from __future__ import annotations

import csv
import json
import os
import sys
from datetime import datetime

MANIFEST = "provenance.json"


class Outputs:
    """One analysis run's output folder: the paths it hands out, and their provenance once written.

    Args:
        folder: Where the files go (made on the first :meth:`path`).
        record: The run's provenance (:func:`~legged_traverse.utils.provenance.provenance`).
    """

    def __init__(self, folder: str, record: dict) -> None:
        self.folder = folder
        self.record = record
        self.written: list[str] = []

    @classmethod
    def for_run(cls, out_dir: str | None, logs_root: str, script: str, record: dict) -> Outputs:
        """The outputs of ``script`` in :func:`output_folder`."""
        return cls(output_folder(out_dir, logs_root, script), record)

    def path(self, filename: str) -> str:
        """Where ``filename`` goes; it is counted as written (and printed by :meth:`finish`)."""
        os.makedirs(self.folder, exist_ok=True)
        path = os.path.join(self.folder, filename)
        if path not in self.written:
            self.written.append(path)
        return path

    def finish(self) -> list[str]:
        """Record every file's provenance in the folder's ``provenance.json`` and print each path written (stderr).

        Returns:
            The paths written, the manifest last.
        """
        manifest = os.path.join(self.folder, MANIFEST)
        entries = {}
        if os.path.isfile(manifest):
            with open(manifest) as f:
                entries = json.load(f)
        entries.update({os.path.basename(p): self.record for p in self.written})
        with open(manifest, "w") as f:
            json.dump(dict(sorted(entries.items())), f, indent=1)
            f.write("\n")
        paths = [*self.written, manifest]
        for p in paths:
            print(f"wrote {p}", file=sys.stderr)
        return paths


def output_folder(out_dir: str | None, logs_root: str, script: str) -> str:
    """``out_dir``, else ``<logs_root>/analysis/<YYYY-MM-DD_HH-MM-SS>_<script>/`` (not made here)."""
    return out_dir or os.path.join(logs_root, "analysis", f"{datetime.now().strftime('%Y-%m-%d_%H-%M-%S')}_{script}")


def write_csv(rows: list[dict], fields: tuple[str, ...], path: str) -> None:
    """``rows`` as CSV with a header line of ``fields`` (each row a dict with those keys)."""
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fields)
        writer.writeheader()
        writer.writerows(rows)


def save_figure(fig, path: str, title: str | None = None, record: dict | None = None) -> None:
    """Give ``fig`` its ``title`` (if any), lay it out, write it to ``path`` (folders made as needed) and close it.

    ``record`` (a provenance) is stored in the PNG's text chunks (``Description``: its JSON).
    """
    import matplotlib.pyplot as plt

    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    metadata = {"Description": json.dumps(record)} if record else None
    fig.savefig(path, dpi=120, metadata=metadata)
    plt.close(fig)
