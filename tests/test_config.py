"""Tests for legged_traverse.utils.config."""

from __future__ import annotations

import pytest
import torch

from legged_traverse.utils.config import (
    class_to_dict,
    differences,
    instantiate,
    is_config_node,
    set_dotted,
)


def _make_cfgs() -> tuple[type, type]:
    """Builds fresh Base/Child config classes per test so in-place class edits cannot leak between tests."""

    class Base:
        seed = 1
        _private = "hidden"

        class env:
            num_envs = 4096
            obs_dims = [48, 187]

        class rewards:
            soft_limit = 0.9

            class weights:
                tracking_lin_vel = 1.0
                torques = -1e-5

        class control:
            stiffness = {"hip": 20.0, "knee": 25.0}

        class terrain:
            class flat:
                friction = 1.0

            class rough:
                friction = 0.5

            kinds = [flat, rough]

        def helper(self) -> int:
            return 3

        @property
        def derived(self) -> int:
            return 4

        @staticmethod
        def static_helper() -> int:
            return 5

    class Child(Base):
        seed = 2

        class rewards(Base.rewards):
            class weights(Base.rewards.weights):
                torques = -2e-4
                feet_air_time = 1.0

    return Base, Child


def test_class_to_dict_nested() -> None:
    Base, _ = _make_cfgs()
    d = class_to_dict(Base)
    assert d == {
        "seed": 1,
        "env": {"num_envs": 4096, "obs_dims": [48, 187]},
        "rewards": {"soft_limit": 0.9, "weights": {"tracking_lin_vel": 1.0, "torques": -1e-5}},
        "control": {"stiffness": {"hip": 20.0, "knee": 25.0}},
        "terrain": {
            "flat": {"friction": 1.0},
            "rough": {"friction": 0.5},
            "kinds": [{"friction": 1.0}, {"friction": 0.5}],
        },
    }
    # Definition order, inherited fields first.
    assert list(d) == ["seed", "env", "rewards", "control", "terrain"]


def test_class_to_dict_inheritance_and_instances() -> None:
    _, Child = _make_cfgs()
    d = class_to_dict(Child)
    assert d["seed"] == 2
    assert d["rewards"] == {
        "soft_limit": 0.9,
        "weights": {"tracking_lin_vel": 1.0, "torques": -2e-4, "feet_air_time": 1.0},
    }
    assert d["env"]["num_envs"] == 4096
    cfg = instantiate(Child)
    cfg.env.num_envs = 7
    cfg.extra = "added"
    d2 = class_to_dict(cfg)
    assert d2["env"]["num_envs"] == 7 and d2["extra"] == "added"
    assert {k: v for k, v in d2.items() if k not in ("env", "extra")} == {k: v for k, v in d.items() if k != "env"}


def test_class_to_dict_tuples_and_leaves() -> None:
    class A:
        class g1:
            v = 1

        class g2:
            v = 2

        groups = (g1, g2)
        mixed = [g1, 3, "s", None]
        tensor = torch.zeros(2)
        dtype = torch.float32

    d = class_to_dict(A)
    assert d["groups"] == ({"v": 1}, {"v": 2})
    assert d["mixed"] == [{"v": 1}, 3, "s", None]
    assert d["dtype"] is torch.float32
    assert isinstance(d["tensor"], torch.Tensor)
    with pytest.raises(TypeError):
        class_to_dict(3)


def test_is_config_node() -> None:
    Base, _ = _make_cfgs()
    assert is_config_node(Base) and is_config_node(instantiate(Base))
    for leaf in (1, 1.0, "s", None, [Base], {"a": 1}, torch.zeros(1), torch.float32, len):
        assert not is_config_node(leaf)


def test_instantiate_no_leakage_between_instances_and_class() -> None:
    Base, _ = _make_cfgs()
    a = instantiate(Base)
    b = instantiate(Base)
    assert a.rewards is not b.rewards and a.rewards.weights is not b.rewards.weights
    a.rewards.weights.tracking_lin_vel = 5.0
    a.env.obs_dims.append(1)
    a.control.stiffness["hip"] = 0.0
    a.terrain.kinds[0].friction = 0.1
    assert b.rewards.weights.tracking_lin_vel == 1.0
    assert Base.rewards.weights.tracking_lin_vel == 1.0
    assert b.env.obs_dims == [48, 187] and Base.env.obs_dims == [48, 187]
    assert b.control.stiffness["hip"] == 20.0 and Base.control.stiffness["hip"] == 20.0
    assert b.terrain.kinds[0].friction == 1.0 and Base.terrain.flat.friction == 1.0
    # Nested groups are instances of their nested classes, stored on the instance itself.
    assert (
        isinstance(a, Base)
        and isinstance(a.rewards, Base.rewards)
        and isinstance(a.rewards.weights, Base.rewards.weights)
    )
    assert "rewards" in vars(a) and "weights" in vars(a.rewards)
    # Methods and properties keep working; private attributes stay reachable through the class.
    assert a.helper() == 3 and a.derived == 4 and a.static_helper() == 5 and a._private == "hidden"


