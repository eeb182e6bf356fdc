"""PPO plus the teacher's supervised losses for its estimators.

The losses are BCE for the collision estimator, MSE for the velocity estimator, and ROA (regularized online
adaptation) for the privileged estimator.

rsl-rl's ``PPO.update`` has no hook for extra losses, so by default the auxiliary losses get their own pass over the
same rollout (before PPO's pass, which clears the storage) with their own optimizer. With ``aux_cfg["fused"]`` they
are added to PPO's loss instead, from the same actor forward pass of each PPO mini-batch (see :class:`_FusedAux`):
one forward and one backward per mini-batch, PPO's optimizer, epochs, mini-batches and gradient clipping (the aux
``learning_rate``, ``num_epochs``, ``num_mini_batches`` and ``max_grad_norm`` are then unused). With every
coefficient at zero the auxiliary losses are skipped and the update is exactly rsl-rl's PPO.

The actor must expose ``get_latent(obs)`` filling ``actor.aux`` with ``collision_logits``, ``velocity``,
``priv_latent`` (e_t) and ``priv_estimate`` (ê_t) — :class:`rsl_ext.models.TeacherModel` does. An actor without a
collision estimator (``actor.collision_estimator is None``, the "w/o Col" ablation) has no BCE loss and needs
``collision_coef = 0``.
"""

from __future__ import annotations

from itertools import chain

import torch
import torch.nn.functional as F
from rsl_rl.algorithms import PPO

from rsl_ext.algorithms.collision_counts import confusion_counts
from rsl_ext.algorithms.reward_normalization import ReturnScaler
from rsl_ext.algorithms.schedules import schedule_value, validate_schedule

DEFAULT_AUX = {
    "collision_coef": 1.0,  # BCE(ĉ_t, c_t)
    "collision_pos_weight": 1.0,  # weight of the (rare) positive class in the BCE
    "velocity_coef": 1.0,  # MSE(v̂_t, v_t)
    "roa_estimator_coef": 1.0,  # ||ê_t - sg(e_t)||²: the estimator follows the encoder
    "roa_regularizer": {"start": 0.0, "end": 1.0, "start_iter": 0, "end_iter": 2000},  # λ ||e_t - sg(ê_t)||²
    "learning_rate": 1.0e-3,
    "num_epochs": 1,
    "num_mini_batches": 4,
    "max_grad_norm": 1.0,
    "collision_labels_group": "collision_labels",
    "velocity_labels_group": "base_velocity",
    "fused": False,  # add the losses to PPO's loss in PPO's own forward pass, instead of a pass of their own
}


