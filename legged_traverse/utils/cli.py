"""The scripts' command-line arguments (legged_gym's names, each with its default) and the one-line error guard."""

from __future__ import annotations

import argparse
import functools
import importlib
import importlib.util
import os
import sys

from legged_traverse.utils.run_setup import (  # noqa: F401  (default_device, seed_everything: the scripts' names)
    apply_run_options,
    default_device,
    seed_everything,
)

# Error classes of other packages that are the user's to fix, as "module:Class". They are looked up in sys.modules
# when an error is caught, so this module imports neither package (an error of a module never imported cannot have
# been raised); tests/test_cli.py checks that every name still resolves.
USER_ERROR_CLASSES = (
    "rsl_ext.runners.on_policy_runner:CheckpointError",
    "legged_traverse.sim.warp_sim:SimOverflowError",
)
BUILTIN_USER_ERRORS = (KeyError, ValueError, FileNotFoundError)


def user_error_types() -> tuple[type[BaseException], ...]:
    """Errors that are the user's to fix: printed as one line, exit status 1, no traceback."""
    found = []
    for name in USER_ERROR_CLASSES:
        module, _, cls = name.partition(":")
        if module in sys.modules:
            found.append(getattr(sys.modules[module], cls))
    return BUILTIN_USER_ERRORS + tuple(found)


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """``--help`` with every option's default: argparse's ``(default: X)``, unless the help says it in words.

    An option whose default is ``None`` says in its help what that means; a switch (``store_true``) is off unless
    given; a required option says so.
    """

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if action.required:
            return f"{text} (required)".strip()
        if "default" in text or action.default in (None, False, argparse.SUPPRESS) or action.nargs == 0:
            return text
        return super()._get_help_string(action)


def new_parser(description: str) -> argparse.ArgumentParser:
    """An empty parser whose ``--help`` shows each option's default (:class:`HelpFormatter`)."""
    return argparse.ArgumentParser(description=description, formatter_class=HelpFormatter)


def add_env_args(
    p: argparse.ArgumentParser, task: str = "go2_flat", num_envs: int | None = None, training: bool = False
) -> None:
    """What every script that makes one task's env takes: ``--task --num_envs`` and :func:`add_run_args`."""
    p.add_argument("--task", default=task, help="registered task name")
    p.add_argument(
        "--num_envs",
        type=int,
        default=num_envs,
        help="number of parallel envs" + ("" if num_envs is not None else " (default: the task's)"),
    )
    add_run_args(p, training=training)


def add_run_args(
    p: argparse.ArgumentParser, training: bool = False, seed_help: str = "the task's train.seed, 1"
) -> None:
    """``--seed --device --set --verbose``; ``training``: ``--set`` says it is saved with the run."""
    saved = " Saved in the run's env_cfg.json / train_cfg.json; give it again with --resume." if training else ""
    p.add_argument("--seed", type=int, default=None, help=f"random seed (default: {seed_help})")
    add_device_arg(p)
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one config setting, repeatable: env.<path> or train.<path>, e.g. "
        "env.rewards.feet_air_time.weight=1.0 or train.algorithm.entropy_coef=0.005 (a Python literal, else a "
        f"string; default: none).{saved}",
    )
    add_verbose_arg(p)
    add_import_arg(p)


class ImportModule(argparse.Action):
    """``--import MODULE``: import a user's module as soon as the flag is parsed, before any task is looked up.

    Its tasks (``task_registry.register``) and obstacle types (``Obstacle`` subclasses) register on import, so the
    script finds them. ``MODULE`` is a module name on ``sys.path`` or the path of a ``.py`` file. A module that is not
    found is a user error (one line through :func:`one_line_errors`); an error raised inside the module keeps its
    traceback (it is the module's bug).
    """

    def __call__(self, parser, namespace, value, option_string=None) -> None:
        """Import ``value`` and add it to the namespace's list of imported modules.

        Raises:
            ValueError: no module named ``value`` on ``sys.path``.
            FileNotFoundError: ``value`` ends in ``.py`` and no such file exists.
        """
        try:
            import_user_module(value)
        except ModuleNotFoundError as e:
            if e.name is None or not (value == e.name or value.startswith(e.name + ".")):
                raise  # the module was found, and it imports something missing: its own error
            raise ValueError(
                f"--import {value}: no module named {e.name!r} on sys.path (give a .py file's path, or add its "
                "folder to PYTHONPATH)"
            ) from None
        setattr(namespace, self.dest, [*(getattr(namespace, self.dest, None) or []), value])


