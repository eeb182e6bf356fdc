"""Table II of the paper: success rate and mean displacement per obstacle type, one row per policy.

Written as markdown (the paper's numbers beside), CSV and a grouped bar chart.

A result is one policy's ``evaluate_success`` output (:mod:`legged_traverse.eval.obstacle_ranges`) with its ``name``
and ``task``; :func:`table_rows` flattens a list of them into one row per (policy, obstacle type). The columns are the
obstacle types the policies were evaluated on (their task's ``obstacles.proportions``, a user's types too); the
paper's number stands beside the types the paper has.
"""

from __future__ import annotations

from legged_traverse.eval import report_files
from legged_traverse.eval.obstacle_ranges import evaluate_success_on_env
from legged_traverse.eval.policies import PolicySpec, resolve_policies
from legged_traverse.eval.protocol import EvalProtocol

METRICS = ("success_rate", "mean_displacement")
METRIC_TITLES = {"success_rate": "success rate", "mean_displacement": "mean displacement"}
CSV_FIELDS = ("policy", "task", "paper_row", "obstacle", "success_rate", "mean_displacement", "fall_rate", "envs")

# The paper's Table II (LaTeX table "tab:my_label", 4096 robots, 10 s, test ranges): per row, success rate and
# average displacement, one value per column of PAPER_COLUMNS. Only the paper's numbers: the table's own columns are
# the evaluated types.
PAPER_COLUMNS = ("highland", "barrier", "tunnel", "crack")
PAPER_TABLE2 = {
    "Baseline": {"success_rate": (0.00, 0.12, 0.00, 0.00), "mean_displacement": (0.004, 0.132, 0.005, 0.006)},
    "RMA": {"success_rate": (0.27, 0.61, 0.67, 0.53), "mean_displacement": (0.256, 0.550, 0.614, 0.497)},
    "WTW": {"success_rate": (0.00, 0.11, 1.00, 0.00), "mean_displacement": (0.004, 0.103, 1.000, 0.005)},
    "Ours w/o R.V": {"success_rate": (0.00, 0.31, 0.30, 0.00), "mean_displacement": (0.003, 0.197, 0.218, 0.005)},
    "Ours w/o Col": {"success_rate": (0.89, 0.81, 0.89, 0.76), "mean_displacement": (0.769, 0.771, 0.898, 0.625)},
    "Ours w/o H.O": {"success_rate": (0.93, 0.87, 0.94, 0.83), "mean_displacement": (0.796, 0.793, 0.959, 0.711)},
    "Ours": {"success_rate": (0.94, 0.92, 0.96, 0.89), "mean_displacement": (0.821, 0.853, 0.979, 0.798)},
    "Teacher": {"success_rate": (0.99, 1.00, 1.00, 1.00), "mean_displacement": (1.000, 1.000, 1.000, 1.000)},
}

# Which paper row a task reproduces (tasks of the ablations the paper names, once they are registered).
PAPER_ROW_OF_TASK = {
    "go2_traverse": "Teacher",
    "go2_traverse_student": "Ours",
    "go2_traverse_wo_rv": "Ours w/o R.V",
    "go2_traverse_wo_col": "Ours w/o Col",
    "go2_traverse_wo_ho": "Ours w/o H.O",
    "go2_traverse_student_wo_ho": "Ours w/o H.O",
    "go2_traverse_baseline": "Baseline",
}


def policy_result(protocol: EvalProtocol, spec: PolicySpec) -> dict:
    """One policy's Table II result under ``protocol`` (its task and run are the policy's).

    Returns:
        ``name``, ``task``, ``course`` (:func:`~legged_traverse.eval.obstacle_ranges.course_fingerprint`) and
        ``evaluate_success``'s result.
    """
    result, _, course = evaluate_success_on_env(protocol.with_policy(spec))
    return {"name": spec.name, "task": spec.task, "course": course, **result}


def evaluate_policies(protocol: EvalProtocol, policies: list[str] | None = None) -> list[dict]:
    """:func:`policy_result` of every policy (run folders or shipped names; default: the shipped teacher, student)."""
    return [policy_result(protocol, spec) for spec in resolve_policies(policies)]