class PPOAux(PPO):
    """rsl-rl PPO with the auxiliary estimator losses (see module doc). ``aux_cfg`` overrides :data:`DEFAULT_AUX`.

    ``reward_normalization``: divide the rewards PPO learns from by a running std of the discounted return
    (:class:`~rsl_ext.algorithms.reward_normalization.ReturnScaler`); the runner still logs raw rewards.

    Everything it learns with goes into :meth:`save`: the auxiliary optimizer, the update counter that the ROA
    schedule runs on, and the reward normaliser's moments.
    """

    def __init__(
        self,
        actor,
        critic,
        storage,
        aux_cfg: dict | None = None,
        reward_normalization: bool = False,
        fused_optimizer: bool = True,
        **ppo_kwargs,
    ) -> None:
        super().__init__(actor, critic, storage, **ppo_kwargs)
        # On CUDA, Adam's fused kernel: one launch per step for every parameter instead of a few per tensor group,
        # the same update up to rounding (rsl-rl builds the plain one)
        self.fused_optimizer = bool(fused_optimizer) and torch.device(self.device).type == "cuda"
        if self.fused_optimizer and type(self.optimizer) is torch.optim.Adam:
            params = list(dict.fromkeys(chain(self.actor.parameters(), self.critic.parameters())))
            self.optimizer = torch.optim.Adam(params, lr=self.learning_rate, fused=True)
        unknown = sorted(set(aux_cfg or {}) - set(DEFAULT_AUX))
        if unknown:
            raise KeyError(f"unknown aux_cfg key(s) {unknown}; known: {sorted(DEFAULT_AUX)}")
        self.aux_cfg = {**DEFAULT_AUX, **(aux_cfg or {})}
        validate_schedule("roa_regularizer", self.aux_cfg["roa_regularizer"])
        for k in ("collision_coef", "velocity_coef", "roa_estimator_coef"):
            if float(self.aux_cfg[k]) < 0:
                raise ValueError(f"aux_cfg.{k} must be non-negative, got {self.aux_cfg[k]}")
        self.has_collision_estimator = getattr(actor, "collision_estimator", True) is not None
        if not self.has_collision_estimator and float(self.aux_cfg["collision_coef"]) > 0:
            raise ValueError("the actor has no collision estimator: set aux_cfg.collision_coef = 0")
        aux_lr = float(self.aux_cfg["learning_rate"])
        self.aux_optimizer = torch.optim.Adam(self.actor.parameters(), lr=aux_lr, fused=self.fused_optimizer or None)
        self.update_count = 0
        self.estimator_stats: dict[str, torch.Tensor] = {}
        self.reward_scaler = (
            ReturnScaler(storage.num_envs, self.gamma).to(self.device) if reward_normalization else None
        )

    def _active(self, iteration: int) -> bool:
        c = self.aux_cfg
        return any(float(c[k]) > 0 for k in ("collision_coef", "velocity_coef", "roa_estimator_coef")) or (
            schedule_value(c["roa_regularizer"], iteration) > 0
        )

    def update(self) -> dict[str, float]:
        """Run PPO's update with the auxiliary losses (a pass of their own, or fused into PPO's; skipped when all off).

        Returns:
            PPO's mean losses and the mean auxiliary losses.
        """
        if not self._active(self.update_count):
            aux, loss = {}, super().update()
        elif self.aux_cfg["fused"]:
            fused = _FusedAux(self)
            with fused:
                loss = super().update()
            aux = fused.summary()
        else:
            aux = self._aux_update()
            loss = super().update()
        self.update_count += 1
        return {**loss, **aux}

    def _aux_losses(
        self, obs, forward: bool = True
    ) -> tuple[torch.Tensor, dict[str, torch.Tensor], dict[str, torch.Tensor]]:
        """The weighted auxiliary loss, its parts and the estimator statistics of one batch.

        Args:
            obs: The batch's observations (labels included).
            forward: Run the actor's latent pass; ``False`` reads ``actor.aux`` of the forward that just ran.
        """
        c = self.aux_cfg
        if forward:
            self.actor.get_latent(obs)
        out = self.actor.aux
        v_true = obs[c["velocity_labels_group"]]
        mse = F.mse_loss(out["velocity"], v_true)
        e, e_hat = out["priv_latent"], out["priv_estimate"]
        roa_est = (e_hat - e.detach()).pow(2).sum(-1).mean()
        roa_reg = (e - e_hat.detach()).pow(2).sum(-1).mean()
        lam = schedule_value(c["roa_regularizer"], self.update_count)
        losses = {"velocity_mse": mse, "roa_estimator": roa_est, "roa_regularizer": roa_reg}
        terms = [float(c["velocity_coef"]) * mse, float(c["roa_estimator_coef"]) * roa_est, lam * roa_reg]
        if self.has_collision_estimator:
            labels = obs[c["collision_labels_group"]].float()
            pos_weight = torch.full_like(labels[0], float(c["collision_pos_weight"]))
            bce = F.binary_cross_entropy_with_logits(out["collision_logits"], labels, pos_weight=pos_weight)
            losses = {"collision_bce": bce, **losses}
            terms.insert(0, float(c["collision_coef"]) * bce)
        total = sum(terms)  # summed in the same order as before the switch, bit for bit
        with torch.no_grad():
            stats = {
                "vel_se": (out["velocity"] - v_true).pow(2).sum(0),
                "roa_gap": (e_hat - e).norm(dim=-1).sum(),
                "n": torch.tensor(float(v_true.shape[0])),
            }
            if self.has_collision_estimator:
                counts = confusion_counts(out["collision_logits"] > 0.0, labels > 0.5)
                stats.update({k: counts[k].float() for k in ("tp", "fp", "fn")})
        return total, losses, stats

    def _aux_update(self) -> dict[str, float]:
        c = self.aux_cfg
        sums: dict[str, torch.Tensor] = {}
        stats: dict[str, torch.Tensor] = {}
        count = 0
        for batch in self.storage.mini_batch_generator(int(c["num_mini_batches"]), int(c["num_epochs"])):
            total, losses, batch_stats = self._aux_losses(batch.observations)
            self.aux_optimizer.zero_grad()
            total.backward()
            if self.is_multi_gpu:
                self.reduce_parameters()
            torch.nn.utils.clip_grad_norm_(self.actor.parameters(), float(c["max_grad_norm"]))
            self.aux_optimizer.step()
            _accumulate(sums, stats, losses, batch_stats)
            count += 1
        self.estimator_stats = stats
        return _means(sums, count)

    def estimator_metrics(self) -> dict[str, torch.Tensor]:
        """Estimator quality from the last auxiliary pass (empty before the first pass).

        Returns:
            Per-link precision, recall (threshold 0.5) and positive count of the collision estimator (empty tensors
            for an actor without one), velocity RMSE per axis [label units], and the mean ROA gap ||ê − e||.
        """
        s = self.estimator_stats
        if not s:
            return {}
        none = torch.zeros(0)  # an actor without a collision estimator: per-link metrics over no links
        tp, fp, fn = (s.get(k, none) for k in ("tp", "fp", "fn"))
        return {
            "collision_precision": tp / (tp + fp).clamp(min=1.0),
            "collision_recall": tp / (tp + fn).clamp(min=1.0),
            "collision_positives": tp + fn,
            "velocity_rmse": (s["vel_se"] / s["n"]).sqrt(),
            "roa_gap": s["roa_gap"] / s["n"],
        }

    # ------------------------------------------------------------------ rollout
    def process_env_step(self, obs, rewards: torch.Tensor, dones: torch.Tensor, extras: dict) -> None:
        """Store the step as rsl-rl's PPO does, with the rewards scaled first when reward normalisation is on."""
        if self.reward_scaler is not None:
            rewards = self.reward_scaler(rewards, dones)
        super().process_env_step(obs, rewards, dones, extras)

    # ------------------------------------------------------------------ checkpoints
    def save(self) -> dict:
        """Return rsl-rl's saved state plus the auxiliary optimizer, the update counter and the reward scaler."""
        saved = super().save()
        saved["aux_optimizer_state_dict"] = self.aux_optimizer.state_dict()
        saved["aux_update_count"] = self.update_count
        if self.reward_scaler is not None:
            saved["reward_normalizer_state_dict"] = self.reward_scaler.state_dict()
        return saved

    def load(self, loaded_dict: dict, load_cfg: dict | None, strict: bool) -> bool:
        """Run rsl-rl's load, then restore this class's state.

        ``afresh`` lists what the checkpoint did not hold (a checkpoint from before these keys, or a shipped one
        without optimizer state); the update counter then continues from the checkpoint's iteration, what it would
        have been had every earlier chunk kept it.

        Returns:
            rsl-rl's answer: whether the checkpoint's iteration is resumed.
        """
        resumed = super().load(loaded_dict, load_cfg, strict)
        self.afresh: list[str] = []
        with_optimizer = load_cfg is None or load_cfg.get("optimizer")
        if with_optimizer and "aux_optimizer_state_dict" in loaded_dict:
            self.aux_optimizer.load_state_dict(loaded_dict["aux_optimizer_state_dict"])
        else:
            self.afresh.append("the auxiliary optimizer")
        if resumed:
            if "aux_update_count" in loaded_dict:
                self.update_count = int(loaded_dict["aux_update_count"])
            else:
                self.update_count = int(loaded_dict.get("iter", 0))
                self.afresh.append(f"the ROA schedule's update counter (taken as the iteration, {self.update_count})")
        if self.reward_scaler is not None:
            if "reward_normalizer_state_dict" in loaded_dict:
                self.reward_scaler.load_state_dict(loaded_dict["reward_normalizer_state_dict"])
            else:
                self.afresh.append("the reward normaliser")
        return resumed


