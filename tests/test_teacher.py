"""The teacher's modules and PPOAux on a dummy VecEnv with no physics: shapes, the zero-coefficient equivalence with
rsl-rl's PPO, estimators that learn known answers, checkpoints/export, and config mismatches."""

from __future__ import annotations

import copy

import pytest
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from rsl_ext.algorithms.schedules import schedule_value, validate_schedule
from rsl_ext.models.estimators import CollisionEstimator, HistoryCNN
from rsl_ext.runners import CheckpointError, LeggedOnPolicyRunner, TeacherRunner

D, K, L, G, H = 45, 10, 17, 17, 60  # proprio, history steps, links, privileged, domain points


class DummyEnv(VecEnv):
    """Random observations with learnable labels: a link collides when its proprio feature 0..L-1 is positive, and
    the base velocity is a linear function of the proprio observation."""

    def __init__(self, n: int = 64, seed: int = 0) -> None:
        self.num_envs, self.num_actions, self.max_episode_length = n, 12, 50
        self.device, self.cfg = "cpu", {}
        self.episode_length_buf = torch.zeros(n, dtype=torch.long)
        self.g = torch.Generator().manual_seed(seed)
        self.w = torch.randn(D, 3, generator=self.g) * 0.3
        self.link_names = [f"link{i}" for i in range(L)]
        self.obs = self._obs()

    def _obs(self) -> TensorDict:
        n = self.num_envs
        hist = torch.randn(n, K, D, generator=self.g)
        o = hist[:, -1]
        return TensorDict(
            {
                "policy": o,
                "history": hist.flatten(1),
                "privileged": torch.randn(n, G, generator=self.g),
                "collision_domain": (torch.rand(n, H, generator=self.g) > 0.8).float(),
                "collision_labels": (o[:, :L] > 0).float(),
                "base_velocity": o @ self.w,
            },
            batch_size=[n],
        )

    def get_observations(self) -> TensorDict:
        return self.obs

    def step(self, actions):
        self.obs = self._obs()
        self.episode_length_buf += 1
        dones = self.episode_length_buf >= self.max_episode_length
        self.episode_length_buf[dones] = 0
        reward = -actions.pow(2).mean(1) + torch.randn(self.num_envs, generator=self.g) * 0.01
        return self.obs, reward, dones, {"time_outs": torch.zeros_like(dones)}


def train_cfg(algorithm: str = "rsl_ext.algorithms.ppo_aux:PPOAux", aux: dict | None = None, **actor_kw) -> dict:
    actor = {
        "class_name": "rsl_ext.models.teacher:TeacherModel",
        "hidden_dims": [64, 64],
        "activation": "elu",
        "obs_normalization": True,
        "distribution_cfg": {"class_name": "GaussianDistribution", "init_std": 1.0, "std_type": "scalar"},
        **actor_kw,
    }
    alg = {
        "class_name": algorithm,
        "learning_rate": 1e-3,
        "num_learning_epochs": 2,
        "num_mini_batches": 2,
        "schedule": "fixed",
    }
    if aux is not None:
        alg["aux_cfg"] = aux
    return {
        "num_steps_per_env": 8,
        "save_interval": 100,
        "check_for_nan": True,
        "obs_groups": {
            "actor": ["policy", "history", "privileged", "collision_domain"],
            "critic": ["policy", "privileged", "base_velocity"],
        },
        "algorithm": alg,
        "actor": actor,
        "critic": {"class_name": "MLPModel", "hidden_dims": [64], "activation": "elu", "obs_normalization": True},
    }


ZERO = {"collision_coef": 0.0, "velocity_coef": 0.0, "roa_estimator_coef": 0.0, "roa_regularizer": 0.0}


def run(cfg: dict, iterations: int, runner_class=LeggedOnPolicyRunner, seed: int = 0):
    torch.manual_seed(seed)
    runner = runner_class(DummyEnv(seed=seed), copy.deepcopy(cfg), log_dir=None, device="cpu")
    runner.learn(iterations)
    return runner


def test_history_cnn_shapes_and_bad_lengths():
    assert HistoryCNN(D, 10, 7)(torch.randn(3, 10, D)).shape == (3, 7)
    assert HistoryCNN(D, 5, 8, kernels=(2, 2))(torch.randn(3, 10, D)).shape == (3, 8)  # reads the last 5 steps
    assert CollisionEstimator(D, L)(torch.randn(2, 10, D)).shape == (2, L)
    with pytest.raises(ValueError, match="too few"):
        HistoryCNN(D, 4, 2, kernels=(3, 3, 3))


def test_teacher_latent_layout():
    runner = run(train_cfg(aux=ZERO), 0)
    actor = runner.alg.get_policy()
    obs = runner.env.get_observations()
    with torch.inference_mode():
        latent = actor.get_latent(obs)
    assert latent.shape == (64, D + 32 + L + 8 + 3)  # o_t, p_t, ĉ_t, e_t, v̂_t
    assert set(actor.aux) == {"collision_logits", "velocity", "priv_latent", "priv_estimate", "domain_latent"}
    c_hat = latent[:, D + 32 : D + 32 + L]
    assert ((c_hat >= 0) & (c_hat <= 1)).all()


