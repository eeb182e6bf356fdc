"""rsl-rl-lib's OnPolicyRunner with atomic checkpoints and one-line errors for unusable checkpoints."""

from __future__ import annotations

import os

import torch
from rsl_rl.runners import OnPolicyRunner

from legged_traverse.utils.io import atomic_torch_save


class CheckpointError(RuntimeError):
    """A checkpoint that cannot be used: missing, unreadable, or made for other networks."""


def load_checkpoint_file(path: str, map_location: str | None = None, required_key: str = "actor_state_dict") -> dict:
    """Read a checkpoint with a clear error for a missing, corrupt or foreign file (one without ``required_key``)."""
    if not os.path.isfile(path):
        raise CheckpointError(f"checkpoint not found: {path}")
    try:
        loaded = torch.load(path, weights_only=False, map_location=map_location)
    except Exception as e:  # torch raises many types for truncated / non-zip / pickle-corrupt files
        raise CheckpointError(f"checkpoint {path} is corrupt or not a torch file ({type(e).__name__})") from None
    if not isinstance(loaded, dict) or required_key not in loaded:
        raise CheckpointError(f"checkpoint {path} is not the right kind of rsl-rl checkpoint (no {required_key})")
    return loaded


def _mismatch_summary(model: torch.nn.Module, state: dict) -> str:
    own = model.state_dict()
    missing = sorted(set(own) - set(state))
    unexpected = sorted(set(state) - set(own))
    shapes = [
        f"{k} {tuple(state[k].shape)} vs {tuple(v.shape)}"
        for k, v in own.items()
        if k in state and tuple(state[k].shape) != tuple(v.shape)
    ]
    parts = []
    if shapes:
        parts.append("shape mismatch: " + "; ".join(shapes[:3]))
    if missing:
        parts.append("missing: " + ", ".join(missing[:3]))
    if unexpected:
        parts.append("unexpected: " + ", ".join(unexpected[:3]))
    return " | ".join(parts) or "unknown difference"


class LeggedRunnerMixin:
    """What every legged_traverse runner adds to rsl-rl's: atomic checkpoints (a crash never leaves a half-written
    file) and torchrun set-up that also works on CPU ranks (gloo)."""

    def _configure_multi_gpu(self) -> None:
        """rsl-rl's torchrun set-up, with the gloo backend for CPU ranks (CI) and NCCL for ``cuda:<local_rank>``."""
        self.gpu_world_size = int(os.getenv("WORLD_SIZE", "1"))
        self.is_distributed = self.gpu_world_size > 1
        if not self.is_distributed:
            self.gpu_local_rank = self.gpu_global_rank = 0
            self.cfg["multi_gpu"] = None
            return
        self.gpu_local_rank = int(os.getenv("LOCAL_RANK", "0"))
        self.gpu_global_rank = int(os.getenv("RANK", "0"))
        self.cfg["multi_gpu"] = {
            "global_rank": self.gpu_global_rank,
            "local_rank": self.gpu_local_rank,
            "world_size": self.gpu_world_size,
        }
        on_cuda = str(self.device).startswith("cuda")
        if on_cuda and self.device != f"cuda:{self.gpu_local_rank}":
            raise ValueError(f"rank {self.gpu_global_rank} must run on cuda:{self.gpu_local_rank}, not {self.device}")
        if not torch.distributed.is_initialized():
            torch.distributed.init_process_group(
                backend="nccl" if on_cuda else "gloo", rank=self.gpu_global_rank, world_size=self.gpu_world_size
            )
        if on_cuda:
            torch.cuda.set_device(self.gpu_local_rank)

    def save(self, path: str, infos: dict | None = None) -> None:
        saved = self.alg.save()
        saved["iter"] = self.current_learning_iteration
        saved["infos"] = infos
        atomic_torch_save(saved, path)
        self.logger.save_model(path, self.current_learning_iteration)


class LeggedOnPolicyRunner(LeggedRunnerMixin, OnPolicyRunner):
    """OnPolicyRunner with :class:`LeggedRunnerMixin`, whose ``load`` names the mismatched network instead of
    failing deep inside ``load_state_dict``."""

    def load(
        self, path: str, load_cfg: dict | None = None, strict: bool = True, map_location: str | None = None
    ) -> dict:
        loaded = load_checkpoint_file(path, map_location=map_location)
        for part, model in (("actor", self.alg.get_policy()), ("critic", getattr(self.alg, "_raw_critic", None))):
            key = f"{part}_state_dict"
            if model is None or key not in loaded or (load_cfg is not None and not load_cfg.get(part)):
                continue
            try:
                model.load_state_dict(loaded[key], strict=strict)
            except RuntimeError:
                diff = _mismatch_summary(model, loaded[key])
                raise CheckpointError(
                    f"checkpoint {path}: the {part} network does not match the config ({diff})"
                ) from None
        if self.alg.load(loaded, load_cfg, strict):
            self.current_learning_iteration = loaded["iter"]
        return loaded["infos"]
