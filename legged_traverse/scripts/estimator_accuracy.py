"""Collision-estimator accuracy: ``python -m legged_traverse.scripts.estimator_accuracy [--policies RUN ...]``.

Per policy (default: the shipped teacher; e.g. teachers trained on collision-estimator histories of 1, 5, 10 and 20
steps, each labelled by the history its run's config records), obstacle type and link, the precision, recall and F1
of ĉ_t (thresholded at 0.5) against the labels c_t over one evaluation episode per robot (as ``table2``: the same
course and seed for every policy, test ranges). Writes ``estimator_accuracy.md``, ``.csv`` and ``.png`` to a new
``logs/analysis/<date>_estimator_accuracy/`` (or ``--out_dir``; ``docs/results`` refreshes the committed files), with
their provenance, and prints every path written on stderr.
"""

from __future__ import annotations

import os

import legged_traverse
from legged_traverse.eval import estimator_accuracy as accuracy
from legged_traverse.eval.analysis_args import analysis_parser, analysis_protocol, outputs, protocol_lines
from legged_traverse.eval.policies import resolve_policies
from legged_traverse.utils.cli import one_line_errors

DEFAULT_POLICIES = ("go2_traverse_teacher",)


def build_parser():
    """estimator_accuracy's arguments: the policies (default: the shipped teacher), the protocol, the output folder."""
    return analysis_parser(
        "Per-link precision, recall and F1 of the collision estimate, per obstacle type.", policies=DEFAULT_POLICIES
    )


@one_line_errors
def main(argv: list[str] | None = None) -> list[dict]:
    """Score each policy's collision estimator and write the markdown, CSV and figure; returns the CSV rows."""
    args = build_parser().parse_args(argv)
    protocol = analysis_protocol(args)
    out = outputs(args, "estimator_accuracy", argv)
    rows, checkpoints = [], []
    for spec in resolve_policies(args.policies):
        policy_rows, path = accuracy.policy_accuracy(protocol, spec)
        rows += policy_rows
        checkpoints.append(f"- {spec.name}: `{os.path.relpath(path, legged_traverse.ROOT_DIR)}`")
    with open(out.path("estimator_accuracy.md"), "w") as f:
        f.write(accuracy.markdown(rows, protocol_lines(protocol, record=out.record) + checkpoints))
    accuracy.write_csv(rows, out.path("estimator_accuracy.csv"))
    accuracy.plot(rows, out.path("estimator_accuracy.png"), title=protocol_lines(protocol)[0][2:], record=out.record)
    out.finish()
    return rows


if __name__ == "__main__":
    main()
