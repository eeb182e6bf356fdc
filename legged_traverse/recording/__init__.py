"""Rollout recordings for rerun; see :mod:`legged_traverse.recording.rerun_recorder`."""