def import_user_module(name: str):
    """Import module ``name`` (dotted, on ``sys.path``) or the ``.py`` file at path ``name``; returns the module.

    A file is imported under its base name (``my_tasks.py``: ``my_tasks``), once: importing it again returns the
    module already loaded.

    Raises:
        ModuleNotFoundError: no module of that name.
        FileNotFoundError: no file at that path.
        ValueError: another module of the file's base name is already imported.
    """
    if not name.endswith(".py"):
        return importlib.import_module(name)
    path = os.path.abspath(name)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"--import {name}: no such file")
    module_name = os.path.splitext(os.path.basename(path))[0]
    loaded = sys.modules.get(module_name)
    if loaded is not None:
        if os.path.abspath(getattr(loaded, "__file__", None) or "") == path:
            return loaded
        raise ValueError(f"--import {name}: a module named {module_name!r} is already imported; rename the file")
    spec = importlib.util.spec_from_file_location(module_name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[module_name]  # a failed import leaves no half-made module behind
        raise
    return module


def add_import_arg(p: argparse.ArgumentParser) -> None:
    """``--import MODULE`` (repeatable): a user's module whose tasks and obstacle types the script should know."""
    p.add_argument(
        "--import",
        dest="imports",
        action=ImportModule,
        default=[],
        metavar="MODULE",
        help="import a module of yours first, so that the tasks and obstacle types it registers are found; a module "
        "name on sys.path or a .py file, repeatable (default: none)",
    )


def add_device_arg(p: argparse.ArgumentParser) -> None:
    """``--device``: a torch device, by default the first CUDA device when torch sees one (:func:`default_device`)."""
    p.add_argument("--device", default=None, help="cuda:0 or cpu (default: cuda:0 when available, else cpu)")


def add_logs_root_arg(p: argparse.ArgumentParser) -> None:
    """``--logs_root``: the folder that holds ``logs/``'s runs (and ``analysis/``)."""
    p.add_argument("--logs_root", default=None, help="where logs/ lives (default: the repository's logs/)")


def add_verbose_arg(p: argparse.ArgumentParser) -> None:
    """``--verbose``: also print what rsl-rl prints while building the runner (the networks, the observation sets)."""
    p.add_argument("--verbose", action="store_true", help="also print the networks and observation sets rsl-rl builds")


def add_checkpoint_args(p: argparse.ArgumentParser) -> None:
    """Where a trained checkpoint is found: ``--load_run --checkpoint --experiment_name --logs_root``."""
    p.add_argument(
        "--load_run", default=None, help="run folder name or path (default: the latest run of the experiment)"
    )
    p.add_argument("--checkpoint", type=int, default=None, help="checkpoint iteration (default: the run's latest)")
    p.add_argument(
        "--experiment_name", default=None, help="folder of the runs under logs/ (default: the task's experiment)"
    )
    add_logs_root_arg(p)


def base_parser(description: str) -> argparse.ArgumentParser:
    """Return train.py's parser: legged_gym's arguments plus ``--time_limit``, ``--logs_root`` and ``--set``."""
    p = new_parser(description)
    add_env_args(p, training=True)
    p.add_argument("--headless", action="store_true", help="accepted for legged_gym compatibility (no viewer)")
    add_checkpoint_args(p)
    p.add_argument("--resume", action="store_true", help="resume training from --load_run / --checkpoint")
    p.add_argument("--run_name", default=None, help="suffix of the new run folder's name (default: none)")
    p.add_argument("--max_iterations", type=int, default=None, help="PPO iterations to train (default: the task's)")
    p.add_argument(
        "--time_limit",
        type=float,
        default=None,
        help="seconds of wall clock; the iteration that ends past it is saved and training stops (default: none)",
    )
    return p


def policy_parser(description: str, task: str, num_envs: int) -> argparse.ArgumentParser:
    """The parser of a script that runs a trained policy (play, evaluate, trace_obstacle): no training flags."""
    p = new_parser(description)
    add_env_args(p, task=task, num_envs=num_envs)
    add_checkpoint_args(p)
    return p


def apply_overrides(env_cfg, train_cfg, args) -> None:
    """Apply the CLI's values to fresh config instances (never to the registered classes).

    :func:`~legged_traverse.utils.run_setup.apply_run_options` with the parsed flags and ``--set``: a flag the
    script's parser does not have (e.g. ``--max_iterations`` outside train.py) counts as not given; the numeric
    options and the train config are held to their declared ranges, the env config when the env binds it.
    """
    apply_run_options(env_cfg, train_cfg, args, getattr(args, "set", None) or [])


def one_line_errors(main):
    """Run ``main``; a user error becomes ``error: <message>`` on stderr and exit status 1.

    Set ``LEGGED_TRAVERSE_TRACEBACK=1`` to see the full traceback instead.
    """

    @functools.wraps(main)
    def wrapper(*a, **kw):
        if os.environ.get("LEGGED_TRAVERSE_TRACEBACK"):
            return main(*a, **kw)
        try:
            return main(*a, **kw)
        except user_error_types() as e:  # evaluated when an error is caught
            msg = str(e.args[0]) if isinstance(e, KeyError) and e.args else str(e)
            print(f"error: {msg}", file=sys.stderr)
            sys.exit(1)

    return wrapper
