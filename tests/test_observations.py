"""Tests for legged_traverse.envs.observations: group layout, scaling, noise and clipping on fabricated state."""

from __future__ import annotations

import types

import pytest
import torch

from legged_traverse.envs.observations import OBS_TERMS, ObservationGroup, make_groups
from legged_traverse.tasks.flat.go2_flat_config import Go2FlatCfg
from legged_traverse.utils.config import class_to_dict, instantiate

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
        dr={
            "friction": r(n).abs(),
            "added_mass": r(n),
            "com_displacement": r(n, 3) * 0.05,
            "motor_strength": 1.0 + 0.1 * r(n, A),
        },
    )


def group(cfg, name: str, terms: list[str], noisy: bool) -> ObservationGroup:
    """The group ``name`` of ``terms``, each with its settings from ``cfg.observations.terms``."""
    spec = class_to_dict(cfg.observations.terms)
    return ObservationGroup(name, OBS_TERMS.resolve({t: spec[t] for t in terms}, "t"), cfg.observations, noisy)


def policy_group(cfg, noisy: bool) -> ObservationGroup:
    return group(cfg, "policy", list(cfg.observations.groups.policy), noisy=noisy)


def expected_policy_obs(s) -> torch.Tensor:
    """The go2 policy observation computed by hand from the config's scales."""
    t = s.cfg.observations.terms
    assert t.commands.scale == [2.0, 2.0, 0.25]
    assert (t.base_ang_vel.scale, t.dof_pos.scale, t.dof_vel.scale) == (0.25, 1.0, 0.05)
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
    priv = group(s.cfg, "privileged", list(s.cfg.observations.groups.privileged), noisy=False)
    assert priv.layout(s) == [
        ("friction", 0, 1),
        ("added_mass", 1, 2),
        ("com_displacement", 2, 5),
        ("motor_strength", 5, 17),
    ]
    out = priv.compute(s)
    torch.testing.assert_close(out[:, 0], s.dr["friction"])
    torch.testing.assert_close(out[:, 2:5], s.dr["com_displacement"])
    label = group(s.cfg, "base_velocity", ["base_lin_vel"], noisy=True)  # no noise: stays clean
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
    s.cfg.observations.add_noise = False
    g = policy_group(s.cfg, noisy=True)
    torch.testing.assert_close(g.compute(s), expected_policy_obs(s))


def test_scales_follow_config():
    s = make_state()
    s.cfg.observations.terms.dof_vel.scale = 0.5
    s.cfg.observations.terms.base_ang_vel.scale = 3.0
    g = policy_group(s.cfg, noisy=False)
    out = g.compute(s)
    torch.testing.assert_close(out[:, 21:33], s.dof_vel * 0.5)
    torch.testing.assert_close(out[:, 0:3], s.base_ang_vel * 3.0)
    torch.testing.assert_close(out[:, 8], s.commands[:, 2] * 0.25)  # the yaw command has a scale of its own


