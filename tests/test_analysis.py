"""The analysis CLIs (table2, estimator_accuracy, tsne_latent): the estimator metric's known answers, Table II's
writers on fabricated results, and one tiny end-to-end run of each CLI on the CPU."""

from __future__ import annotations

import csv
import json

import pytest
import torch
from PIL import Image

from legged_traverse.eval import table2
from legged_traverse.eval.estimator_metrics import add_counts, confusion_counts, scores
from legged_traverse.eval.latent import history_length
from legged_traverse.eval.policies import resolve_policies, resolve_policy
from legged_traverse.registry import task_registry
from legged_traverse.scripts import estimator_accuracy as estimator_cli
from legged_traverse.scripts import table2 as table2_cli
from legged_traverse.scripts import tsne_latent as tsne_cli

TINY = ["--device", "cpu", "--num_envs", "4", "--episode_s", "0.3"]


def test_metric_known_answers_with_a_zero_division():
    # link 0: tp 2, fp 1, fn 1; link 1: never predicted, 2 positives (precision 0/0); link 2: nothing at all
    predicted = torch.tensor([[1, 0, 0], [1, 0, 0], [1, 0, 0], [0, 0, 0], [0, 0, 0]], dtype=torch.bool)
    labels = torch.tensor([[1, 1, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0], [0, 0, 0]], dtype=torch.bool)
    counts = confusion_counts(predicted, labels)
    assert counts["tp"].tolist() == [2, 0, 0] and counts["fp"].tolist() == [1, 0, 0]
    assert counts["fn"].tolist() == [1, 2, 0] and counts["positives"].tolist() == [3, 2, 0]
    s = scores(counts)
    assert s["precision"] == [2 / 3, 0.0, 0.0]
    assert s["recall"] == [2 / 3, 0.0, 0.0]
    assert s["f1"] == [2 / 3, 0.0, 0.0]


def test_metric_perfect_and_all_wrong_links_and_summed_batches():
    predicted = torch.tensor([[1, 1], [0, 0]], dtype=torch.bool)
    labels = torch.tensor([[1, 0], [0, 1]], dtype=torch.bool)
    s = scores(confusion_counts(predicted, labels))
    assert s == {"precision": [1.0, 0.0], "recall": [1.0, 0.0], "f1": [1.0, 0.0]}
    twice = add_counts(add_counts(None, confusion_counts(predicted, labels)), confusion_counts(predicted, labels))
    assert twice["tp"].tolist() == [2, 0] and twice["fp"].tolist() == [0, 2] and twice["fn"].tolist() == [0, 2]
    precision_only = scores(confusion_counts(torch.tensor([[1], [1]]), torch.tensor([[1], [0]])))
    assert precision_only["precision"] == [0.5] and precision_only["recall"] == [1.0]
    assert precision_only["f1"] == [pytest.approx(2 / 3)]


def test_metric_refuses_mismatched_shapes():
    with pytest.raises(ValueError, match="expected two"):
        confusion_counts(torch.zeros(3, 2, dtype=torch.bool), torch.zeros(3, 3, dtype=torch.bool))


def traverse_types() -> list[str]:
    """The obstacle types go2_traverse (the shipped policies' task) is configured with."""
    return list(task_registry.make_cfgs("go2_traverse")[0].obstacles.proportions)


def fabricated_results() -> list[dict]:
    def per_type(sr, disp, types):
        return {o: {"success_rate": sr, "mean_displacement": disp, "fall_rate": 0.1, "envs": 8} for o in types}

    return [
        {"name": "teacher_a", "task": "go2_traverse", "per_type": per_type(0.5, 0.75, table2.PAPER_COLUMNS)},
        {"name": "mine", "task": "my_new_task", "per_type": per_type(0.25, 0.125, ["highland", "stairs_user"])},
    ]


def test_table2_writers_on_fabricated_results(tmp_path):
    rows = table2.table_rows(fabricated_results())
    assert len(rows) == 6 and {r["paper_row"] for r in rows} == {"Teacher", ""}
    path = tmp_path / "t.csv"
    table2.write_csv(rows, str(path))
    with open(path) as f:
        read = list(csv.DictReader(f))
    assert [r["policy"] for r in read] == ["teacher_a"] * 4 + ["mine"] * 2
    assert read[-1]["obstacle"] == "stairs_user"  # a user's type is a column of its own
    assert read[0]["obstacle"] == "highland" and float(read[0]["success_rate"]) == 0.5
    text = table2.markdown(rows, ["- fabricated"])
    assert "- fabricated" in text
    assert "| policy | task | paper row | highland | barrier | tunnel | crack | stairs_user |" in text
    assert "| teacher_a | go2_traverse | Teacher | 0.50 (0.99) | 0.50 (1.00) | 0.50 (1.00) | 0.50 (1.00) | - |" in text
    assert "| teacher_a | go2_traverse | Teacher | 0.750 (1.000) |" in text
    assert "| mine | my_new_task | - | 0.25 (-) | - | - | - | 0.25 (-) |" in text
    assert table2.paper_value("Ours", "mean_displacement", "crack") == 0.798


