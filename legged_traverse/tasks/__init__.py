"""The built-in tasks, one package each; each package lists its tasks in ``TASKS``.

:data:`legged_traverse.registry.task_registry` reads :data:`BUILTIN_TASKS` on its first look-up by name, so the
packages name no registry.

* :mod:`legged_traverse.tasks.flat`: ``go2_flat``, velocity tracking on flat ground.
* :mod:`legged_traverse.tasks.traverse`: ``go2_traverse`` (the teacher) and ``go2_traverse_student``, walking into
  obstacles the robot cannot see, and Table II's variants.
"""

from legged_traverse.tasks import flat, traverse

# task name -> (env class, env config class, train config class)
BUILTIN_TASKS: dict[str, tuple[type, type, type]] = {**flat.TASKS, **traverse.TASKS}
