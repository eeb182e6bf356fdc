"""PPOAux with ``aux_cfg["fused"]``: the auxiliary losses ride on PPO's own forward pass, and on one batch the fused
gradient is the two-pass version's aux gradient plus its PPO gradient."""

from __future__ import annotations

import copy
import math

import torch
from test_teacher import ZERO, DummyEnv, run, train_cfg

from rsl_ext.runners import LeggedOnPolicyRunner

ONE_BATCH = {"num_epochs": 1, "num_mini_batches": 1, "max_grad_norm": 1e9}


def one_batch_cfg(fused: bool) -> dict:
    cfg = train_cfg(aux={**ONE_BATCH, "fused": fused})
    cfg["algorithm"].update(num_learning_epochs=1, num_mini_batches=1, max_grad_norm=1e9)  # no clipping
    return cfg


def rollout(runner) -> None:
    alg, env = runner.alg, runner.env
    obs = env.get_observations()
    with torch.inference_mode():
        for _ in range(runner.cfg["num_steps_per_env"]):
            obs, rewards, dones, extras = env.step(alg.act(obs))
            alg.process_env_step(obs, rewards, dones, extras)
        alg.compute_returns(obs)


def gradients_of_update(alg, optimizer_names: tuple[str, ...]) -> dict[str, dict[str, torch.Tensor]]:
    """Run ``alg.update()`` with each named optimizer's ``step`` replaced by a copy of the gradients it would apply."""
    grads: dict[str, dict[str, torch.Tensor]] = {}
    params = dict(alg.actor.named_parameters()) | {f"critic.{k}": v for k, v in alg.critic.named_parameters()}
    for name in optimizer_names:
        own = {id(p) for group in getattr(alg, name).param_groups for p in group["params"]}

        def record(*_, _name=name, _own=own):
            grads[_name] = {k: p.grad.clone() for k, p in params.items() if p.grad is not None and id(p) in _own}

        getattr(alg, name).step = record
    alg.update()
    return grads


def test_fused_gradient_equals_the_two_pass_aux_plus_ppo_gradients():
    torch.manual_seed(0)
    runner = LeggedOnPolicyRunner(DummyEnv(seed=0), one_batch_cfg(fused=True), log_dir=None, device="cpu")
    rollout(runner)
    alg = runner.alg
    start = copy.deepcopy((alg.actor.state_dict(), alg.critic.state_dict(), alg.storage))

    fused = gradients_of_update(alg, ("optimizer",))["optimizer"]

    alg.actor.load_state_dict(start[0])
    alg.critic.load_state_dict(start[1])
    alg.storage = start[2]
    alg.aux_cfg["fused"] = False
    alg.update_count = 0
    two_pass = gradients_of_update(alg, ("aux_optimizer", "optimizer"))
    aux, ppo = two_pass["aux_optimizer"], two_pass["optimizer"]

    assert set(fused) == set(ppo) | set(aux)  # the estimators get gradients from the aux losses only
    assert set(aux) - set(ppo) and set(aux) & set(ppo)  # ... and the aux losses reach PPO's actor too
    for k, g in fused.items():
        zero = torch.zeros_like(g)
        expected = ppo.get(k, zero) + aux.get(k, zero)
        torch.testing.assert_close(g, expected, rtol=1e-4, atol=1e-6, msg=k)


def test_fused_training_runs_and_reports_the_aux_losses_and_estimator_metrics():
    runner = run(train_cfg(aux={"fused": True}), 2)
    rollout(runner)
    losses = runner.alg.update()
    assert {"collision_bce", "velocity_mse", "roa_estimator", "roa_regularizer"} <= set(losses)
    assert all(math.isfinite(v) for v in losses.values())
    assert set(runner.alg.estimator_metrics()) >= {"collision_precision", "velocity_rmse"}
    assert "zero_grad" not in vars(runner.alg.optimizer)  # the hook is gone after the update


def test_fused_with_zero_coefficients_is_plain_ppo():
    fused = run(train_cfg(aux={**ZERO, "fused": True}), 2)
    plain = run(train_cfg(algorithm="PPO"), 2)
    for k, v in fused.alg.get_policy().state_dict().items():
        torch.testing.assert_close(v, plain.alg.get_policy().state_dict()[k], rtol=0, atol=0, msg=k)