def _accumulate(sums: dict[str, torch.Tensor], stats: dict[str, torch.Tensor], losses: dict, batch_stats: dict) -> None:
    """Add one mini-batch's losses and statistics to the sums, on the device (no host sync per mini-batch)."""
    for k, v in losses.items():
        sums[k] = sums.get(k, 0.0) + v.detach()
    for k, v in batch_stats.items():
        stats[k] = stats.get(k, 0.0) + v


def _means(sums: dict[str, torch.Tensor], count: int) -> dict[str, float]:
    """The mean of each summed loss over ``count`` mini-batches, read from the device in one transfer."""
    if not sums:
        return {}
    values = (torch.stack([torch.as_tensor(v, dtype=torch.float) for v in sums.values()]) / max(count, 1)).tolist()
    return dict(zip(sums, values, strict=True))


class _FusedAux:
    """Adds the auxiliary loss to PPO's loss while active (a ``with`` block around ``PPO.update``).

    The loss comes from PPO's own actor forward pass, without copying ``PPO.update``.

    Two hooks, both removed on exit: a forward hook on the actor computes the auxiliary loss of each mini-batch from
    ``actor.aux`` of that very forward (and the labels in its observations); PPO's optimizer's ``zero_grad``, which
    ``PPO.update`` calls between its loss and ``loss.backward()``, then back-propagates that loss (keeping the
    shared graph), so PPO's backward adds its gradients to the auxiliary ones: one gradient, one clip, one step.
    """

    def __init__(self, alg: PPOAux) -> None:
        self.alg = alg
        self.pending: torch.Tensor | None = None
        self.sums: dict[str, torch.Tensor] = {}
        self.stats: dict[str, torch.Tensor] = {}
        self.count = 0

    def __enter__(self) -> _FusedAux:
        self._hook = self.alg.actor.register_forward_hook(self._after_forward, with_kwargs=True)
        self._zero_grad = self.alg.optimizer.zero_grad
        self.alg.optimizer.zero_grad = self._zero_grad_then_aux_backward
        return self

    def __exit__(self, *exc) -> None:
        self._hook.remove()
        del self.alg.optimizer.zero_grad  # the instance attribute: the class's method shows again
        self.pending = None

    def _after_forward(self, module, args, kwargs, output) -> None:
        if not torch.is_grad_enabled():
            return  # an inference forward (none in PPO.update today): nothing to learn from
        obs = args[0] if args else kwargs["obs"]
        total, losses, batch_stats = self.alg._aux_losses(obs, forward=False)
        self.pending = total
        _accumulate(self.sums, self.stats, losses, batch_stats)
        self.count += 1

    def _zero_grad_then_aux_backward(self, *args, **kwargs) -> None:
        self._zero_grad(*args, **kwargs)
        if self.pending is not None:
            self.pending.backward(retain_graph=True)  # PPO's loss.backward() follows through the same graph
            self.pending = None

    def summary(self) -> dict[str, float]:
        """Mean auxiliary losses over the mini-batches; the estimator statistics go to ``alg.estimator_stats``."""
        self.alg.estimator_stats = self.stats
        return _means(self.sums, self.count)
