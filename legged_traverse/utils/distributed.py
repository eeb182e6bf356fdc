"""torchrun integration: which rank this process is, and the device and seed it gets."""

from __future__ import annotations

import os
from dataclasses import dataclass

import torch


@dataclass(frozen=True)
class RankInfo:
    """This process's place among the torchrun processes.

    Attributes:
        world_size: Number of processes (1 without torchrun).
        rank: Global rank of this process.
        local_rank: Rank on this host, which picks the GPU.
    """

    world_size: int
    rank: int
    local_rank: int

    @property
    def is_main(self) -> bool:
        """Whether this is rank 0, the process that logs and saves."""
        return self.rank == 0

    @property
    def distributed(self) -> bool:
        """Whether more than one process takes part."""
        return self.world_size > 1


def rank_info(requested: bool) -> RankInfo:
    """Read torchrun's environment. ``requested`` (``--distributed``) without torchrun is a user error.

    Raises:
        ValueError: ``--distributed`` given but WORLD_SIZE/RANK are not set (not started by torchrun).
    """
    world = int(os.getenv("WORLD_SIZE", "1"))
    if requested and "RANK" not in os.environ:
        raise ValueError("--distributed needs torchrun: torchrun --nproc_per_node=K train.py --task ... --distributed")
    return RankInfo(world_size=world, rank=int(os.getenv("RANK", "0")), local_rank=int(os.getenv("LOCAL_RANK", "0")))


def rank_device(info: RankInfo, requested: str | None) -> str | None:
    """Each rank owns one GPU, ``cuda:<local_rank>``; ``--device cpu`` keeps every rank on the CPU (gloo)."""
    if not info.distributed or (requested and requested.startswith("cpu")):
        return requested
    if not torch.cuda.is_available():
        return "cpu"
    if info.local_rank >= torch.cuda.device_count():
        raise ValueError(f"local rank {info.local_rank} has no GPU ({torch.cuda.device_count()} visible)")
    return f"cuda:{info.local_rank}"


def shutdown() -> None:
    """Destroy the default process group, if one was initialised."""
    if torch.distributed.is_available() and torch.distributed.is_initialized():
        torch.distributed.destroy_process_group()
