"""Table II's ablation and baseline tasks: each differs from "Ours" exactly where the paper removes something (the
flattened configs differ in the expected keys only), the removed part is gone from the model or the reward, and
each builds a tiny env + runner that trains one iteration. The model switches behind them are checked on the dummy
VecEnv of test_teacher (no physics)."""

from __future__ import annotations

import contextlib
import copy
import io
import os

import pytest
import torch

from legged_traverse.envs.rewards import resolve_reward_terms
from legged_traverse.registry import task_registry
from legged_traverse.runner_factory import make_runner
from legged_traverse.utils.cli import seed_everything
from legged_traverse.utils.config import class_to_dict
from legged_traverse.utils.runs import checkpoints
from rsl_ext.runners import LeggedOnPolicyRunner, StudentRunner
from tests.test_student import student_cfg
from tests.test_teacher import D, DummyEnv, L, train_cfg

# variant -> ("Ours" task it is compared with, differing env keys, differing train keys)
EXPECTED = {
    "go2_traverse_wo_rv": (
        "go2_traverse",
        {"rewards.goal_velocity.weight", "rewards.tracking_lin_vel.weight", "rewards.tracking_lin_vel.sigma"},
        {"runner.experiment_name"},
    ),
    "go2_traverse_wo_col": (
        "go2_traverse",
        set(),
        {"runner.experiment_name", "algorithm.aux_cfg.collision_coef", "actor.collision_estimate"},
    ),
    "go2_traverse_wo_ho": ("go2_traverse", set(), {"runner.experiment_name", "actor.collision_steps"}),
    "go2_traverse_student_wo_ho": (
        "go2_traverse_student",
        set(),
        {"runner.experiment_name", "student.collision_steps", "teacher.collision_steps"},
    ),
    "go2_traverse_student_wo_imagination": (
        "go2_traverse_student",
        set(),
        {"runner.experiment_name", "runner.teacher_run", "algorithm.latent_coef", "student.imagination"},
    ),
    "go2_traverse_baseline": (
        "go2_traverse",
        set(),
        {"runner.experiment_name", "runner.obs_groups.actor", "actor.class_name"}
        | {f"algorithm.aux_cfg.{k}" for k in ("collision_coef", "velocity_coef", "roa_estimator_coef")}
        | {"algorithm.aux_cfg.roa_regularizer"}
        | {f"algorithm.aux_cfg.roa_regularizer.{k}" for k in ("start", "end", "start_iter", "end_iter")}
        | {
            f"actor.{k}"
            for k in (
                "domain_encoder_dims",
                "domain_latent_dim",
                "privileged_encoder_dims",
                "privileged_latent_dim",
                "velocity_dims",
                "collision_steps",
                "privileged_steps",
            )
        },
    ),
}


def flatten(d: dict, prefix: str = "") -> dict[str, object]:
    """Nested config dict -> {dotted key: leaf value}; dict-valued settings are flattened too."""
    out: dict[str, object] = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict) and v:
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def differing_keys(a, b) -> set[str]:
    fa, fb = flatten(class_to_dict(a)), flatten(class_to_dict(b))
    missing = object()
    return {k for k in fa.keys() | fb.keys() if fa.get(k, missing) != fb.get(k, missing)}


@pytest.mark.parametrize("task", sorted(EXPECTED))
def test_variant_differs_from_ours_only_where_the_paper_removes(task):
    ours, env_keys, train_keys = EXPECTED[task]
    (env_v, train_v), (env_o, train_o) = task_registry.make_cfgs(task), task_registry.make_cfgs(ours)
    assert differing_keys(env_v, env_o) == env_keys
    assert differing_keys(train_v, train_o) == train_keys


def test_wo_rv_swaps_the_heading_constrained_reward_for_plain_tracking():
    (env_v, _), (env_o, _) = task_registry.make_cfgs("go2_traverse_wo_rv"), task_registry.make_cfgs("go2_traverse")
    ours = resolve_reward_terms(class_to_dict(env_o.rewards), 0.02)
    variant = resolve_reward_terms(class_to_dict(env_v.rewards), 0.02)
    assert "goal_velocity" in ours and "tracking_lin_vel" not in ours
    assert "goal_velocity" not in variant and "tracking_lin_vel" in variant
    assert variant["tracking_lin_vel"][1] == ours["goal_velocity"][1]  # same weight
    rest = set(ours) - {"goal_velocity"}
    assert rest == set(variant) - {"tracking_lin_vel"}
    assert all(variant[k][1] == ours[k][1] for k in rest)  # same weights; the params are compared above


# --------------------------------------------------------------------------- the model switches (dummy env)
def test_teacher_without_collision_estimator_has_no_c_hat_input_and_no_bce():
    cfg = train_cfg(collision_estimate=False, aux={"collision_coef": 0.0})
    torch.manual_seed(0)
    runner = LeggedOnPolicyRunner(DummyEnv(), cfg, log_dir=None, device="cpu")
    losses = []
    update = runner.alg.update
    runner.alg.update = lambda: losses.append(update()) or losses[-1]
    runner.learn(1)
    actor = runner.alg.get_policy()
    assert actor.collision_estimator is None
    obs = runner.env.get_observations()
    with torch.inference_mode():
        latent = actor.get_latent(obs)
    assert latent.shape == (64, D + 32 + 8 + 3)  # o_t, p_t, e_t, v̂_t: no ĉ_t
    assert "collision_logits" not in actor.aux
    assert "collision_bce" not in losses[0] and "velocity_mse" in losses[0]
    metrics = runner.alg.estimator_metrics()
    assert metrics["collision_precision"].numel() == 0 and metrics["velocity_rmse"].shape == (3,)
    export = torch.jit.script(actor.as_jit())
    flat = torch.cat([obs[g] for g in actor.obs_groups], dim=-1)[:2].clone()
    with torch.no_grad():
        torch.testing.assert_close(export(flat), actor(obs[:2].clone(), stochastic_output=False))