def test_policies_resolve_by_shipped_name_and_history_length_is_read():
    spec = resolve_policy("go2_traverse_teacher")
    assert spec.task == "go2_traverse" and history_length(spec.train_cfg) == 10
    assert history_length({"actor": {"collision_steps": 20}}) == 20 and history_length({}) == 10
    with pytest.raises(FileNotFoundError, match="no such run folder or shipped policy"):
        resolve_policy("no_such_policy")
    with pytest.raises(ValueError, match="more than once"):
        resolve_policies(["go2_traverse_teacher", "go2_traverse_teacher"])


@pytest.mark.parametrize(
    "cli, argv, text",
    [
        (table2_cli, ["--policies", "no_such_policy"], "no such run folder"),
        (tsne_cli, ["--max_points", "2"], "--max_points = 2 is outside its range: whole numbers in [5, inf)"),
    ],
)
def test_bad_input_is_one_line(cli, argv, text, capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(argv + ["--device", "cpu"])
    assert e.value.code == 1 and text in capsys.readouterr().err


def analysis_folder(logs_root, script: str):
    """The one folder a run of ``script`` made under ``<logs_root>/analysis/``: ``<date>_<script>``."""
    found = list((logs_root / "analysis").glob(f"*_{script}"))
    assert len(found) == 1, found
    return found[0]


def check_provenance(folder, files: list[str], script: str, err: str):
    """Every file is printed and recorded in the folder's provenance.json with the command that made it."""
    manifest = json.loads((folder / "provenance.json").read_text())
    for name in files:
        assert f"wrote {folder / name}" in err
        record = manifest[name]
        assert record["command"].startswith(f"python -m legged_traverse.scripts.{script} --device cpu")
        assert (record["seed"], record["device"], record["card"]) == (1, "cpu", "cpu")
        assert record["commit"] == "unknown" or len(record["commit"].split("+")[0]) == 7
    assert f"wrote {folder / 'provenance.json'}" in err


# No --out_dir: the outputs go to a new <logs_root>/analysis/<date>_<script>/, nothing into the repository.
def test_table2_end_to_end(tmp_path, repo_untouched, capsys):
    table2_cli.main(TINY + ["--logs_root", str(tmp_path)])
    folder = analysis_folder(tmp_path, "table2")
    check_provenance(folder, ["table2.md", "table2.csv", "table2.png"], "table2", capsys.readouterr().err)
    with open(folder / "table2.csv") as f:
        read = list(csv.DictReader(f))
    assert [(r["policy"], r["obstacle"]) for r in read] == [
        (p, o) for p in ("go2_traverse_teacher", "go2_traverse_student") for o in traverse_types()
    ]
    text = (folder / "table2.md").read_text()
    assert "4 robots per policy on the CPU, seed 1" in text and "this run is smaller or on the CPU" in text
    assert text.count("| go2_traverse_student | go2_traverse_student | Ours |") == 2
    assert "- Made by `python -m legged_traverse.scripts.table2 --device cpu" in text
    png = Image.open(folder / "table2.png")
    assert json.loads(png.text["Description"])["card"] == "cpu"


def test_estimator_accuracy_end_to_end(tmp_path, repo_untouched, capsys):
    rows = estimator_cli.main(TINY + ["--logs_root", str(tmp_path)])
    folder = analysis_folder(tmp_path, "estimator_accuracy")
    files = ["estimator_accuracy.md", "estimator_accuracy.csv", "estimator_accuracy.png"]
    check_provenance(folder, files, "estimator_accuracy", capsys.readouterr().err)
    links = list(dict.fromkeys(r["link"] for r in rows))
    with open(folder / "estimator_accuracy.csv") as f:
        read = list(csv.DictReader(f))
    assert len(read) == 5 * len(links) and {r["obstacle"] for r in read} == {*traverse_types(), "all"}
    assert {r["history_length"] for r in read} == {"10"}
    text = (folder / "estimator_accuracy.md").read_text()
    assert "## go2_traverse_teacher (collision-estimator history: 10 steps)" in text
    assert all(f"| {link} |" in text for link in links) and "this run is smaller or on the CPU" in text


def test_tsne_latent_end_to_end(tmp_path, repo_untouched, capsys):
    out = tsne_cli.main(TINY + ["--all_states", "--max_points", "40", "--logs_root", str(tmp_path)])
    folder = analysis_folder(tmp_path, "tsne_latent")
    assert out == str(folder / "tsne_latent.png") and (folder / "tsne_latent.png").stat().st_size > 0
    check_provenance(folder, ["tsne_latent.png"], "tsne_latent", capsys.readouterr().err)


def test_out_dir_is_where_everything_goes(tmp_path, capsys):
    table2_cli.main(TINY + ["--policies", "go2_traverse_teacher", "--out_dir", str(tmp_path / "mine")])
    assert sorted(p.name for p in (tmp_path / "mine").iterdir()) == [
        "provenance.json",
        "table2.csv",
        "table2.md",
        "table2.png",
    ]
