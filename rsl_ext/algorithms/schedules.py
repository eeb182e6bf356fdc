"""Named coefficient schedules, constant or linear in the iteration.

A schedule is a number (constant) or ``{"start": v0, "end": v1, "start_iter": i0, "end_iter": i1}`` (linear from v0
at i0 to v1 at i1, constant outside). Named keys, never positional lists.
"""

from __future__ import annotations

_KEYS = {"start", "end", "start_iter", "end_iter"}


def validate_schedule(name: str, spec) -> None:
    """Raise ValueError for a schedule that is neither a number nor a complete, ordered linear dict."""
    if isinstance(spec, (int, float)):
        return
    if not isinstance(spec, dict):
        raise ValueError(f"schedule {name!r} must be a number or a dict with keys {sorted(_KEYS)}, got {spec!r}")
    if set(spec) != _KEYS:
        raise ValueError(f"schedule {name!r} needs exactly the keys {sorted(_KEYS)}, got {sorted(spec)}")
    if spec["end_iter"] < spec["start_iter"]:
        raise ValueError(f"schedule {name!r}: end_iter {spec['end_iter']} is before start_iter {spec['start_iter']}")


def schedule_value(spec, iteration: int) -> float:
    """Value of a schedule at ``iteration``."""
    if isinstance(spec, (int, float)):
        return float(spec)
    i0, i1 = spec["start_iter"], spec["end_iter"]
    if iteration <= i0 or i1 == i0:
        return float(spec["start"] if iteration <= i0 else spec["end"])
    if iteration >= i1:
        return float(spec["end"])
    f = (iteration - i0) / (i1 - i0)
    return float(spec["start"] + f * (spec["end"] - spec["start"]))
