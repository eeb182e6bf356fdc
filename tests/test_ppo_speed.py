"""The lean PPO update: losses read from the device once per update, fused Adam and TF32 on CUDA only."""

from __future__ import annotations

import copy

import pytest
import torch
from test_ppo_aux_fused import rollout
from test_teacher import DummyEnv, train_cfg

from legged_traverse.utils.host_syncs import count_host_syncs
from rsl_ext.runners import LeggedOnPolicyRunner


def make_runner(device: str = "cpu", **alg):
    cfg = train_cfg(aux={})
    cfg["algorithm"].update(alg)
    torch.manual_seed(0)
    return LeggedOnPolicyRunner(DummyEnv(seed=0), copy.deepcopy(cfg), log_dir=None, device=device)


def test_the_aux_pass_reads_its_losses_from_the_device_once():
    runner = make_runner()
    rollout(runner)
    with count_host_syncs() as syncs:
        losses = runner.alg._aux_update()
    assert set(losses) == {"collision_bce", "velocity_mse", "roa_estimator", "roa_regularizer"}
    assert syncs.calls["Tensor.tolist"] == 1 and syncs.calls["Tensor.__float__"] == 0, dict(syncs.calls)


def test_on_the_cpu_the_optimizers_are_rsl_rls():
    alg = make_runner().alg
    assert not alg.fused_optimizer
    assert not alg.optimizer.defaults.get("fused") and not alg.aux_optimizer.defaults.get("fused")
    own = {id(p) for p in list(alg.actor.parameters()) + list(alg.critic.parameters())}
    assert {id(p) for g in alg.optimizer.param_groups for p in g["params"]} == own


@pytest.mark.gpu
def test_fused_adam_learns_what_rsl_rls_adam_learns_on_a_gpu():
    def trained(fused: bool) -> dict[str, torch.Tensor]:
        runner = make_runner("cuda", fused_optimizer=fused)
        assert runner.alg.optimizer.defaults.get("fused") is (True if fused else None)
        runner.learn(3)
        return {k: v.detach().cpu() for k, v in runner.alg.actor.state_dict().items()}

    fused, plain = trained(True), trained(False)
    for k in plain:
        torch.testing.assert_close(fused[k], plain[k], rtol=1e-4, atol=1e-5, msg=k)
