"""Rerun the committed CPU results of ``docs/results/`` and compare them with the committed files.

``python -m legged_traverse.scripts.regenerate [--only NAME ...] [--out_dir DIR] [--list]``

Each result below is rerun as its own command (a fresh process from the repository root, the command its provenance
records), into a new ``logs/analysis/<date>_regenerate/`` by default; then every text file it wrote is compared with
the committed one in ``docs/results/``, leaving out the provenance (the markdown line that starts with
``- Made by``, the JSON ``provenance`` line), and one JSON line per file says ``same``, ``differs`` or ``missing``
(figures are not compared: their pixels depend on the matplotlib version). The exit status is 1 when any differs.
``--out_dir docs/results`` refreshes the committed files instead (then nothing is compared).

The GPU results (the 4096-robot Table II on an H200, the training chunks) are not rerun here: they need a GPU and
hours; their rows carry the commit, command and card they were made with.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import dataclass

import legged_traverse
from legged_traverse.eval.report_files import Outputs, output_folder
from legged_traverse.paths import RESULTS_DIR
from legged_traverse.utils.cli import add_logs_root_arg, new_parser, one_line_errors
from legged_traverse.utils.provenance import PROVENANCE_PREFIX, provenance

TEXT_SUFFIXES = (".md", ".csv", ".json", ".jsonl")


@dataclass(frozen=True)
class Result:
    """One committed CPU result and the command that makes it.

    Attributes:
        name: What ``--only`` calls it.
        module: The script, run as ``python -m <module> <argv>``.
        argv: Its arguments (paths relative to the repository root).
        files: The files it writes (with ``--out_dir``), or, with ``stdout``, the one file its stdout goes to.
        stdout: The script prints its result instead of writing files: the JSON lines go to ``files[0]``, after a
            ``{"provenance": ...}`` line.
        minutes: Roughly how long it takes on 2 CPU cores.
    """

    name: str
    module: str
    argv: tuple[str, ...]
    files: tuple[str, ...]
    stdout: bool = False
    minutes: float = 1.0


SCRIPTS = "legged_traverse.scripts."
TEACHER = "resources/policies/go2_traverse_teacher"
RESULTS = (
    Result(
        "trace_crack_0.29",
        SCRIPTS + "trace_obstacle",
        ("--load_run", TEACHER, "--obstacle", "crack", "--value", "0.29", "--seed", "1", "--device", "cpu"),
        ("trace_crack_0.29_teacher.jsonl",),
        stdout=True,
        minutes=1.5,
    ),
    Result("table2", SCRIPTS + "table2", ("--device", "cpu"), ("table2.md", "table2.csv", "table2.png"), minutes=12),
    Result(
        "estimator_accuracy",
        SCRIPTS + "estimator_accuracy",
        ("--device", "cpu", "--num_envs", "32"),
        ("estimator_accuracy.md", "estimator_accuracy.csv", "estimator_accuracy.png"),
        minutes=4,
    ),
    Result(
        "tsne_latent", SCRIPTS + "tsne_latent", ("--device", "cpu", "--num_envs", "32"), ("tsne_latent.png",), minutes=4
    ),
)


def run_result(result: Result, out_dir: str) -> list[str]:
    """Rerun ``result`` into ``out_dir`` (a fresh process, from the repository root); returns the paths written.

    Raises:
        RuntimeError: The command failed (its last lines of stderr in the message).
    """
    out_arg = os.path.relpath(out_dir, legged_traverse.ROOT_DIR) if _inside_repo(out_dir) else out_dir
    argv = list(result.argv) if result.stdout else [*result.argv, "--out_dir", out_arg]
    done = subprocess.run(
        [sys.executable, "-m", result.module, *argv],
        cwd=legged_traverse.ROOT_DIR,
        capture_output=True,
        text=True,
    )
    if done.returncode != 0:
        tail = " | ".join(done.stderr.strip().splitlines()[-3:])
        raise RuntimeError(f"{result.name}: `python -m {result.module} {' '.join(argv)}` failed: {tail}")
    if not result.stdout:
        return [os.path.join(out_dir, f) for f in result.files]
    seed = int(result.argv[result.argv.index("--seed") + 1]) if "--seed" in result.argv else None
    outputs = Outputs(out_dir, provenance(result.module, argv, seed, "cpu"))
    path = outputs.path(result.files[0])
    with open(path, "w") as f:
        f.write(json.dumps({"provenance": outputs.record}) + "\n")
        f.writelines(line + "\n" for line in done.stdout.splitlines() if line.startswith("{"))
    outputs.finish()
    return [path]


def _inside_repo(path: str) -> bool:
    root = os.path.abspath(legged_traverse.ROOT_DIR)
    return os.path.commonpath([root, os.path.abspath(path)]) == root


def without_provenance(path: str) -> list[str]:
    """The lines of a result file, less its provenance (the ``- Made by`` line, the ``{"provenance": ...}`` line)."""
    with open(path) as f:
        lines = f.read().splitlines()
    return [ln for ln in lines if not ln.startswith(PROVENANCE_PREFIX) and not ln.startswith('{"provenance": ')]


def compare(path: str, committed_dir: str = RESULTS_DIR) -> dict:
    """Compare one regenerated file with its committed namesake: ``same``, ``differs``, ``missing`` or ``figure``."""
    name = os.path.basename(path)
    committed = os.path.join(committed_dir, name)
    if not name.endswith(TEXT_SUFFIXES):
        return {"file": name, "status": "figure", "note": "not compared (pixels depend on matplotlib)"}
    if not os.path.isfile(committed):
        return {"file": name, "status": "missing", "note": f"no {committed}"}
    same = without_provenance(path) == without_provenance(committed)
    return {"file": name, "status": "same" if same else "differs", "regenerated": path}


def build_parser():
    """The arguments of regenerate: which results, where they go, or only the list."""
    p = new_parser("Rerun the committed CPU results of docs/results/ and compare them with the committed files.")
    p.add_argument(
        "--only",
        nargs="+",
        default=None,
        choices=[r.name for r in RESULTS],
        help="rerun only these results (default: all)",
    )
    p.add_argument(
        "--out_dir",
        default=None,
        help="where they go (default: a new <logs_root>/analysis/<date>_regenerate/, then compared with "
        "docs/results); docs/results refreshes the committed files",
    )
    add_logs_root_arg(p)
    p.add_argument("--list", action="store_true", help="print the results and their commands, run nothing")
    return p


@one_line_errors
def main(argv: list[str] | None = None) -> list[dict]:
    """Rerun the chosen results; print (and return) one line per file: its comparison with the committed one."""
    a = build_parser().parse_args(argv)
    chosen = [r for r in RESULTS if a.only is None or r.name in a.only]
    if a.list:
        for r in chosen:
            print(json.dumps({"name": r.name, "command": f"python -m {r.module} {' '.join(r.argv)}", "files": r.files}))
        return []
    folder = output_folder(a.out_dir, a.logs_root or legged_traverse.LOGS_DIR, "regenerate")
    refresh = os.path.abspath(folder) == os.path.abspath(RESULTS_DIR)
    rows = []
    for r in chosen:
        print(f"{r.name}: about {r.minutes:g} min on 2 CPU cores", file=sys.stderr)
        for path in run_result(r, folder):
            row = {"file": os.path.basename(path), "status": "written"} if refresh else compare(path)
            print(json.dumps(row), flush=True)
            rows.append(row)
    if any(row["status"] in ("differs", "missing") for row in rows):
        sys.exit(1)
    return rows


if __name__ == "__main__":
    main()
