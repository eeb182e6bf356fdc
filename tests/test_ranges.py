"""Every numeric setting has a declared physical range, and a value outside it stops with one line (issue 28).

The walk covers every numeric leaf of every registered task's env and train config (numbers, lists of numbers,
numbers in dicts): each must have a declared range in ``legged_traverse/utils/declared_ranges.py`` or an exemption
by name with its reason, and the task's own values must lie inside. Then each range is exercised where it is checked:
the env config when the env binds the model (the added mass against the base's mass), the train config and the
options when the CLI reads them.
"""

from __future__ import annotations

import argparse
import math

import pytest

import legged_traverse.tasks  # noqa: F401  (registers the tasks)
from legged_traverse.registry import task_registry
from legged_traverse.terrain.obstacles import OBSTACLE_TYPES
from legged_traverse.utils.cli import apply_overrides, base_parser
from legged_traverse.utils.config import class_to_dict
from legged_traverse.utils.declared_ranges import check_added_mass, check_env_cfg, check_options, check_train_cfg
from legged_traverse.utils.ranges import RANGES, Range, numeric_leaves, show_value

GO2_BASE_MASS = 6.921  # [kg] the base body's mass in resources/robots/go2/go2.xml


def every_numeric_setting() -> dict[str, object]:
    """Every numeric setting key of every registered task, with what the table has for it."""
    found = {}
    for task in task_registry.names:
        env_cfg, train_cfg = task_registry.make_cfgs(task)
        leaves = [*numeric_leaves(class_to_dict(env_cfg), "env"), *numeric_leaves(class_to_dict(train_cfg), "train")]
        for key, _ in leaves:
            found[key] = RANGES.find(key)
    return found


def test_every_numeric_setting_of_every_task_has_a_declared_range_or_a_named_exemption():
    found = every_numeric_setting()
    undeclared = sorted(k for k, v in found.items() if v is None)
    assert not undeclared, f"numeric settings without a declared range: {undeclared}"
    declared = sorted(k for k, v in found.items() if isinstance(v, Range))
    exempt = {k: v for k, v in found.items() if isinstance(v, str)}
    assert all(reason.strip() for reason in exempt.values())
    print(f"{len(declared)} numeric settings with a declared range, {len(exempt)} exempt: {exempt}")
    assert len(declared) >= 170 and set(exempt) == {"train.runner.load_run"}


@pytest.mark.parametrize("task", task_registry.names)
def test_every_task_lies_inside_its_declared_ranges(task):
    env_cfg, train_cfg = task_registry.make_cfgs(task)
    check_env_cfg(env_cfg)
    check_added_mass(env_cfg, GO2_BASE_MASS)
    check_train_cfg(train_cfg)


# key, value, text the one line must hold (the key and the value are always in it)
ENV_CASES = [
    ("events.added_mass.range", [-100.0, -50.0], "[-50, 50] kg"),
    ("events.added_mass.range", [-7.0, 1.0], "must be above -6.921 kg"),  # inside [-50, 50]: the base's mass decides
    ("terminations.tilt.max_gravity_z", -1.5, "[-1, 0]"),
    ("rewards.collision_force.saturation", 0.0, "(0, inf) N"),
    ("observations.terms.dof_vel.scale", 0.0, "(0, 1000]"),
    ("observations.terms.commands.scale", [2.0, 2.0], "3 numbers"),
    ("terminations.stall.progress", 0.0, "(0, 10] m"),
    ("events.push.max_vel_xy", -1.0, "[0, 10] m/s"),
    ("events.friction.range", [0.5], "[low, high] with low <= high"),
    ("events.friction.range", [1.2, 0.5], "is reversed"),
    ("commands.ranges.lin_vel_x", [math.nan, math.nan], "[-5, 5] m/s"),
    ("env.episode_length_s", math.inf, "(0, inf) s"),
    ("init_state.rot", [1.0, 0.0, 0.0, 0.5], "norm 1"),
    ("sim.dt", 0.5, "(0, 0.1] s"),
    ("control.decimation", 2.5, "whole numbers"),
]


def _set(cfg, dotted: str, value) -> None:
    *groups, leaf = dotted.split(".")
    node = cfg
    for g in groups:
        node = getattr(node, g)
    setattr(node, leaf, value)


@pytest.mark.parametrize(("key", "value", "text"), ENV_CASES, ids=[f"{c[0]}={c[1]}" for c in ENV_CASES])
def test_env_setting_outside_its_range_is_one_line_naming_key_value_and_range(key, value, text):
    env_cfg, _ = task_registry.make_cfgs("go2_traverse")
    _set(env_cfg, key, value)
    with pytest.raises(ValueError) as e:
        check_env_cfg(env_cfg)
        check_added_mass(env_cfg, GO2_BASE_MASS)
    msg = str(e.value)
    assert "\n" not in msg and f"env.{key} = " in msg and text in msg, msg


def test_the_env_checks_its_config_when_it_binds_the_model():
    """The added mass is held to the base's mass of the model the env loads, before any step (and any compile)."""
    env_cfg, _ = task_registry.make_cfgs("go2_flat")
    env_cfg.env.num_envs = 1
    env_cfg.events.added_mass.range = [-7.5, -7.0]
    with pytest.raises(ValueError, match=r"env\.events\.added_mass\.range = \[-7.5, -7\] leaves the base -0.579 kg"):
        task_registry.make_env("go2_flat", env_cfg, device="cpu", verbose=False)