def test_zero_coefficients_equal_plain_ppo():
    aux = run(train_cfg(aux=ZERO), 3)
    plain = run(train_cfg(algorithm="PPO"), 3)
    a, p = aux.alg.get_policy().state_dict(), plain.alg.get_policy().state_dict()
    assert a.keys() == p.keys()
    for k in a:
        torch.testing.assert_close(a[k], p[k], rtol=0, atol=0, msg=k)
    for k, v in aux.alg._raw_critic.state_dict().items():
        torch.testing.assert_close(v, plain.alg._raw_critic.state_dict()[k], rtol=0, atol=0)


def test_estimators_learn_their_labels():
    runner = run(train_cfg(aux={"learning_rate": 3e-3, "num_epochs": 8}), 40)
    m = runner.alg.estimator_metrics()
    assert float(m["collision_precision"].mean()) > 0.8 and float(m["collision_recall"].mean()) > 0.8
    v_std = float(runner.env.get_observations()["base_velocity"].std())
    assert float(m["velocity_rmse"].mean()) < 0.5 * v_std
    assert float(m["roa_gap"]) >= 0.0


def test_checkpoint_and_export_cover_the_estimators(tmp_path):
    runner = run(train_cfg(), 1)
    path = str(tmp_path / "model_1.pt")
    runner.save(path)
    keys = torch.load(path, weights_only=False)["actor_state_dict"].keys()
    for part in (
        "collision_estimator",
        "velocity_estimator",
        "privileged_estimator",
        "privileged_encoder",
        "domain_encoder",
        "obs_normalizer",
    ):
        assert any(k.startswith(part) for k in keys), part
    other = run(train_cfg(), 0, seed=1)
    other.load(path)
    obs = runner.env.get_observations()
    runner.export_policy_to_jit(str(tmp_path), "teacher.pt")
    jit = torch.jit.load(str(tmp_path / "teacher.pt"))
    flat = torch.cat([obs[g] for g in ("policy", "history", "privileged", "collision_domain")], dim=1)
    with torch.inference_mode():
        expected = runner.alg.get_policy()(obs)
        torch.testing.assert_close(other.alg.get_policy()(obs), expected)
        torch.testing.assert_close(jit(flat), expected, atol=1e-5, rtol=1e-5)
    runner.export_policy_to_onnx(str(tmp_path), "teacher.onnx")
    assert (tmp_path / "teacher.onnx").stat().st_size > 0


def test_mismatched_checkpoint_names_the_part(tmp_path):
    runner = run(train_cfg(), 0)
    path = str(tmp_path / "model_0.pt")
    runner.save(path)
    other = run(train_cfg(domain_latent_dim=16), 0)
    with pytest.raises(CheckpointError, match="actor"):
        other.load(path)


def test_teacher_runner_logs_estimators(tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    torch.manual_seed(0)
    runner = TeacherRunner(DummyEnv(), train_cfg(), log_dir=str(tmp_path), device="cpu")
    runner.learn(2)
    ea = EventAccumulator(str(tmp_path))
    ea.Reload()
    tags = set(ea.Tags()["scalars"])
    assert {
        "Estimator/collision_precision_mean",
        "Estimator/collision_recall_mean",
        "Estimator/velocity_rmse_x",
        "Estimator/roa_gap",
        "Estimator/collision_recall/link0",
    } <= tags


def test_schedules_are_named_and_checked():
    s = {"start": 0.0, "end": 1.0, "start_iter": 10, "end_iter": 20}
    assert [schedule_value(s, i) for i in (0, 10, 15, 20, 30)] == [0.0, 0.0, 0.5, 1.0, 1.0]
    assert schedule_value(0.3, 99) == 0.3
    with pytest.raises(ValueError, match="keys"):
        validate_schedule("roa", {"start": 0.0, "end": 1.0})
    with pytest.raises(ValueError, match="before"):
        validate_schedule("roa", {"start": 0.0, "end": 1.0, "start_iter": 5, "end_iter": 1})
    with pytest.raises(KeyError, match="unknown aux_cfg"):
        run(train_cfg(aux={"collison_coef": 1.0}), 0)


@pytest.mark.parametrize("schedule, expected", [("fixed", 2e-4), ("adaptive", 1e-3), (None, 1e-3)])
def test_resume_takes_the_configured_learning_rate(tmp_path, schedule, expected):
    """rsl-rl's load restores the checkpoint's rate with its optimizer state; a resume under a fixed schedule must
    train at the rate the config (e.g. a --set) asks for, while an adaptive schedule goes on from its adapted rate.
    A config without a schedule runs rsl-rl's default, adaptive."""
    cfg = train_cfg()
    if schedule is None:
        del cfg["algorithm"]["schedule"]
    else:
        cfg["algorithm"]["schedule"] = schedule
    runner = run(cfg, 0)
    path = str(tmp_path / "model_0.pt")
    runner.save(path)
    cfg["algorithm"]["learning_rate"] = 2e-4
    other = run(cfg, 0, seed=1)
    other.resume(path)
    assert other.alg.learning_rate == pytest.approx(expected)
    assert all(g["lr"] == pytest.approx(expected) for g in other.alg.optimizer.param_groups)