def test_instantiate_subclass_override_keeps_inherited_fields() -> None:
    Base, Child = _make_cfgs()
    c = instantiate(Child)
    assert c.seed == 2
    assert c.rewards.soft_limit == 0.9
    assert c.rewards.weights.tracking_lin_vel == 1.0
    assert c.rewards.weights.torques == -2e-4
    assert c.rewards.weights.feet_air_time == 1.0
    assert c.env.num_envs == 4096
    c.rewards.weights.tracking_lin_vel = 7.0
    c.env.num_envs = 1
    assert Base.rewards.weights.tracking_lin_vel == 1.0 and Child.rewards.weights.tracking_lin_vel == 1.0
    assert Base.env.num_envs == 4096
    assert instantiate(Base).rewards.weights.torques == -1e-5


def test_instantiate_tensors_are_copied() -> None:
    class A:
        t = torch.zeros(3)

    a = instantiate(A)
    a.t += 1
    assert float(A.t.sum()) == 0.0


def test_instantiate_from_instance_copies() -> None:
    Base, _ = _make_cfgs()
    a = instantiate(Base)
    a.env.num_envs = 3
    b = instantiate(a)
    assert b.env.num_envs == 3 and b.env is not a.env
    b.env.obs_dims.append(0)
    assert a.env.obs_dims == [48, 187]
    with pytest.raises(TypeError):
        instantiate(5)


def test_set_dotted_sets_one_setting_of_an_instance_only() -> None:
    Base, _ = _make_cfgs()
    c = instantiate(Base)
    set_dotted(c, "rewards.weights.torques", -2)  # an int may replace a float
    set_dotted(c, "env.obs_dims", [1, 2])
    assert c.rewards.weights.torques == -2 and c.env.obs_dims == [1, 2]
    assert Base.rewards.weights.torques == -1e-5 and Base.env.obs_dims == [48, 187]


def test_set_dotted_adds_a_term_or_a_setting_of_a_term_but_no_other_setting() -> None:
    c = instantiate(_make_cfgs()[0])
    set_dotted(c, "rewards.feet_air_time.weight", 1.0)  # a term's group is open: the registry checks its names
    set_dotted(c, "rewards.weights.new_setting", 2.0)
    assert class_to_dict(c)["rewards"]["feet_air_time"] == {"weight": 1.0}
    assert class_to_dict(c)["rewards"]["weights"]["new_setting"] == 2.0
    set_dotted(c, "rewards.weights", None)  # a term's group may be turned off, and on again by a setting
    set_dotted(c, "rewards.weights.torques", -1.0)
    assert class_to_dict(c)["rewards"]["weights"] == {"torques": -1.0}
    with pytest.raises(KeyError, match=r"unknown config key 'env.num_env' \(did you mean: env.num_envs\?\)"):
        set_dotted(c, "env.num_env", 8)
    with pytest.raises(KeyError, match="'reward'"):
        set_dotted(c, "reward.weights.x", 1.0)
    with pytest.raises(KeyError, match="'env.new'"):
        set_dotted(c, "env.new", 1.0)  # a group that is no term's: closed


@pytest.mark.parametrize(
    "path, value, message",
    [
        ("rewards.weights", 1.0, "is a group"),
        ("env.num_envs.x", 1, "is a setting, not a group"),
        ("env.num_envs", "many", "holds a int"),
        ("seed", True, "holds a int"),
        ("env.obs_dims", 3, "holds a list"),
    ],
)
def test_set_dotted_rejects_groups_and_wrong_types(path, value, message) -> None:
    c = instantiate(_make_cfgs()[0])
    with pytest.raises((KeyError, ValueError), match=message):
        set_dotted(c, path, value)


def test_differences_lists_changed_added_and_missing_settings_of_the_groups_only() -> None:
    saved = {"rewards": {"a": {"weight": 1.0}, "b": {"weight": 1.0, "range": [1, 2]}, "gone": {"weight": 3.0}}}
    now = {"rewards": {"a": {"weight": 2.0}, "b": {"weight": 1.0, "range": (1, 2)}, "new": {"weight": 0.5}}}
    saved["env"], now["env"] = {"num_envs": 8}, {"num_envs": 4096}
    assert differences(saved, now, ("rewards",)) == [
        "rewards.a.weight: 1.0 -> 2.0",
        "rewards.gone.weight: 3.0 -> (none)",
        "rewards.new.weight: (none) -> 0.5",
    ]  # a tuple equals the list it was saved as; env is not compared
    assert differences(saved, saved, ("rewards", "env")) == []


def test_differences_leave_out_a_term_that_is_off_on_both_sides() -> None:
    saved = {"rewards": {"a": {"weight": 0.0, "sigma": 1.0}, "b": {"sigma": 2.0}}, "events": {"push": None}}
    now = {"rewards": {"a": {"weight": -0.0, "sigma": 5.0}}, "events": {}}
    assert differences(saved, now, ("rewards", "events")) == []  # off: a weight of 0, no weight, None or absent
    now["rewards"]["a"]["weight"] = 1.0
    assert differences(saved, now, ("rewards",)) == ["rewards.a.sigma: 1.0 -> 5.0", "rewards.a.weight: 0.0 -> 1.0"]
