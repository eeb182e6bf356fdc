"""Event terms (legged_traverse/envs/events.py): the registry, the per-env timers, pushes, and the old keys."""

from __future__ import annotations

import pytest
import torch

import legged_traverse.tasks  # noqa: F401
from legged_traverse.envs import events
from legged_traverse.envs.terms import DuplicateTermError
from legged_traverse.registry import task_registry
from legged_traverse.utils.config import class_to_dict, differences, set_dotted

RANDOMISATIONS = ("friction", "added_mass", "com_displacement", "motor_strength")


def make(n: int = 3, configure=None):
    cfg, _ = task_registry.make_cfgs("go2_flat")
    cfg.env.num_envs = n
    if configure is not None:
        configure(cfg)
    return task_registry.make_env("go2_flat", cfg, device="cpu", verbose=False)


# ============================================================================ registry
def test_the_base_events_are_registered_with_their_modes():
    modes = {name: events.EVENTS[name].mode for name in (*RANDOMISATIONS, "push")}
    assert modes == {**dict.fromkeys(RANDOMISATIONS, "reset"), "push": "interval"}


def test_an_event_name_registered_twice_is_refused():
    with pytest.raises(DuplicateTermError, match="event term 'push' registered twice"):
        events.event(mode="interval")(events.push)


def test_an_unknown_mode_is_refused():
    with pytest.raises(ValueError, match="event mode"):
        events.event(mode="startup")(lambda s, envs: None)


def test_events_resolve_in_registration_order_whatever_the_config_order():
    spec = {"push": {"interval_s": 1.0, "max_vel_xy": 0.5}, "motor_strength": {"range": [0.9, 1.1]}}
    spec["friction"] = {"range": [0.5, 1.0]}
    bound = events.resolve_event_terms(spec, policy_dt=0.02)
    assert [e.name for e in bound] == ["friction", "motor_strength", "push"]
    assert [e.interval for e in bound] == [0, 0, 50]


def test_an_event_set_to_none_is_off():
    spec = {"friction": None, "push": {"interval_s": 1.0, "max_vel_xy": 0.5}}
    assert [e.name for e in events.resolve_event_terms(spec, 0.02)] == ["push"]


@pytest.mark.parametrize(
    "spec, error, match",
    [
        ({"wind": {}}, KeyError, r"events: unknown event term\(s\) \['wind'\]"),
        ({"push": {"max_vel_xy": 1.0}}, KeyError, r"events\.push: missing setting 'interval_s'"),
        (
            {"push": {"interval_s": 0.0, "max_vel_xy": 1.0}},
            ValueError,
            r"events\.push\.interval_s = 0 is outside its range: \(0, inf\) s",
        ),
        ({"push": {"interval_s": 1.0}}, KeyError, r"events\.push: missing parameter\(s\) \['max_vel_xy'\]"),
        ({"friction": {"range": [1.0, 0.5]}}, ValueError, r"events\.friction\.range = \[1, 0\.5\] is reversed"),
        (
            {"friction": {"range": [-0.1, 0.5]}},
            ValueError,
            r"events\.friction\.range = \[-0\.1, 0\.5\] is outside its range: .*each in \[0, inf\)",
        ),
        ({"motor_strength": {"range": [0.9, 1.1], "k": 1}}, KeyError, r"unknown parameter\(s\) \['k'\]"),
    ],
)
def test_bad_event_settings_get_one_clear_error(spec, error, match):
    with pytest.raises(error, match=match):
        events.resolve_event_terms(spec, 0.02)


# ============================================================================ randomisation
def test_events_off_keep_nominal_physics():
    def all_off(cfg):
        for name in (*RANDOMISATIONS, "push"):
            setattr(cfg.events, name, None)

    env = make(4, all_off)
    m = env.scene.model
    torch.testing.assert_close(env.dr["friction"], torch.ones(4))
    torch.testing.assert_close(env.dr["motor_strength"], torch.ones(4, env.num_actions))
    b = env.base_body
    torch.testing.assert_close(env.sim.model_view("body_mass")[:, b], torch.full((4,), float(m.body_mass[b])))
    assert env.reset_events == [] and env.interval_events == []


def test_a_reset_event_redraws_only_the_reset_envs():
    env = make(4)
    before = env.dr["added_mass"].clone()
    env.reset_idx(torch.tensor([False, True, False, True]))
    assert torch.equal(env.dr["added_mass"][[0, 2]], before[[0, 2]])
    assert not torch.equal(env.dr["added_mass"][[1, 3]], before[[1, 3]])
    b = env.base_body
    nominal = float(env.scene.model.body_mass[b])
    torch.testing.assert_close(env.sim.model_view("body_mass")[:, b], nominal + env.dr["added_mass"])


