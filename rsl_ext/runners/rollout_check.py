"""The check that an iteration's rollout is finite, read on the host once per iteration instead of once per step."""

from __future__ import annotations

import torch


def nonfinite_rollout_parts(storage) -> list[str]:
    """The parts of a rollout storage (observation groups, rewards) holding NaN or Inf; empty when all are finite.

    One host read for the whole rollout: rsl-rl's own ``check_nan`` reads every observation group and the rewards at
    every step (9 host syncs a step on go2_traverse), which stalls a GPU's queue 24 times an iteration.
    """
    parts = {f"observation group '{k}'": v for k, v in storage.observations.items()}
    parts["rewards"] = storage.rewards
    flags = torch.stack([torch.isfinite(v).all() for v in parts.values()])
    if bool(flags.all()):
        return []
    return [name for name, ok in zip(parts, flags.tolist(), strict=True) if not ok]


def check_rollout_finite(storage, iteration: int, cause: BaseException | None = None) -> None:
    """Raise ``ValueError`` naming the non-finite parts of update ``iteration``'s rollout, if any.

    ``cause``: the error the update raised, if it did; it is chained to this one.
    """
    bad = nonfinite_rollout_parts(storage)
    if bad:
        raise ValueError(
            f"the rollout of update {iteration} holds NaN or Inf in: {', '.join(bad)} (the env's step or reset made "
            "them; the update is not saved)"
        ) from cause