def test_ppo_aux_refuses_a_bce_loss_without_a_collision_estimator():
    with pytest.raises(ValueError, match="no collision estimator"):
        LeggedOnPolicyRunner(DummyEnv(), train_cfg(collision_estimate=False), log_dir=None, device="cpu")


@pytest.fixture(scope="module")
def dummy_teacher_path(tmp_path_factory):
    torch.manual_seed(0)
    runner = LeggedOnPolicyRunner(DummyEnv(), train_cfg(), log_dir=None, device="cpu")
    path = str(tmp_path_factory.mktemp("teacher") / "model_0.pt")
    runner.save(path)
    return path


def test_student_without_imagination_has_no_gru_and_trains(dummy_teacher_path):
    torch.manual_seed(0)
    runner = StudentRunner(DummyEnv(), student_cfg(latent_coef=0.0, imagination=False), log_dir=None, device="cpu")
    runner.load_teacher(dummy_teacher_path)
    student = runner.alg.get_policy()
    assert student.imagination is None and not student.is_recurrent
    assert not any(isinstance(m, torch.nn.RNNBase) for m in student.modules())
    obs = runner.env.get_observations()
    with torch.inference_mode():
        assert student.get_latent(obs).shape == (64, D + L + 8 + 3)  # o_t, ĉ_t, ê_t, v̂_t: no p̂_t
    before = copy.deepcopy(student.mlp.state_dict())
    runner.learn(2)
    assert any(not torch.equal(v, student.mlp.state_dict()[k]) for k, v in before.items())
    plain = student.as_jit()
    actions, _, h_out = torch.jit.script(plain)(*plain.get_dummy_inputs())  # scripted, as rsl-rl exports it
    assert actions.shape == (1, 12) and h_out.shape == (1, 1, 1)


# --------------------------------------------------------------------------- tiny builds of the real tasks
def one_iteration(task: str, teacher: str | None = None) -> tuple[object, dict[str, float]]:
    """Builds ``task`` with 2 envs and 8 steps per iteration, trains one iteration; returns (runner, its losses).

    A student task loads ``teacher`` (a checkpoint path), else the last checkpoint of its ``runner.teacher_run``.
    """
    env_cfg, train_cfg_ = task_registry.make_cfgs(task)
    env_cfg.env.num_envs = 2
    train_cfg_.runner.num_steps_per_env = 8
    train_cfg_.algorithm.num_mini_batches = 1
    seed_everything(0)
    env = task_registry.make_env(task, env_cfg, verbose=False)
    with contextlib.redirect_stdout(io.StringIO()):
        runner = make_runner(env, train_cfg_, log_dir=None, device="cpu")
    if hasattr(train_cfg_, "teacher"):
        run_dir = train_cfg_.runner.teacher_run
        runner.load_teacher(teacher or os.path.join(run_dir, f"model_{checkpoints(run_dir)[-1]}.pt"))
    losses: list[dict[str, float]] = []
    update = runner.alg.update
    runner.alg.update = lambda: losses.append(update()) or losses[-1]
    runner.learn(1)
    return runner, losses[0]


@pytest.mark.parametrize("task", sorted(EXPECTED))
def test_variant_builds_and_trains_one_iteration(task, tmp_path):
    teacher = None
    if task == "go2_traverse_student_wo_ho":  # its teacher is a w/o H.O teacher (one-step collision estimator)
        teacher = str(tmp_path / "model_0.pt")
        one_iteration("go2_traverse_wo_ho")[0].save(teacher)
    runner, losses = one_iteration(task, teacher)
    policy = runner.alg.get_policy()
    assert losses and all(torch.isfinite(torch.tensor(v)) for v in losses.values())
    if task == "go2_traverse_wo_col":
        assert policy.collision_estimator is None and "collision_bce" not in losses
    elif task == "go2_traverse_student_wo_imagination":
        assert policy.imagination is None and "latent" not in losses
    elif task in ("go2_traverse_wo_ho", "go2_traverse_student_wo_ho"):
        assert policy.collision_estimator.net.steps == 1
    elif task == "go2_traverse_baseline":
        assert type(policy).__name__ == "MLPModel" and policy.obs_groups == ["policy"]
        assert "collision_bce" not in losses and "velocity_mse" not in losses
    else:
        assert "tracking_lin_vel" in runner.env.reward_terms and "goal_velocity" not in runner.env.reward_terms


def test_collision_estimator_kernels_fit_every_history_length():
    from rsl_ext.models.estimators import CollisionEstimator, collision_kernels

    assert collision_kernels(10) == (3, 3, 3) and collision_kernels(20) == (3, 3, 3)  # the paper's estimator
    assert collision_kernels(5) == (3, 3, 1) and collision_kernels(1) == (1, 1, 1)
    for steps in (1, 2, 5, 7, 10, 20):
        logits = CollisionEstimator(obs_dim=6, num_links=4, steps=steps)(torch.zeros(3, 20, 6))
        assert logits.shape == (3, 4)
    with pytest.raises(ValueError, match="at least one step"):
        collision_kernels(0)