TRAIN_CASES = [
    ("runner.save_interval", 0, "whole numbers in [1, inf)"),
    ("runner.max_iterations", 0, "whole numbers in [1, inf)"),
    ("algorithm.gamma", 1.5, "[0, 1]"),
    ("algorithm.learning_rate", 0.0, "(0, 1]"),
    ("actor.hidden_dims", [512, 0], "one or more"),
]


@pytest.mark.parametrize(("key", "value", "text"), TRAIN_CASES, ids=[f"{c[0]}={c[1]}" for c in TRAIN_CASES])
def test_train_setting_outside_its_range_is_one_line(key, value, text):
    _, train_cfg = task_registry.make_cfgs("go2_traverse")
    _set(train_cfg, key, value)
    with pytest.raises(ValueError) as e:
        check_train_cfg(train_cfg)
    msg = str(e.value)
    assert "\n" not in msg and f"train.{key} = " in msg and text in msg, msg


def test_the_cli_holds_options_and_the_train_config_to_their_ranges():
    env_cfg, train_cfg = task_registry.make_cfgs("go2_flat")
    args = base_parser("t").parse_args(["--set", "train.runner.save_interval=0"])
    with pytest.raises(ValueError, match=r"train\.runner\.save_interval = 0"):
        apply_overrides(env_cfg, train_cfg, args)
    cases = (
        (["--max_iterations", "0"], r"--max_iterations = 0 is outside its range"),
        (["--seed", "-1"], "--seed = -1"),
    )
    for argv, text in cases:
        env_cfg, train_cfg = task_registry.make_cfgs("go2_flat")
        with pytest.raises(ValueError, match=text):
            apply_overrides(env_cfg, train_cfg, base_parser("t").parse_args(argv))


@pytest.mark.parametrize(
    ("option", "value", "text"),
    [
        ("speed", math.nan, "--speed = nan is outside its range: (0, 5] m/s"),
        ("episode_s", math.inf, "--episode_s = inf is outside its range: (0, 3600] s"),
        ("speeds", [math.nan, 0.5], "--speeds = [nan, 0.5] is outside its range"),
        ("every_s", 0.0, "--every_s = 0"),
        ("seconds", -1.0, "--seconds = -1"),
        ("max_points", 4, "--max_points = 4 is outside its range: whole numbers in [5, inf) (t-SNE needs 5 states)"),
    ],
)
def test_option_outside_its_range_is_one_line(option, value, text):
    with pytest.raises(ValueError) as e:
        check_options(argparse.Namespace(**{option: value}))
    assert str(e.value).startswith(text), str(e.value)


@pytest.mark.parametrize("name", sorted(OBSTACLE_TYPES))
def test_an_obstacle_value_must_lie_within_a_factor_of_its_ranges(name):
    cls = OBSTACLE_TYPES[name]
    lo, hi = cls.value_bounds()
    for v in (*cls.train_range, *cls.test_range, lo, hi):
        cls.check_value(v, "--value")
    for v in (hi * 1.01 + 0.01, math.nan, 5.0 if hi < 5.0 else -1.0):
        with pytest.raises(ValueError) as e:
            cls.check_value(v, "--value")
        assert str(e.value) == cls.value_range().error("--value", v), str(e.value)
        assert str(e.value).startswith(
            f"--value = {show_value(v)} is outside its range: [{lo:g}, {hi:g}] (obstacle '{name}'"
        )


def test_an_obstacle_override_outside_the_factor_is_refused():
    from legged_traverse.terrain.course import make_obstacles

    env_cfg, _ = task_registry.make_cfgs("go2_traverse")
    env_cfg.obstacles.overrides = {"crack": {"train_range": [5.0, 5.0]}}
    key = r"env\.obstacles\.overrides\.crack\.train_range"
    with pytest.raises(ValueError, match=rf"{key} = 5 is outside its range: \[0.14, 0.76\] \(obstacle 'crack'"):
        make_obstacles(env_cfg.obstacles)


def test_a_user_setting_can_declare_its_range():
    from legged_traverse.utils.ranges import RangeTable, check_tree

    table = RangeTable()
    table.declare("env.my_group.*", Range(low=0, unit="m"))
    table.exempt("env.my_group.name_like", "not a quantity")
    check_tree({"my_group": {"a": 1.0, "name_like": -3}}, "env", table)
    with pytest.raises(ValueError, match=r"env\.my_group\.a = -1 is outside its range: \[0, inf\) m"):
        check_tree({"my_group": {"a": -1.0}}, "env", table)
    with pytest.raises(ValueError, match="needs a reason"):
        table.exempt("env.x", "")


def test_every_range_error_is_worded_in_one_place():
    """``Range.error`` words the line; the table, ``Range.check`` and an obstacle's value check all give it."""
    rng = Range(low=1, integer=True)
    assert rng.error("--steps", 3) is None
    assert rng.error("--steps", 0) == "--steps = 0 is outside its range: whole numbers in [1, inf)"
    with pytest.raises(ValueError) as direct:
        rng.check("--steps", 0)
    with pytest.raises(ValueError) as table:
        RANGES.check("--steps", 0)
    assert str(direct.value) == str(table.value) == rng.error("--steps", 0)
    RANGES.check("--no_such_option", -5)  # nothing declared: nothing checked
    crack = OBSTACLE_TYPES["crack"]
    assert isinstance(crack.value_range(), Range)
    assert (crack.value_range().low, crack.value_range().high) == crack.value_bounds()
