"""Tests for legged_traverse.envs.observations: group layout, scaling, noise and clipping on fabricated state."""

from __future__ import annotations

import types

import pytest
import torch

from legged_traverse.envs.observations import ObservationGroup
from legged_traverse.tasks.flat.go2_flat_config import Go2FlatCfg
from legged_traverse.utils.config import instantiate

A = 12
POLICY_LAYOUT = [
    ("base_ang_vel", 0, 3),
    ("projected_gravity", 3, 6),
    ("commands", 6, 9),
    ("dof_pos", 9, 21),
    ("dof_vel", 21, 33),
    ("actions", 33, 45),
]


def make_state(n: int = 3, seed: int = 0, cfg=None) -> types.SimpleNamespace:
    g = torch.Generator().manual_seed(seed)
    r = lambda *shape: torch.randn(*shape, generator=g)  # noqa: E731
    return types.SimpleNamespace(
        cfg=cfg if cfg is not None else instantiate(Go2FlatCfg),
        base_ang_vel=r(n, 3),
        base_lin_vel=r(n, 3),
        projected_gravity=torch.nn.functional.normalize(r(n, 3), dim=1),
        commands=r(n, 4),
        default_dof_pos=r(1, A),
        dof_pos=r(n, A),
        dof_vel=r(n, A) * 10.0,
        actions=r(n, A),
        dr_friction=r(n).abs(),
        dr_added_mass=r(n),
        dr_com_displacement=r(n, 3) * 0.05,
        dr_motor_strength=1.0 + 0.1 * r(n, A),
    )


def policy_group(cfg, noisy: bool) -> ObservationGroup:
    return ObservationGroup("policy", list(cfg.observations.policy), cfg, noisy=noisy)


def expected_policy_obs(s) -> torch.Tensor:
    """The go2 policy observation computed by hand from the config's scales."""
    sc = s.cfg.normalization.obs_scales
    assert (sc.lin_vel, sc.ang_vel, sc.dof_pos, sc.dof_vel) == (2.0, 0.25, 1.0, 0.05)
    return torch.cat(
        [
            s.base_ang_vel * 0.25,
            s.projected_gravity,
            torch.stack([s.commands[:, 0] * 2.0, s.commands[:, 1] * 2.0, s.commands[:, 2] * 0.25], dim=1),
            (s.dof_pos - s.default_dof_pos) * 1.0,
            s.dof_vel * 0.05,
            s.actions,
        ],
        dim=1,
    )


def test_policy_layout_and_size():
    s = make_state()
    g = policy_group(s.cfg, noisy=False)
    assert g.name == "policy"
    assert g.layout(s) == POLICY_LAYOUT
    assert g.compute(s).shape == (3, 45)


def test_privileged_and_label_groups():
    s = make_state(n=2)
    priv = ObservationGroup("privileged", list(s.cfg.observations.privileged), s.cfg, noisy=False)
    assert priv.layout(s) == [
        ("friction", 0, 1),
        ("added_mass", 1, 2),
        ("com_displacement", 2, 5),
        ("motor_strength", 5, 17),
    ]
    out = priv.compute(s)
    torch.testing.assert_close(out[:, 0], s.dr_friction)
    torch.testing.assert_close(out[:, 2:5], s.dr_com_displacement)
    label = ObservationGroup("base_velocity", ["base_lin_vel"], s.cfg, noisy=True)  # no noise key: stays clean
    torch.testing.assert_close(label.compute(s), s.base_lin_vel)  # the label is in m/s, unscaled


def test_noise_off_is_deterministic_and_hand_computed():
    s = make_state()
    g = policy_group(s.cfg, noisy=False)
    torch.manual_seed(0)
    a = g.compute(s)
    torch.manual_seed(1)
    b = g.compute(s)
    assert torch.equal(a, b)
    torch.testing.assert_close(a, expected_policy_obs(s))


def test_add_noise_false_disables_noise_of_noisy_group():
    s = make_state()
    s.cfg.noise.add_noise = False
    g = policy_group(s.cfg, noisy=True)
    torch.testing.assert_close(g.compute(s), expected_policy_obs(s))


def test_scales_follow_config():
    s = make_state()
    s.cfg.normalization.obs_scales.dof_vel = 0.5
    s.cfg.normalization.obs_scales.ang_vel = 3.0
    g = policy_group(s.cfg, noisy=False)
    out = g.compute(s)
    torch.testing.assert_close(out[:, 21:33], s.dof_vel * 0.5)
    torch.testing.assert_close(out[:, 0:3], s.base_ang_vel * 3.0)
    torch.testing.assert_close(out[:, 8], s.commands[:, 2] * 3.0)  # the yaw command uses the ang_vel scale


