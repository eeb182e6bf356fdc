"""Plot training curves from a run's TensorBoard events.

``python -m legged_traverse.scripts.plot_curves RUN_DIR OUT.png [--tags TAG ...]``; a run resumed over several chunks
plots as one curve when their event files sit in one folder.
"""

from __future__ import annotations

from legged_traverse.utils.cli import new_parser, one_line_errors

DEFAULT_TAGS = ("Train/mean_reward", "/metrics/lin_vel_error", "Train/mean_episode_length")


def plot(run_dir: str, out_png: str, tags=DEFAULT_TAGS, title: str = "") -> dict[str, float]:
    """Write a PNG with one panel per tag; returns each tag's last value."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    ea = EventAccumulator(run_dir)
    ea.Reload()
    present = [t for t in tags if t in ea.Tags()["scalars"]]
    if not present:
        raise FileNotFoundError(f"no TensorBoard scalars {list(tags)} in {run_dir}")
    fig, axes = plt.subplots(1, len(present), figsize=(5 * len(present), 3.6))
    axes = [axes] if len(present) == 1 else axes
    last = {}
    for ax, tag in zip(axes, present, strict=True):
        ev = ea.Scalars(tag)
        ax.plot([e.step for e in ev], [e.value for e in ev])
        ax.set_xlabel("PPO iteration")
        ax.set_title(tag)
        ax.grid(alpha=0.3)
        last[tag] = ev[-1].value
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out_png, dpi=110)
    return last


def build_parser():
    """The arguments of plot_curves: the run, the picture to write, its title and the tags."""
    p = new_parser(__doc__.splitlines()[0])
    p.add_argument("run_dir", help="a run folder with TensorBoard event files")
    p.add_argument("out_png", help="the picture to write")
    p.add_argument("--title", default="", help="the figure's title (default: none)")
    p.add_argument("--tags", nargs="+", default=list(DEFAULT_TAGS), help="TensorBoard scalar tags, one panel each")
    return p


@one_line_errors
def main(argv: list[str] | None = None) -> None:
    """Parse ``argv`` (default: ``sys.argv``), plot the run's curves and print each tag's last value."""
    a = build_parser().parse_args(argv)
    print(plot(a.run_dir, a.out_png, tags=a.tags, title=a.title))


if __name__ == "__main__":
    main()
