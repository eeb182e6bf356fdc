"""The committed results of docs/results/: each carries where it came from, and a CPU one regenerates exactly."""

from __future__ import annotations

import difflib
import glob
import json
import re
from pathlib import Path

import pytest
from PIL import Image

from legged_traverse.eval.report_files import MANIFEST
from legged_traverse.scripts import regenerate
from legged_traverse.utils.provenance import PROVENANCE_PREFIX, git_commit

RESULTS = Path(regenerate.RESULTS_DIR)
FIELDS = ("commit", "command", "seed", "device", "card")
COMMIT = re.compile(r"^([0-9a-f]{7}(\+modified)?|unknown)$")


def test_every_regenerated_file_is_committed_with_its_provenance():
    manifest = json.loads((RESULTS / MANIFEST).read_text())
    for result in regenerate.RESULTS:
        for name in result.files:
            record = manifest[name]
            assert set(FIELDS) <= set(record), name
            assert COMMIT.match(record["commit"]) and record["commit"] != "unknown", record
            assert record["command"].startswith(f"python -m {result.module} {' '.join(result.argv)}"), record
            assert (record["device"], record["card"]) == ("cpu", "cpu")
            path = RESULTS / name
            if name.endswith(".md"):
                assert any(ln.startswith(PROVENANCE_PREFIX) for ln in path.read_text().splitlines()), name
            elif name.endswith(".jsonl"):
                assert json.loads(path.read_text().splitlines()[0])["provenance"] == record
            elif name.endswith(".png"):
                assert json.loads(Image.open(path).text["Description"]) == record


@pytest.mark.parametrize("path", sorted(glob.glob(str(RESULTS / "*.jsonl"))), ids=lambda p: Path(p).name)
def test_every_committed_row_says_where_it_came_from(path):
    """Older rows that never recorded a field say ``unknown`` (and ``committed_in``: the commit that added them)."""
    rows = [json.loads(line) for line in Path(path).read_text().splitlines()]
    if "provenance" in rows[0]:  # one result's output (e.g. a trace): its first line says where all of it came from
        rows = [rows[0]["provenance"]]
    for k, row in enumerate(rows):
        missing = [f for f in FIELDS if f not in row]
        assert not missing, f"{Path(path).name} line {k + 1} lacks {missing}"
        assert COMMIT.match(row["commit"]), row["commit"]


def test_the_commit_is_heads_or_unknown():
    assert COMMIT.match(git_commit())


def test_the_committed_crack_trace_regenerates_exactly(tmp_path, repo_untouched, capsys):
    """The small CPU result: rerun as its provenance says (a fresh process), into logs/analysis/, then compared."""
    try:
        rows = regenerate.main(["--only", "trace_crack_0.29", "--logs_root", str(tmp_path)])
    except SystemExit:
        rows = [json.loads(ln) for ln in capsys.readouterr().out.splitlines() if ln.startswith("{")]
    [row] = rows
    if row["status"] != "same":
        new = regenerate.without_provenance(row["regenerated"])
        old = regenerate.without_provenance(str(RESULTS / row["file"]))
        pytest.fail("\n".join(difflib.unified_diff(old, new, "committed", "regenerated", lineterm="", n=0)))
    assert Path(row["regenerated"]).parent.parent == tmp_path / "analysis"