@pytest.mark.parametrize("noise_level", [1.0, 2.0])
def test_noise_bounded_by_noise_times_scale(noise_level):
    n = 4000
    cfg = instantiate(Go2FlatCfg)
    cfg.noise.noise_level = noise_level
    s = make_state(n=n, cfg=cfg)
    clean = policy_group(cfg, noisy=False).compute(s)
    torch.manual_seed(123)
    noisy = policy_group(cfg, noisy=True).compute(s)
    ns, sc = cfg.noise.noise_scales, cfg.normalization.obs_scales
    half_width = {  # noise half-width per term, after scaling
        "base_ang_vel": ns.ang_vel * sc.ang_vel,
        "projected_gravity": ns.gravity,
        "commands": 0.0,
        "dof_pos": ns.dof_pos * sc.dof_pos,
        "dof_vel": ns.dof_vel * sc.dof_vel,
        "actions": 0.0,
    }
    for term, start, end in POLICY_LAYOUT:
        diff = (noisy - clean)[:, start:end]
        bound = half_width[term] * noise_level
        if bound == 0.0:
            assert torch.equal(diff, torch.zeros_like(diff)), term
            continue
        assert diff.abs().max() <= bound * (1 + 1e-5) + 1e-7, term
        # uniform on [-bound, bound]: with 4000 samples per column it fills the interval and is centred
        assert diff.abs().max() > 0.95 * bound, term
        assert (diff != 0).float().mean() > 0.99, term
        assert diff.mean().abs() < 0.05 * bound, term


def test_noise_changes_between_calls():
    s = make_state()
    g = policy_group(s.cfg, noisy=True)
    torch.manual_seed(5)
    a = g.compute(s)
    b = g.compute(s)
    assert not torch.equal(a, b)
    torch.manual_seed(5)
    assert torch.equal(g.compute(s), a)  # reproducible under a fixed seed


def test_clipping():
    cfg = instantiate(Go2FlatCfg)
    cfg.normalization.clip_observations = 0.5
    s = make_state(cfg=cfg)
    s.dof_vel = torch.full((3, A), 100.0)  # 100 * 0.05 = 5 -> clipped to 0.5
    s.dof_vel[0, 0] = -100.0
    s.dof_vel[1, 1] = 4.0  # 0.2: inside
    s.actions = torch.zeros(3, A)
    s.actions[2, 3] = -7.0
    out = policy_group(cfg, noisy=False).compute(s)
    assert out.abs().max() <= 0.5
    assert out[0, 21] == -0.5 and out[0, 22] == 0.5
    assert out[1, 22] == pytest.approx(0.2)
    assert out[2, 33 + 3] == -0.5
    unclipped = expected_policy_obs(s)
    torch.testing.assert_close(out, unclipped.clip(-0.5, 0.5))


def test_unknown_term_raises_with_group_name():
    cfg = instantiate(Go2FlatCfg)
    with pytest.raises(KeyError) as e:
        ObservationGroup("my_group", ["base_ang_vel", "not_a_term"], cfg, noisy=False)
    msg = str(e.value)
    assert "my_group" in msg and "not_a_term" in msg


def test_group_does_not_mutate_state():
    s = make_state()
    before = {k: v.clone() for k, v in vars(s).items() if isinstance(v, torch.Tensor)}
    torch.manual_seed(0)
    policy_group(s.cfg, noisy=True).compute(s)
    for k, v in before.items():
        assert torch.equal(getattr(s, k), v), k


def test_a_term_with_parameters_gets_them_from_observations_params():
    from legged_traverse.envs.observations import OBS_TERMS, observation

    observation("test_only_shifted_gravity", lambda s, shift: s.projected_gravity + shift)
    try:
        s = make_state()
        s.cfg.observations.params.test_only_shifted_gravity = {"shift": 2.0}
        group = ObservationGroup("g", ["test_only_shifted_gravity"], s.cfg, noisy=False)
        torch.testing.assert_close(group.compute(s), s.projected_gravity + 2.0)
        s.cfg.observations.params.test_only_shifted_gravity = {}
        with pytest.raises(KeyError, match=r"observations\.params\.test_only_shifted_gravity: missing parameter"):
            ObservationGroup("g", ["test_only_shifted_gravity"], s.cfg, noisy=False)
    finally:
        OBS_TERMS._terms.pop("test_only_shifted_gravity")


def test_commands_are_scaled_per_column_by_the_obs_scales():
    s = make_state()
    s.cfg.normalization.obs_scales.lin_vel = 3.0
    s.cfg.normalization.obs_scales.ang_vel = 0.5
    out = ObservationGroup("g", ["commands"], s.cfg, noisy=True).compute(s)
    torch.testing.assert_close(out, s.commands[:, :3] * torch.tensor([3.0, 3.0, 0.5]))
