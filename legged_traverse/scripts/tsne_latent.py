"""Fig. 6: ``python -m legged_traverse.scripts.tsne_latent [--policy RUN_OR_SHIPPED_NAME]``.

Rolls the student (default: the shipped one) out over one evaluation episode per robot (as ``table2``: test ranges,
seed 1) and embeds with t-SNE, at the same states, its imagined collision-domain latent p̂_t and the teacher's p_t
(the teacher held in the student's checkpoint), coloured by obstacle type: ``tsne_latent.png``, two panels, in a
new ``logs/analysis/<date>_tsne_latent/`` (or ``--out_dir``; ``docs/results`` refreshes the committed figure), with
its provenance. Only states whose collision domain holds some obstacle are embedded
(``--all_states``: every state), at most ``--max_points`` of them.
"""

from __future__ import annotations

from legged_traverse.eval import tsne
from legged_traverse.eval.analysis_args import analysis_parser, analysis_protocol, outputs, protocol_lines
from legged_traverse.eval.policies import resolve_policy
from legged_traverse.utils.cli import one_line_errors
from legged_traverse.utils.declared_ranges import check_options


def build_parser():
    """tsne_latent's arguments: one student (``--policy``), the protocol, the embedding's and the output folder."""
    p = analysis_parser(
        "t-SNE of the student's imagined latent and the teacher's collision-domain latent.", policies=None
    )
    p.add_argument("--policy", default="go2_traverse_student", help="a student's run folder or shipped name")
    p.add_argument("--max_points", type=int, default=3000, help="at most this many states are embedded")
    p.add_argument("--all_states", action="store_true", help="also states whose collision domain is empty")
    return p


@one_line_errors
def main(argv: list[str] | None = None) -> str:
    """Embed the student's and its teacher's latents and save the two-panel figure; returns (and prints) its path.

    Raises:
        ValueError: ``--max_points`` below 5, or a policy that is no student.
    """
    args = build_parser().parse_args(argv)
    protocol = analysis_protocol(args)
    check_options(args)  # --max_points: 5 or more
    spec = resolve_policy(args.policy)
    collected, obstacle_names = tsne.student_latents(protocol, spec, near_only=not args.all_states)
    latents = tsne.subsample(collected, args.max_points, args.seed)
    panels = [
        ("student: imagined latent p̂_t", tsne.embed(latents["imagined"], args.seed)),
        ("teacher: collision-domain latent p_t", tsne.embed(latents["teacher"], args.seed)),
    ]
    out = outputs(args, "tsne_latent", argv)
    path = out.path("tsne_latent.png")
    title = f"{spec.name}, {len(latents['obstacle'])} states. " + protocol_lines(protocol, "of the student")[0][2:]
    tsne.plot(panels, latents["obstacle"], obstacle_names, path, title=title, record=out.record)
    out.finish()
    print(path)
    return path


if __name__ == "__main__":
    main()
