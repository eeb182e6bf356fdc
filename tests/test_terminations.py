"""Termination terms (legged_traverse/envs/terminations.py and the traverse task's) on fabricated state, and their
registry."""

from __future__ import annotations

import types

import pytest
import torch

import legged_traverse.tasks  # noqa: F401  (registers the traverse terms)
from legged_traverse.envs.terminations import TERMINATIONS, resolve_termination_terms, termination
from legged_traverse.envs.terms import DuplicateTermError
from legged_traverse.registry import task_registry
from legged_traverse.tasks.traverse.go2_traverse_config import Go2TraverseCfg
from legged_traverse.utils.config import class_to_dict, set_dotted

ns = types.SimpleNamespace
TRAVERSE_SPEC = class_to_dict(Go2TraverseCfg.terminations)


def fired(name: str, s, spec=None) -> list[bool]:
    return resolve_termination_terms(spec or TRAVERSE_SPEC)[name].fn(s).tolist()


def obstacle_state(**overrides) -> types.SimpleNamespace:
    """Four envs, goal line at x = 2 m (the lane's and stall's parameters: ``TRAVERSE_SPEC``, or as given)."""
    s = ns(
        base_pos=torch.tensor([[0.0, 0.0, 0.3], [1.0, 0.8, 0.3], [2.5, 1.5, 0.3], [1.5, -0.7, 0.3]]),
        start_pos=torch.zeros(4, 3),
        course=ns(goal_x=torch.full((4,), 2.0)),
        stall_time=torch.tensor([1.5, 0.5, 3.0, 0.9]),
    )
    for k, v in overrides.items():
        setattr(s, k, v)
    return s


@pytest.mark.parametrize(
    ("name", "key"),
    [
        ("time_out", "timed_out"),
        ("base_contact", "fell_by_contact"),
        ("tilt", "fell_by_tilt"),
        ("lane", "left_lane"),
        ("stall", "stalled"),
    ],
)
def test_every_term_reports_its_own_episode_key(name, key):
    assert TERMINATIONS[name].episode_key == key
    assert TERMINATIONS[name].time_out == (name == "time_out")


def test_time_out_fires_at_the_episode_length():
    s = ns(episode_length_buf=torch.tensor([0, 9, 10, 11]), max_episode_length=10)
    assert fired("time_out", s) == [False, False, True, True]


def test_base_contact_fires_on_a_termination_link_above_the_threshold():
    force = torch.tensor([[0.0, 5.0], [0.5, 0.0], [2.0, 0.0], [1.0, 9.0]])  # (envs, links): link 0 is the base
    s = ns(link_floor_force=force, termination_idx=torch.tensor([0]), cfg=ns(asset=ns(contact_force_threshold=1.0)))
    assert fired("base_contact", s) == [False, False, True, False]  # 1.0 N is not above the threshold


def test_tilt_fires_past_its_limit_and_reads_the_limit_from_its_parameters():
    gravity_z = torch.tensor([-1.0, -0.6, -0.4, 0.5])
    s = ns(projected_gravity=torch.stack([torch.zeros(4), torch.zeros(4), gravity_z], dim=1))
    assert fired("tilt", s) == [False, False, True, True]
    assert fired("tilt", s, {"tilt": {"max_gravity_z": -0.7}}) == [False, True, True, True]


def test_lane_fires_sideways_past_the_half_width_before_the_goal_line_only():
    assert fired("lane", obstacle_state(), {"lane": {"half_width": 0.75}}) == [False, True, False, False]  # env 2: past
    assert fired("lane", obstacle_state(), {"lane": {"half_width": 1.0}}) == [False, False, False, False]


def test_stall_fires_after_its_timeout_before_the_goal_line_and_never_when_off():
    assert fired("stall", obstacle_state(), {"stall": {"timeout_s": 1.0}}) == [True, False, False, False]
    assert fired("stall", obstacle_state(), {"stall": {"timeout_s": 0.0}}) == [False] * 4


def test_unknown_term_missing_parameter_and_duplicate_are_refused():
    with pytest.raises(KeyError, match="terminations: unknown termination term.*'fall'"):
        resolve_termination_terms({"fall": {}})
    with pytest.raises(KeyError, match=r"terminations.tilt: missing parameter\(s\) \['max_gravity_z'\]"):
        resolve_termination_terms({"tilt": {}})
    with pytest.raises(KeyError, match=r"terminations.lane: unknown parameter\(s\) \['width'\]"):
        resolve_termination_terms({"lane": {"half_width": 1.0, "width": 2.0}})
    assert set(resolve_termination_terms({"tilt": None, "time_out": {}})) == {"time_out"}  # None: off

    def tilt(s):
        return s.projected_gravity[:, 2] > 0.0

    with pytest.raises(DuplicateTermError, match="termination term 'tilt' registered twice"):
        termination(episode_key="tilted")(tilt)


def test_the_env_logs_each_terms_share_of_the_finished_episodes_under_its_key():
    env_cfg, _ = task_registry.make_cfgs("go2_traverse")
    env_cfg.env.num_envs = 4
    env = task_registry.make_env("go2_traverse", env_cfg, verbose=False)
    finished = torch.tensor([True, True, False, True])
    for i, name in enumerate(env.termination_terms):
        env.termination_results[name][:] = False
        env.termination_results[name][: i % 3 + 1] = True  # term i ended envs 0..i%3 (a view of termination_fired)
    env._end_episodes(finished)
    log = env._book_log()
    assert {b.term.episode_key for b in env.termination_terms.values()} == {
        "timed_out",
        "fell_by_contact",
        "fell_by_tilt",
        "left_lane",
        "stalled",
    }
    for i, b in enumerate(env.termination_terms.values()):
        ended = min(i % 3 + 1, 2)  # of the finished envs 0, 1 and 3, those among 0..i%3
        assert float(log[b.term.episode_key]) == pytest.approx(ended / 3), b.term.episode_key


def test_the_old_obstacles_keys_of_the_lane_and_stall_set_their_terms():
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    set_dotted(cfg, "obstacles.lane_half_width", 1.0)
    set_dotted(cfg, "obstacles.stall_timeout_s", 3.0)
    set_dotted(cfg, "obstacles.stall_progress", 0.2)
    assert cfg.terminations.lane.half_width == 1.0 and cfg.terminations.stall.timeout_s == 3.0
    assert cfg.terminations.stall.progress == 0.2
