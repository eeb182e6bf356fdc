"""Table II: ``python -m legged_traverse.scripts.table2 [--policies RUN_OR_SHIPPED_NAME ...]``.

Every policy (default: the shipped teacher and student) gets the same course and seed: ``--num_envs`` robots
(default 4096 on CUDA, 64 on the CPU), one ``--episode_s`` episode each (10 s) at the test ranges, scored as
``evaluate`` scores them (success rate, mean displacement per obstacle type). Writes ``table2.md`` (the paper's
numbers beside), ``table2.csv`` and the grouped bar chart ``table2.png`` to a new ``logs/analysis/<date>_table2/``
(or ``--out_dir``; ``--out_dir docs/results`` refreshes the committed files), with their provenance (commit, command,
seed, device, card) in the markdown, the PNG and the folder's ``provenance.json``. Prints one JSON line per policy
on stdout and every path written on stderr.
"""

from __future__ import annotations

import json
import os
import sys

import legged_traverse
from legged_traverse.eval import table2
from legged_traverse.eval.analysis_args import analysis_parser, analysis_protocol, outputs, protocol_lines
from legged_traverse.eval.policies import resolve_policies
from legged_traverse.utils.cli import one_line_errors


def build_parser():
    """table2's arguments: the policies, the protocol and the output folder."""
    return analysis_parser("Table II: success rate and displacement per policy and obstacle type.")


@one_line_errors
def main(argv: list[str] | None = None) -> list[dict]:
    """Evaluate every policy on one course and write Table II; returns each policy's result."""
    args = build_parser().parse_args(argv)
    protocol = analysis_protocol(args)
    out = outputs(args, "table2", argv)
    results, courses = [], {}
    for spec in resolve_policies(args.policies):
        result = table2.policy_result(protocol, spec)
        print(json.dumps(result))
        results.append(result)
        courses[spec.name] = result["course"]
    if len(set(courses.values())) > 1:
        print(f"warning: the policies saw different courses: {courses}", file=sys.stderr)
    rows = table2.table_rows(results)
    header = protocol_lines(protocol, record=out.record) + [
        f"- Course fingerprint per policy (type and level of every robot): {courses}.",
        *(f"- {r['name']}: `{os.path.relpath(r['checkpoint'], legged_traverse.ROOT_DIR)}`" for r in results),
    ]
    with open(out.path("table2.md"), "w") as f:
        f.write(table2.markdown(rows, header))
    table2.write_csv(rows, out.path("table2.csv"))
    table2.plot(rows, out.path("table2.png"), title=protocol_lines(protocol)[0][2:], record=out.record)
    out.finish()
    return results


if __name__ == "__main__":
    main()
