"""Task registry: a task name maps to (env class, env config class, train config class).

Classes, not instances, are registered: every ``make_env`` / ``make_train_cfg`` builds a fresh config instance,
so edits made by one caller (play.py shrinking num_envs, a test) never leak into another.

The built-in tasks (:data:`legged_traverse.tasks.BUILTIN_TASKS`) are registered on the first look-up by name, beside
the tasks registered before it: a task registered under a built-in name replaces the built-in, whether before or after.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class TaskSpec:
    """What a task name stands for: its env class and its env and train config classes."""

    env_class: type
    env_cfg_class: type
    train_cfg_class: type


class UnknownTaskError(KeyError):
    """A task name that is not registered; the message lists the registered ones."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0])


class TaskRegistry:
    """Task names mapped to their :class:`TaskSpec`; the built-in tasks are loaded on the first look-up."""

    def __init__(self) -> None:
        self._tasks: dict[str, TaskSpec] = {}
        self._builtin_loaded = False

    def _load_builtin(self) -> None:
        if not self._builtin_loaded:
            self._builtin_loaded = True
            from legged_traverse.tasks import BUILTIN_TASKS

            for name, classes in BUILTIN_TASKS.items():
                self._tasks.setdefault(name, TaskSpec(*classes))  # a task registered before keeps its name

    def register(self, name: str, env_class: type, env_cfg_class: type, train_cfg_class: type) -> None:
        """Register (or replace) a task under ``name``.

        Raises:
            TypeError: if any of the three is an instance, not a class.
        """
        if not all(isinstance(c, type) for c in (env_class, env_cfg_class, train_cfg_class)):
            raise TypeError(f"task {name!r}: register classes, not instances")
        self._tasks[name] = TaskSpec(env_class, env_cfg_class, train_cfg_class)

    @property
    def names(self) -> list[str]:
        """The registered task names, sorted."""
        self._load_builtin()
        return sorted(self._tasks)

    def spec(self, name: str) -> TaskSpec:
        """The :class:`TaskSpec` of ``name``.

        Raises:
            UnknownTaskError: if no task is registered under ``name``.
        """
        self._load_builtin()
        if name not in self._tasks:
            raise UnknownTaskError(f"unknown task {name!r}; registered tasks: {', '.join(self.names)}")
        return self._tasks[name]

    def make_cfgs(self, name: str):
        """Fresh (env_cfg, train_cfg) instances of the task's config classes."""
        from legged_traverse.utils.config import instantiate

        spec = self.spec(name)
        return instantiate(spec.env_cfg_class), instantiate(spec.train_cfg_class)

    def make_env(self, name: str, env_cfg=None, device: str = "cpu", verbose: bool = True):
        """Build the task's env (from ``env_cfg`` if given, else a fresh default config)."""
        spec = self.spec(name)
        if env_cfg is None:
            env_cfg, _ = self.make_cfgs(name)
        return spec.env_class(env_cfg, device=device, verbose=verbose)


task_registry = TaskRegistry()
