"""The built-in tasks, one package each.

Importing this package registers them all with :data:`legged_traverse.registry.task_registry` (each package's
``__init__`` registers its own tasks).

* :mod:`legged_traverse.tasks.flat`: ``go2_flat``, velocity tracking on flat ground.
* :mod:`legged_traverse.tasks.traverse`: ``go2_traverse`` (the teacher) and ``go2_traverse_student``, walking into
  obstacles the robot cannot see.
"""

import legged_traverse.tasks.flat  # noqa: F401
import legged_traverse.tasks.traverse  # noqa: F401