def paper_value(paper_row: str | None, metric: str, obstacle: str) -> float | None:
    """The paper's Table II number of ``paper_row`` (None: no such row, or a type the paper does not have)."""
    row = PAPER_TABLE2.get(paper_row or "")
    if row is None or obstacle not in PAPER_COLUMNS:
        return None
    return row[metric][PAPER_COLUMNS.index(obstacle)]


def table_rows(results: list[dict]) -> list[dict]:
    """One row per (policy, obstacle type) of ``results`` (each: ``name``, ``task``, ``per_type``), in CSV_FIELDS."""
    rows = []
    for result in results:
        paper_row = PAPER_ROW_OF_TASK.get(result["task"], "")
        for obstacle, stats in result["per_type"].items():
            rows.append(
                {
                    "policy": result["name"],
                    "task": result["task"],
                    "paper_row": paper_row,
                    "obstacle": obstacle,
                    **{k: stats[k] for k in ("success_rate", "mean_displacement", "fall_rate", "envs")},
                }
            )
    return rows


def write_csv(rows: list[dict], path: str) -> None:
    """``rows`` (from :func:`table_rows`) as CSV with a header line."""
    report_files.write_csv(rows, CSV_FIELDS, path)


def markdown(rows: list[dict], header: list[str]) -> str:
    """Table II as markdown.

    First the ``header`` lines (run settings), then per metric one line per policy with each type's value and, in
    brackets, the paper's number for the row the policy's task reproduces.
    """
    policies = list(dict.fromkeys(r["policy"] for r in rows))
    obstacles = list(dict.fromkeys(r["obstacle"] for r in rows))
    cell = {(r["policy"], r["obstacle"]): r for r in rows}
    lines = ["# Table II: success rate and mean displacement per obstacle type", "", *header, ""]
    lines += ["Each cell: this run (the paper's Table II number of the same row in brackets; - where it has none).", ""]
    for metric in METRICS:
        lines += [f"## {METRIC_TITLES[metric].capitalize()}", ""]
        lines.append("| policy | task | paper row | " + " | ".join(obstacles) + " |")
        lines.append("|" + "---|" * (3 + len(obstacles)))
        for policy in policies:
            first = next(r for r in rows if r["policy"] == policy)
            cells = [_cell(cell.get((policy, o)), metric) for o in obstacles]
            lines.append(f"| {policy} | {first['task']} | {first['paper_row'] or '-'} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def _cell(row: dict | None, metric: str) -> str:
    if row is None:
        return "-"
    paper = paper_value(row["paper_row"], metric, row["obstacle"])
    digits = 2 if metric == "success_rate" else 3
    return f"{row[metric]:.{digits}f} ({paper:.{digits}f})" if paper is not None else f"{row[metric]:.{digits}f} (-)"


def plot(rows: list[dict], path: str, title: str = "", record: dict | None = None) -> None:
    """Save a grouped bar chart of ``rows`` to ``path``.

    Per metric one panel, per obstacle type a group, one bar per policy, the paper's number of the policy's row as a
    black tick on its bar.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    policies = list(dict.fromkeys(r["policy"] for r in rows))
    obstacles = list(dict.fromkeys(r["obstacle"] for r in rows))
    cell = {(r["policy"], r["obstacle"]): r for r in rows}
    width = 0.8 / max(1, len(policies))
    fig, axes = plt.subplots(1, len(METRICS), figsize=(5.5 * len(METRICS), 4), squeeze=False)
    for ax, metric in zip(axes[0], METRICS, strict=True):
        for k, policy in enumerate(policies):
            xs = [i + (k - (len(policies) - 1) / 2) * width for i in range(len(obstacles))]
            here = [cell.get((policy, o)) for o in obstacles]
            ax.bar(xs, [r[metric] if r else 0.0 for r in here], width, label=policy)
            for x, r in zip(xs, here, strict=True):
                paper = paper_value(r["paper_row"], metric, r["obstacle"]) if r else None
                if paper is not None:
                    ax.hlines(paper, x - width / 2, x + width / 2, colors="black", linewidth=2)
        ax.set_xticks(range(len(obstacles)), obstacles)
        ax.set_ylim(0.0, 1.05)
        ax.set_title(METRIC_TITLES[metric] + " (black: the paper's Table II)")
    axes[0][0].legend(loc="lower left", fontsize=8)
    report_files.save_figure(fig, path, title, record)
