"""Collision-estimator accuracy over evaluation rollouts.

Per policy, obstacle type and link: precision, recall and F1 of ĉ_t (thresholded at 0.5) against the labels c_t,
booked over every step still in its env's first episode.

:func:`estimator_counts` rolls a policy out and books the counts; :func:`accuracy_rows` scores them
(:mod:`~legged_traverse.eval.estimator_metrics`); :func:`policy_accuracy` does both for one policy under an
:class:`EvalProtocol`; ``write_csv``, ``markdown`` and ``plot`` write them out.
"""

from __future__ import annotations

import torch

from legged_traverse.eval import report_files
from legged_traverse.eval.estimator_metrics import add_counts, confusion_counts, scores
from legged_traverse.eval.latent import collision_logits, first_episode_taps, history_length, load_models
from legged_traverse.eval.obstacle_ranges import ranges_cfgs
from legged_traverse.eval.policies import PolicySpec
from legged_traverse.eval.protocol import EvalProtocol

ALL_TYPES = "all"  # the row over every obstacle type
CSV_FIELDS = ("policy", "history_length", "obstacle", "link", "precision", "recall", "f1", "positives", "samples")
LABELS_GROUP = "collision_labels"


def estimator_counts(env, model, steps: int, threshold: float = 0.5) -> dict:
    """Roll ``model`` out for ``steps`` steps and book the collision estimate's confusion counts.

    Per obstacle type of ``env.course``: the summed confusion counts of ĉ_t > ``threshold`` against c_t (the
    observation's ``collision_labels``) and the number of samples (env steps).

    Returns:
        ``{"counts": {type: counts}, "samples": {type: int}}``.

    Raises:
        ValueError: a threshold outside (0, 1), or observations without collision labels.
    """
    if not 0.0 < threshold < 1.0:
        raise ValueError(f"threshold must be in (0, 1), got {threshold}")
    names = list(env.course.names)
    type_idx = env.course.type_idx
    totals: dict[str, dict | None] = {name: None for name in names}
    samples = dict.fromkeys(names, 0)

    def on_step(obs, alive):
        if LABELS_GROUP not in obs:
            raise ValueError(f"the observations have no {LABELS_GROUP!r} group to score the estimator against")
        predicted = torch.sigmoid(collision_logits(model, obs)) > threshold
        labels = obs[LABELS_GROUP] > 0.5
        for k, name in enumerate(names):
            mine = alive & (type_idx == k)
            totals[name] = add_counts(totals[name], confusion_counts(predicted[mine], labels[mine]))
            samples[name] += int(mine.sum())

    first_episode_taps(env, model, steps, on_step)
    return {"counts": totals, "samples": samples}


def policy_accuracy(protocol: EvalProtocol, spec: PolicySpec) -> tuple[list[dict], str]:
    """The estimator's :func:`accuracy_rows` of one policy under ``protocol`` (its task and run are the policy's).

    Returns:
        (the rows, the checkpoint's path).
    """
    one = protocol.with_policy(spec)
    env, actor, _, path, steps = load_models(one, *ranges_cfgs(one))
    booked = estimator_counts(env, actor, steps)
    return accuracy_rows(spec.name, history_length(spec.train_cfg), booked, list(env.link_names)), path


def accuracy_rows(policy: str, history_length: int, booked: dict, link_names: list[str]) -> list[dict]:
    """One CSV row per (obstacle type, link) of ``estimator_counts``' output, plus the ``all`` rows over every type."""
    counts = dict(booked["counts"])
    samples = dict(booked["samples"])
    total = None
    for c in counts.values():
        total = add_counts(total, c)
    counts[ALL_TYPES], samples[ALL_TYPES] = total, sum(samples.values())
    rows = []
    for obstacle, c in counts.items():
        s = scores(c)
        for j, link in enumerate(link_names):
            rows.append(
                {
                    "policy": policy,
                    "history_length": history_length,
                    "obstacle": obstacle,
                    "link": link,
                    "precision": round(s["precision"][j], 4),
                    "recall": round(s["recall"][j], 4),
                    "f1": round(s["f1"][j], 4),
                    "positives": int(c["positives"][j]),
                    "samples": samples[obstacle],
                }
            )
    return rows


def write_csv(rows: list[dict], path: str) -> None:
    """``rows`` (from :func:`accuracy_rows`) as CSV with a header line."""
    report_files.write_csv(rows, CSV_FIELDS, path)


def markdown(rows: list[dict], header: list[str]) -> str:
    """Per policy a table: one line per link, per obstacle type precision / recall / F1 and the labelled positives."""
    lines = ["# Collision-estimator accuracy: precision / recall / F1 per link and obstacle type", "", *header, ""]
    lines += [
        "ĉ_t thresholded at 0.5 against the labels c_t, over every step of each robot's first episode. Each cell: "
        "precision / recall / F1 (positives: steps with the link labelled in collision). A score with a zero "
        "denominator is 0.",
        "",
    ]
    for policy in dict.fromkeys(r["policy"] for r in rows):
        mine = [r for r in rows if r["policy"] == policy]
        obstacles = list(dict.fromkeys(r["obstacle"] for r in mine))
        cell = {(r["obstacle"], r["link"]): r for r in mine}
        samples = ", ".join(f"{o} {cell[o, mine[0]['link']]['samples']}" for o in obstacles)
        lines += [f"## {policy} (collision-estimator history: {mine[0]['history_length']} steps)", ""]
        lines += [f"Samples (env steps): {samples}.", ""]
        lines.append("| link | " + " | ".join(f"{o} P / R / F1 (positives)" for o in obstacles) + " |")
        lines.append("|" + "---|" * (1 + len(obstacles)))
        for link in dict.fromkeys(r["link"] for r in mine):
            cells = [_cell(cell[o, link]) for o in obstacles]
            lines.append(f"| {link} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def _cell(r: dict) -> str:
    return f"{r['precision']:.2f} / {r['recall']:.2f} / {r['f1']:.2f} ({r['positives']})"


def plot(rows: list[dict], path: str, title: str = "", record: dict | None = None) -> None:
    """F1 per link: one panel per obstacle type (and ``all``), one bar per policy labelled by its history length."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    policies = list(dict.fromkeys(r["policy"] for r in rows))
    obstacles = list(dict.fromkeys(r["obstacle"] for r in rows))
    links = list(dict.fromkeys(r["link"] for r in rows))
    cell = {(r["policy"], r["obstacle"], r["link"]): r for r in rows}
    width = 0.8 / max(1, len(policies))
    fig, axes = plt.subplots(len(obstacles), 1, figsize=(max(8, 0.55 * len(links)), 2.2 * len(obstacles)))
    axes = list(axes) if len(obstacles) > 1 else [axes]
    for ax, obstacle in zip(axes, obstacles, strict=True):
        for k, policy in enumerate(policies):
            xs = [i + (k - (len(policies) - 1) / 2) * width for i in range(len(links))]
            here = [cell[policy, obstacle, link] for link in links]
            label = f"{policy} (history {here[0]['history_length']})"
            ax.bar(xs, [r["f1"] for r in here], width, label=label)
        ax.set_ylim(0.0, 1.05)
        ax.set_ylabel(f"F1, {obstacle}")
        ax.set_xticks(range(len(links)), links if ax is axes[-1] else [""] * len(links), rotation=60, fontsize=7)
    axes[0].legend(fontsize=7, loc="upper center")
    report_files.save_figure(fig, path, title, record)