@pytest.mark.parametrize("noise_level", [1.0, 2.0])
def test_noise_bounded_by_noise_times_scale(noise_level):
    n = 4000
    cfg = instantiate(Go2FlatCfg)
    cfg.observations.noise_level = noise_level
    s = make_state(n=n, cfg=cfg)
    clean = policy_group(cfg, noisy=False).compute(s)
    torch.manual_seed(123)
    noisy = policy_group(cfg, noisy=True).compute(s)
    t = cfg.observations.terms
    half_width = {  # noise half-width per term, after scaling
        "base_ang_vel": t.base_ang_vel.noise * t.base_ang_vel.scale,
        "projected_gravity": t.projected_gravity.noise,
        "commands": 0.0,
        "dof_pos": t.dof_pos.noise * t.dof_pos.scale,
        "dof_vel": t.dof_vel.noise * t.dof_vel.scale,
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
    cfg.observations.clip = 0.5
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


def test_a_term_with_a_clip_of_its_own_is_clipped_to_it():
    cfg = instantiate(Go2FlatCfg)
    cfg.observations.terms.dof_vel.clip = 0.5
    s = make_state(cfg=cfg)
    s.dof_vel = torch.full((3, A), 100.0)
    s.actions = torch.full((3, A), 7.0)  # 7 < the observations' clip of 100: kept
    out = policy_group(cfg, noisy=False).compute(s)
    assert torch.equal(out[:, 21:33], torch.full((3, A), 0.5)) and torch.equal(out[:, 33:45], s.actions)
    assert policy_group(cfg, noisy=False).term_clips()["dof_vel"] == 0.5


def test_a_scale_per_column_must_fit_the_term():
    cfg = instantiate(Go2FlatCfg)
    cfg.observations.terms.dof_pos.scale = [1.0, 2.0]
    with pytest.raises(ValueError, match=r"observations.terms.dof_pos.scale has 2 values; the term has 12 columns"):
        policy_group(cfg, noisy=False).compute(make_state(cfg=cfg))


def test_unknown_or_unconfigured_terms_raise_naming_them():
    cfg = instantiate(Go2FlatCfg)
    cfg.observations.groups.my_group = ["base_ang_vel", "not_a_term"]
    with pytest.raises(KeyError, match=r"observations.groups.my_group lists \['not_a_term'\], which observations"):
        make_groups(cfg)
    cfg.observations.terms.not_a_term = {}
    with pytest.raises(KeyError, match=r"observations.terms: unknown observation term\(s\) \['not_a_term'\]"):
        make_groups(cfg)


def test_a_term_set_to_none_leaves_every_group_and_an_emptied_group_is_gone():
    cfg = instantiate(Go2FlatCfg)
    cfg.observations.terms.actions = None
    cfg.observations.terms.base_lin_vel = None
    groups = make_groups(cfg)
    assert "actions" not in groups["policy"].terms and len(groups["policy"].terms) == 5
    assert "base_velocity" not in groups  # its one term is off


def test_make_groups_checks_the_noisy_groups_and_the_history():
    cfg = instantiate(Go2FlatCfg)
    assert list(make_groups(cfg)) == ["policy", "privileged", "base_velocity"]
    cfg.observations.noisy_groups = ["policy", "nope"]
    with pytest.raises(KeyError, match=r"noisy_groups names unknown groups \['nope'\]"):
        make_groups(cfg)
    cfg = instantiate(Go2FlatCfg)
    cfg.observations.history_length, cfg.observations.groups.policy, cfg.observations.noisy_groups = 3, None, []
    with pytest.raises(KeyError, match="history_length needs a 'policy' group"):
        make_groups(cfg)
    cfg.observations.history_length = -1
    with pytest.raises(ValueError, match="history_length must be non-negative"):
        make_groups(cfg)


def test_group_does_not_mutate_state():
    s = make_state()
    before = {k: v.clone() for k, v in vars(s).items() if isinstance(v, torch.Tensor)}
    torch.manual_seed(0)
    policy_group(s.cfg, noisy=True).compute(s)
    for k, v in before.items():
        assert torch.equal(getattr(s, k), v), k


def test_a_term_with_parameters_gets_them_from_its_group():
    from legged_traverse.envs.observations import observation

    @observation
    def test_only_shifted_gravity(s, shift):
        return s.projected_gravity + shift

    try:
        s = make_state()
        s.cfg.observations.terms.test_only_shifted_gravity = {"shift": 2.0, "scale": 0.5}
        g = group(s.cfg, "g", ["test_only_shifted_gravity"], noisy=False)
        torch.testing.assert_close(g.compute(s), (s.projected_gravity + 2.0) * 0.5)
        s.cfg.observations.terms.test_only_shifted_gravity = {}
        with pytest.raises(KeyError, match=r"t\.test_only_shifted_gravity: missing parameter"):
            group(s.cfg, "g", ["test_only_shifted_gravity"], noisy=False)
    finally:
        OBS_TERMS._terms.pop("test_only_shifted_gravity")


def test_commands_are_scaled_per_column():
    s = make_state()
    s.cfg.observations.terms.commands.scale = [3.0, 3.0, 0.5]
    out = group(s.cfg, "g", ["commands"], noisy=True).compute(s)
    torch.testing.assert_close(out, s.commands[:, :3] * torch.tensor([3.0, 3.0, 0.5]))
