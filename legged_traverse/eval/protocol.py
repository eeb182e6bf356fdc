"""What one evaluation of one policy runs under, as explicit parameters: :class:`EvalProtocol`.

The library (``evaluate_success``, Table II, the speed sweep, the estimator and latent analyses) takes an
``EvalProtocol``; the CLIs build one from their arguments (:meth:`EvalProtocol.from_args`). From a notebook::

    from legged_traverse.eval import EvalProtocol, evaluate_success

    protocol = EvalProtocol.for_policy("go2_traverse_teacher", ranges="test", num_envs=256, device="cuda:0")
    result = evaluate_success(protocol)  # result["per_type"]["crack"]["success_rate"], ...
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from legged_traverse.eval.policies import PolicySpec, resolve_policy
from legged_traverse.utils.run_setup import apply_run_options

EVAL_SPEED = 0.8  # [m/s] the forward command of evaluate and Table II (heading 0, no sideways command)
EVAL_EPISODE_S = 10.0  # [s] one episode per env (the paper's Table II: 10 s)
RANGES = ("train", "test")


@dataclass(frozen=True)
class EvalProtocol:
    """One policy, the course it meets and how long, how fast and where it walks.

    Attributes:
        task: The task the policy was trained on (its run's ``env_cfg.json`` says; :meth:`for_policy` and
            :meth:`with_policy` read it). None only in a protocol for several policies, before :meth:`with_policy`.
        load_run: Its run: a folder name under ``<logs_root>/<experiment>/`` or a path (None: the latest run).
        checkpoint: The checkpoint's iteration (None: the run's latest).
        experiment_name: The folder of the runs under the logs root (None: the task's).
        logs_root: Where ``logs/`` lives (None: the repository's).
        ranges: The obstacle ranges of Table I, ``"train"`` or ``"test"``.
        num_envs: Robots, one episode each (None: the task's).
        seed: Random seed (None: the task's ``train.seed``).
        episode_s: Seconds of the one episode per robot.
        speed: Commanded forward speed [m/s].
        device: Torch device (None: ``cuda:0`` when torch sees one, else ``cpu``).
        settings: Config settings as ``--set`` takes them, e.g. ``("env.obstacles.num_levels=5",)``.
        verbose: Also print what rsl-rl prints while building the runner.
    """

    task: str | None = None
    load_run: str | None = None
    checkpoint: int | None = None
    experiment_name: str | None = None
    logs_root: str | None = None
    ranges: str = "train"
    num_envs: int | None = None
    seed: int | None = None
    episode_s: float = EVAL_EPISODE_S
    speed: float = EVAL_SPEED
    device: str | None = None
    settings: tuple[str, ...] = ()
    verbose: bool = False

    def __post_init__(self) -> None:
        """Raise ValueError for ranges other than ``train`` and ``test``."""
        if self.ranges not in RANGES:
            raise ValueError(f"ranges must be one of {RANGES}, got {self.ranges!r}")
        object.__setattr__(self, "settings", tuple(self.settings))

    @classmethod
    def for_policy(cls, policy: str | PolicySpec, **fields) -> EvalProtocol:
        """The protocol that evaluates ``policy`` (a run folder, a shipped policy's name or a :class:`PolicySpec`).

        Its task and run come from the policy (its latest checkpoint); ``fields`` set the rest.
        """
        spec = policy if isinstance(policy, PolicySpec) else resolve_policy(policy)
        return cls(task=spec.task, load_run=spec.run_dir, **fields)

    def with_policy(self, spec: PolicySpec) -> EvalProtocol:
        """This protocol for another policy: its task, its run folder, its latest checkpoint."""
        return dataclasses.replace(self, task=spec.task, load_run=spec.run_dir, checkpoint=None)

    @classmethod
    def from_args(cls, args) -> EvalProtocol:
        """The protocol of a CLI's parsed arguments: each field from the option of its name, where the script has it.

        ``--set`` gives :attr:`settings`; an option a script lacks keeps the field's default.
        """
        given = {f.name: getattr(args, f.name) for f in dataclasses.fields(cls) if hasattr(args, f.name)}
        given["settings"] = tuple(getattr(args, "set", None) or ())
        given["verbose"] = bool(getattr(args, "verbose", False))
        return cls(**given)

    def task_name(self) -> str:
        """:attr:`task`; raises ValueError for a protocol that names none."""
        if not self.task:
            raise ValueError("the evaluation protocol names no task: give task=, or use EvalProtocol.for_policy")
        return self.task

    def apply(self, env_cfg, train_cfg) -> None:
        """Write the envs, seed, run and settings into fresh config instances and hold them to their ranges.

        The CLIs' way (:func:`~legged_traverse.utils.run_setup.apply_run_options`): the same values, the same errors.

        Raises:
            ValueError: a field or setting outside its declared range (fewer than one env, ...).
            KeyError: a setting of no such config key.
        """
        apply_run_options(env_cfg, train_cfg, self, self.settings)