def test_a_task_can_register_its_own_reset_event():
    calls = []

    @events.event(mode="reset")
    def test_only_marker(s, envs, value):
        calls.append((value, envs.clone()))

    try:
        env = make(2, lambda cfg: setattr(cfg.events, "test_only_marker", {"value": 7}))
        env.reset_idx(torch.tensor([True, False]))
        assert calls[-1][0] == 7 and calls[-1][1].tolist() == [True, False]
    finally:
        events.EVENTS._terms.pop("test_only_marker")


# ============================================================================ pushes
def test_timers_fire_each_env_on_its_own_step_then_every_interval():
    countdown = torch.tensor([1, 2, 3])
    fired = []
    for _ in range(6):
        due = events.advance_timers(countdown, 3)  # in place
        fired.append(due.tolist())
    assert fired == [[True, False, False], [False, True, False], [False, False, True]] * 2


def test_first_firings_are_drawn_per_env_over_one_interval():
    torch.manual_seed(0)
    first = events.draw_countdown(50, 64, "cpu")
    assert int(first.min()) >= 1 and int(first.max()) <= 50
    assert len(set(first.tolist())) > 10  # spread out, not one step for all


def test_the_env_pushes_different_envs_at_different_steps(monkeypatch):
    env = make(3, lambda cfg: setattr(cfg.events.push, "interval_s", 0.1))  # 5 policy steps
    (push,) = env.interval_events
    assert push.interval == 5
    kick = 3.0
    monkeypatch.setattr(events, "push_velocity", lambda n, vmax, device: torch.full((n, 2), kick))
    env.event_countdown["push"] = torch.tensor([1, 2, 4])
    pushed_at = {i: [] for i in range(3)}
    for step in range(6):
        env.step(torch.zeros(3, env.num_actions))
        for i in range(3):
            if torch.allclose(env.sim.qvel[i, 0:2], torch.tensor([kick, kick])):
                pushed_at[i].append(step)
    assert pushed_at == {0: [0, 5], 1: [1], 2: [3]}


# ============================================================================ the legged_gym keys
def test_the_old_domain_rand_keys_set_the_events():
    cfg, _ = task_registry.make_cfgs("go2_flat")
    set_dotted(cfg, "domain_rand.friction_range", [0.6, 0.9])
    set_dotted(cfg, "domain_rand.max_push_vel_xy", 0.3)
    set_dotted(cfg, "domain_rand.randomize_com", True)  # on already: nothing changes
    assert cfg.events.friction.range == [0.6, 0.9] and cfg.events.push.max_vel_xy == 0.3
    set_dotted(cfg, "domain_rand.push_robots", False)
    set_dotted(cfg, "domain_rand.randomize_motor_strength", False)
    assert cfg.events.push is None and cfg.events.motor_strength is None
    with pytest.raises(ValueError, match="'events.push' is off in this config"):
        set_dotted(cfg, "domain_rand.push_robots", True)
    with pytest.raises(ValueError, match="takes True or False"):
        set_dotted(cfg, "domain_rand.push_robots", 0)


def test_a_term_group_may_be_set_to_none_and_no_other_group():
    cfg, _ = task_registry.make_cfgs("go2_flat")
    set_dotted(cfg, "events.push", None)
    set_dotted(cfg, "terminations.tilt", None)
    assert cfg.events.push is None and cfg.terminations.tilt is None
    with pytest.raises(ValueError, match="is a group"):
        set_dotted(cfg, "observations.groups", None)


def test_a_run_saved_with_domain_rand_compares_at_the_events():
    cfg, _ = task_registry.make_cfgs("go2_flat")
    now = class_to_dict(cfg)
    saved = {
        "domain_rand": {
            "randomize_friction": True,
            "friction_range": [0.5, 1.25],
            "randomize_base_mass": True,
            "added_mass_range": [-1.0, 2.0],
            "randomize_com": True,
            "com_displacement_range": [-0.05, 0.05],
            "randomize_motor_strength": True,
            "motor_strength_range": [0.9, 1.1],
            "push_robots": False,
            "push_interval_s": 15.0,
            "max_push_vel_xy": 1.0,
        }
    }
    assert differences(saved, now, ("events",)) == [  # the run was trained without pushes; this config pushes
        "events.push: None -> (none)",
        "events.push.interval_s: (none) -> 15.0",
        "events.push.max_vel_xy: (none) -> 1.0",
    ]
