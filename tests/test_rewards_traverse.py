"""Known-answer tests for the traverse reward terms (legged_traverse.tasks.traverse.rewards) on fabricated state."""

from __future__ import annotations

import importlib
import math
import types

import pytest
import torch

from legged_traverse.envs import rewards as base_rewards
from legged_traverse.envs.rewards import REWARDS, reward
from legged_traverse.robots import go2
from legged_traverse.utils.math import quat_from_angle_axis, yaw_from_quat
from legged_traverse.utils.views import selector

MODULE = "legged_traverse.tasks.traverse.rewards"
N, A, FEET, LINKS = 4, 12, 4, len(go2.LINK_BODIES)
LEGS = ("FL", "FR", "RL", "RR")
JOINTS = [f"{leg}_{part}_joint" for leg in LEGS for part in ("hip", "thigh", "calf")]  # hips at 0, 3, 6, 9
HIP_IDX = torch.tensor([0, 3, 6, 9])
GO2_DEFAULT = torch.tensor([[go2.DEFAULT_JOINT_ANGLES[j] for j in JOINTS]])  # (1, 12)

BASE_TERMS = {n for n, t in REWARDS.items() if t.fn.__module__ == "legged_traverse.envs.rewards"}
NEW_TERMS = {
    "goal_reached",
    "goal_velocity",
    "yaw_tracking",
    "hip_position",
    "collision_links",
    "overspeed",
    "lean_away_from_obstacle",
    "wall_penetration",
    "delta_torques",
    "action_rate_norm",
    "dof_error",
    "feet_stumble",
}


@pytest.fixture(scope="module")
def rt():
    """The rewards_traverse module (importing it registers its terms)."""
    return types.SimpleNamespace(module=importlib.import_module(MODULE))


def make_cfg(
    k_positive: float = 1.0,
    k_negative: float = -3.0,
    yaw_k: float = 4.0,
    guide_weight: float = 0.5,
    natural_weight: float = 0.5,
) -> types.SimpleNamespace:
    """A config with the traverse terms' parameters (``rewards.<term>``), the paper's by default."""
    ns = types.SimpleNamespace
    rewards = ns(
        goal_velocity=ns(k_positive=k_positive, k_negative=k_negative),
        yaw_tracking=ns(k=yaw_k),
        hip_position=ns(guide_weight=guide_weight, natural_weight=natural_weight),
        lean_away_from_obstacle=ns(margin=0.5),
    )
    return ns(rewards=rewards, commands=ns(small_command_threshold=0.1))


def bound(name: str, s):
    """Reward term ``name`` with its parameters from ``s.cfg.rewards.<name>`` (none where it has no group)."""
    group = getattr(s.cfg.rewards, name, None)
    return REWARDS.resolve({name: dict(vars(group)) if group is not None else {}}, "rewards")[name].fn


def term(name: str, s) -> torch.Tensor:
    """Reward term ``name`` on state ``s``, with its parameters from ``s.cfg.rewards.<name>``."""
    return bound(name, s)(s)


def yaw_quat(yaw) -> torch.Tensor:
    yaw = torch.as_tensor(yaw, dtype=torch.float32)
    return quat_from_angle_axis(yaw, torch.tensor([0.0, 0.0, 1.0]).expand(*yaw.shape, 3))


def make_state(n: int = N, cfg=None, **overrides) -> types.SimpleNamespace:
    """A still, upright Go2 at its default pose, heading +x, with zero commands and no contacts."""
    s = types.SimpleNamespace(
        cfg=cfg if cfg is not None else make_cfg(),
        commands=torch.zeros(n, 4),
        base_quat=yaw_quat(torch.zeros(n)),
        base_lin_vel=torch.zeros(n, 3),
        base_ang_vel=torch.zeros(n, 3),
        hip_dof_idx=HIP_IDX.clone(),
        default_dof_pos=GO2_DEFAULT.clone(),
        dof_pos=GO2_DEFAULT.repeat(n, 1),
        torques=torch.zeros(n, A),
        last_torques=torch.zeros(n, A),
        actions=torch.zeros(n, A),
        last_actions=torch.zeros(n, A),
        collision_labels=torch.zeros(n, LINKS, dtype=torch.bool),
        feet_force=torch.zeros(n, FEET, 3),
        goal_crossed=torch.zeros(n, dtype=torch.bool),
        reset_buf=torch.zeros(n, dtype=torch.bool),
        time_out_buf=torch.zeros(n, dtype=torch.bool),
    )
    for k, v in overrides.items():
        setattr(s, k, v)
    if "base_yaw" not in overrides:  # the env derives it from base_quat at every state read
        s.base_yaw = yaw_from_quat(s.base_quat)
    if "heading_speed" not in overrides:  # the env keeps it once per step, before the rewards
        s.heading_speed = importlib.import_module(MODULE).heading_speed(s)
    s.hip_dofs = selector(s.hip_dof_idx, strided=True)  # as the env selects them (model_indices)
    return s


def random_state(seed: int = 0, n: int = N) -> types.SimpleNamespace:
    g = torch.Generator().manual_seed(seed)
    r = lambda *shape: torch.randn(*shape, generator=g)  # noqa: E731
    commands = r(n, 4)
    commands[:, 0] = commands[:, 0].abs()  # include standing (< 0.1) and walking commands
    commands[0, 0] = 0.0
    return make_state(
        n,
        commands=commands,
        base_quat=torch.nn.functional.normalize(r(n, 4), dim=1),
        base_lin_vel=r(n, 3),
        base_ang_vel=r(n, 3),
        dof_pos=r(n, A),
        default_dof_pos=r(1, A),
        torques=r(n, A),
        last_torques=r(n, A),
        actions=r(n, A),
        last_actions=r(n, A),
        collision_labels=r(n, LINKS) > 0,
        feet_force=r(n, FEET, 3) * 20,
        goal_crossed=r(n) > 0,
        reset_buf=r(n) > 0,
        time_out_buf=r(n) > 0,
        wall_penetration_depth=r(n).abs(),
        base_pos=r(n, 3) * 3,
        projected_gravity=torch.nn.functional.normalize(r(n, 3), dim=1),
        course=types.SimpleNamespace(cfg=types.SimpleNamespace(start_x=1.2), goal_x=torch.full((n,), 4.7)),
    )


def close(actual: torch.Tensor, expected) -> None:
    expected = torch.as_tensor(expected, dtype=actual.dtype)
    assert actual.shape == expected.shape, (actual.shape, expected.shape)
    torch.testing.assert_close(actual, expected, rtol=1e-5, atol=1e-6)


# ============================================================================ registration
def test_registers_exactly_the_new_terms_without_clobbering(rt):
    registered = {n for n, t in REWARDS.items() if t.fn.__module__ == MODULE}
    assert registered == NEW_TERMS
    assert len(BASE_TERMS) == 17
    for name in BASE_TERMS:
        assert REWARDS[name].fn is getattr(base_rewards, name), f"{name} was replaced"
    for name in NEW_TERMS:
        assert REWARDS[name].fn is getattr(rt.module, name)
        assert not hasattr(base_rewards, name)


def test_registering_an_existing_name_still_raises(rt):
    snapshot = dict(REWARDS)

    def torques(s):  # noqa: ARG001
        return torch.zeros(1)

    def goal_velocity(s):  # noqa: ARG001
        return torch.zeros(1)

    for fn in (torques, goal_velocity):
        with pytest.raises(ValueError, match="registered twice"):
            reward(fn)
    assert snapshot == REWARDS


# ============================================================================ task terms
def test_goal_velocity_known_answers(rt):
    cmd = lambda v, heading=0.0: [v, 0.0, 0.0, heading]  # noqa: E731
    cases = [
        # (command, forward speed, yaw, expected)
        (cmd(0.8), 0.8, 0.0, 1.0),  # at the commanded speed along the commanded heading: K+
        (cmd(0.8), 1.2, 0.0, 1.0),  # faster: capped at K+
        (cmd(0.8), 0.4, 0.0, 0.5),  # half speed: K+ * 0.5
        (cmd(0.8), -0.4, 0.0, -1.5),  # backwards: K- * |p / v_cmd| = -3 * 0.5
        (cmd(0.8), 0.8, math.radians(60), 0.5),  # yaw 60 deg off the heading: cos = 0.5
        (cmd(0.8), 0.8, math.radians(-60), 0.5),  # symmetric in the sign of the heading error
        (cmd(0.8), 0.8, math.radians(120), -1.5),  # facing away: projected backwards, K- * 0.5
        (cmd(0.8, math.pi / 2), 0.8, math.pi / 2, 1.0),  # heading +y, facing +y
        (cmd(0.8, 3.0), 0.8, -3.0, math.cos(2 * math.pi - 6.0)),  # error across ±pi: 0.283 rad, not 6 rad
        (cmd(0.8), 0.0, 0.0, 0.0),  # not moving: p == 0 -> L = 0
        (cmd(0.8), 0.8, math.pi / 2, 0.0),  # moving sideways to the heading: p = cos(90°)·v ≈ 0
        (cmd(0.0), 0.5, 0.0, 0.0),  # standing command: no reward, no division by 0
        (cmd(0.05), 0.5, 0.0, 0.0),  # below small_command_threshold: standing
        (cmd(0.05), -0.5, 0.0, 0.0),  # ... no penalty either
        (cmd(0.1), 0.05, 0.0, 0.5),  # at the threshold: evaluated
    ]
    n = len(cases)
    lin = torch.zeros(n, 3)
    lin[:, 0] = torch.tensor([c[1] for c in cases])
    lin[:, 1] = 0.7  # lateral velocity is ignored
    lin[:, 2] = -0.3
    s = make_state(
        n,
        commands=torch.tensor([c[0] for c in cases]),
        base_lin_vel=lin,
        base_quat=yaw_quat(torch.tensor([c[2] for c in cases])),
    )
    r = term("goal_velocity", s)
    assert torch.isfinite(r).all()
    close(r, [c[3] for c in cases])


def test_goal_velocity_reads_the_gains_and_yaw_rate_is_ignored(rt):
    s = make_state(
        3,
        cfg=make_cfg(k_positive=2.0, k_negative=-5.0),
        commands=torch.tensor([[1.0, 0.0, 0.9, 0.0], [1.0, 0.0, -0.9, 0.0], [1.0, 0.0, 0.0, 0.0]]),
        base_lin_vel=torch.tensor([[0.25, 0.0, 0.0], [-0.5, 0.0, 0.0], [3.0, 0.0, 0.0]]),
        base_ang_vel=torch.tensor([[0.0, 0.0, 2.0], [1.0, 1.0, 0.0], [0.0, 0.0, 0.0]]),
    )
    close(term("goal_velocity", s), [2.0 * 0.25, -5.0 * 0.5, 2.0])


def test_goal_velocity_uses_the_yaw_of_a_tilted_base(rt):
    """Heading is the yaw of the body x-axis; pitch or roll alone does not change it."""
    pitch = quat_from_angle_axis(torch.tensor([0.4]), torch.tensor([[0.0, 1.0, 0.0]]))
    s = make_state(
        1,
        commands=torch.tensor([[0.5, 0.0, 0.0, 0.0]]),
        base_lin_vel=torch.tensor([[0.5, 0.0, 0.0]]),
        base_quat=pitch,
    )
    close(term("goal_velocity", s), [1.0])


def test_yaw_tracking(rt):
    s = make_state(
        commands=torch.tensor([[0.0, 0.0, 0.5, 0.0], [0.0, 0.0, 0.5, 0.0], [0.8, 0.0, -0.5, 1.0], [0.0] * 4]),
        base_ang_vel=torch.tensor([[2.0, -1.0, 0.5], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, -0.5]]),
    )
    close(term("yaw_tracking", s), [1.0, math.exp(-4 * 0.5), math.exp(-4 * 0.5), math.exp(-4 * 0.5)])
    s.cfg = make_cfg(yaw_k=2.0)
    close(term("yaw_tracking", s), [1.0, math.exp(-1.0), math.exp(-1.0), math.exp(-1.0)])


def test_hip_position_zero_at_the_go2_default(rt):
    hips = GO2_DEFAULT[0, HIP_IDX]
    assert hips.tolist() == pytest.approx([0.1, -0.1, 0.1, -0.1])  # FL, FR, RL, RR: +left / -right
    close(term("hip_position", make_state()), [0.0] * N)


def test_hip_position_known_values(rt):
    def pose(fl, fr, rl, rr):
        q = GO2_DEFAULT.clone()
        q[0, HIP_IDX] = torch.tensor([fl, fr, rl, rr])
        return q

    dof = torch.cat(
        [
            pose(0.3, -0.1, 0.1, -0.1),  # FL +0.2: guide 0.2² (front axle) + 0.2² (left side) = 0.08; natural 0.04
            pose(0.3, -0.3, 0.3, -0.3),  # wider symmetric stance: guide 0; natural 4 x 0.2² = 0.16
            pose(0.3, 0.1, 0.3, 0.1),  # all hips +0.2 (leaning): guide 2 x 0.4² = 0.32; natural 0.16
            GO2_DEFAULT.clone(),
        ]
    )
    dof[3, [1, 2, 4, 11]] += torch.tensor([0.5, -0.4, 0.3, 0.2])  # thighs and calves do not count
    s = make_state(dof_pos=dof)
    close(term("hip_position", s), [0.5 * 0.08 + 0.5 * 0.04, 0.5 * 0.16, 0.5 * 0.32 + 0.5 * 0.16, 0.0])
    # the two weights are read from the config
    s.cfg = make_cfg(guide_weight=1.0, natural_weight=0.0)
    close(term("hip_position", s), [0.08, 0.0, 0.32, 0.0])
    s.cfg = make_cfg(guide_weight=0.0, natural_weight=2.0)
    close(term("hip_position", s), [0.08, 0.32, 0.32, 0.0])


def test_hip_position_follows_hip_dof_idx(rt):
    """Hips are picked by hip_dof_idx (FL, FR, RL, RR), wherever they sit in the joint vector."""
    idx = torch.tensor([9, 0, 6, 3])  # a different joint layout
    default = torch.zeros(1, A)
    default[0, idx] = torch.tensor([0.1, -0.1, 0.1, -0.1])
    dof = default.repeat(2, 1)
    dof[1, 9] += 0.2  # FL +0.2 -> 0.5 * 0.08 + 0.5 * 0.04
    s = make_state(2, hip_dof_idx=idx, default_dof_pos=default, dof_pos=dof)
    close(term("hip_position", s), [0.0, 0.06])


def test_collision_links_counts_flagged_links(rt):
    labels = torch.zeros(N, LINKS, dtype=torch.bool)
    labels[1, 0] = True  # base
    labels[2, [1, 5, 9, 13]] = True
    labels[3] = True
    r = term("collision_links", make_state(collision_labels=labels))
    assert r.dtype == torch.float32
    close(r, [0.0, 1.0, 4.0, float(LINKS)])


def test_overspeed_penalises_only_speed_above_the_command(rt):
    cmd = torch.zeros(N, 4)
    cmd[:, 0] = torch.tensor([0.5, 0.5, 0.5, 0.05])  # the last is a standing command
    vel = torch.zeros(N, 3)
    vel[:, 0] = torch.tensor([0.3, 0.5, 1.5, 1.0])
    close(term("overspeed", make_state(commands=cmd, base_lin_vel=vel)), [0.0, 0.0, 1.0, 0.0])


def test_overspeed_measures_speed_along_the_commanded_heading(rt):
    cmd = torch.zeros(2, 4)
    cmd[:, 0], cmd[:, 3] = 0.5, math.pi / 3  # heading 60 degrees off the base's yaw (0)
    vel = torch.zeros(2, 3)
    vel[:, 0] = torch.tensor([1.0, 2.0])  # along the heading: 0.5 and 1.0
    close(term("overspeed", make_state(2, commands=cmd, base_lin_vel=vel)), [0.0, 0.25])


# ============================================================================ regularisation
def test_delta_torques(rt):
    tau, last = torch.zeros(N, A), torch.zeros(N, A)
    tau[0] = last[0] = 5.0  # unchanged
    tau[1, 0], last[1, 0] = 3.0, -1.0  # Δ = 4
    tau[2, :2] = torch.tensor([1.0, 2.0])  # Δ = (1, 2)
    last[3] = 0.5
    close(term("delta_torques", make_state(torques=tau, last_torques=last)), [0.0, 16.0, 5.0, A * 0.25])


def test_action_rate_norm(rt):
    a, la = torch.zeros(N, A), torch.zeros(N, A)
    a[0] = la[0] = 1.0
    a[1, 0], a[1, 5] = 3.0, -4.0  # norm 5 (the square would be 25)
    a[2] = 0.5
    la[3, 2] = 2.0
    close(term("action_rate_norm", make_state(actions=a, last_actions=la)), [0.0, 5.0, 0.5 * math.sqrt(A), 2.0])


def test_dof_error_over_all_joints(rt):
    dev = torch.zeros(N, A)
    dev[1, 0] = 0.3  # a hip
    dev[2, [1, 2, 10]] = torch.tensor([0.1, -0.2, 0.2])  # thigh and calves count too
    dev[3] = -0.1
    s = make_state(dof_pos=GO2_DEFAULT + dev)
    close(term("dof_error", s), [0.0, 0.09, 0.09, A * 0.01])


def test_feet_stumble(rt):
    f = torch.zeros(7, FEET, 3)
    f[1, :] = torch.tensor([1.0, 2.0, 40.0])  # standing: mostly vertical
    f[2, 2] = torch.tensor([30.0, 40.0, 10.0])  # one foot: |F_hor| = 50 > 4 x 10
    f[3, 0] = torch.tensor([40.0, 0.0, 10.0])  # exactly 4 x: not a stumble
    f[4, 3] = torch.tensor([0.0, -41.0, -10.0])  # sign of either component does not matter
    f[5, :2] = torch.tensor([5.0, 0.0, 0.0])  # two feet against a wall with no vertical load: still 1
    f[6, 1] = torch.tensor([-24.0, 7.0, 6.0])  # |F_hor| = 25 > 24
    r = term("feet_stumble", make_state(7, feet_force=f))
    assert r.dtype == torch.float32
    close(r, [0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 1.0])


def test_goal_reached_pays_on_the_crossing_step_unless_it_is_a_failure(rt):
    crossed = torch.tensor([False, True, True, True, True])
    reset = torch.tensor([False, False, True, True, True])
    time_out = torch.tensor([False, False, True, False, False])
    r = term("goal_reached", make_state(5, goal_crossed=crossed, reset_buf=reset, time_out_buf=time_out))
    assert r.dtype == torch.float32
    # crossed on a walking step, on the time-out step (pays), and on two failing steps (a fall, a lane exit: no pay)
    close(r, [0.0, 1.0, 1.0, 0.0, 0.0])


# ============================================================================ contract
@pytest.mark.parametrize("name", sorted(NEW_TERMS))
@pytest.mark.parametrize("seed", [0, 1])
def test_new_terms_are_pure(rt, name, seed):
    s = random_state(seed)
    before = {k: v.clone() for k, v in vars(s).items() if isinstance(v, torch.Tensor)}
    cfg_before = {k: dict(vars(v)) for k, v in vars(s.cfg).items()}
    fn = bound(name, s)
    r = fn(s)
    assert r.shape == (N,) and r.dtype == torch.float32 and torch.isfinite(r).all()
    for k, v in before.items():
        assert torch.equal(getattr(s, k), v), f"{name} mutated {k}"
    assert {k: dict(vars(v)) for k, v in vars(s.cfg).items()} == cfg_before
    # the result is a fresh tensor: editing it leaves the state alone
    r.add_(123.0)
    for k, v in before.items():
        assert torch.equal(getattr(s, k), v), f"{name} returns a view of {k}"
    torch.testing.assert_close(fn(s), r - 123.0)


def test_lean_away_from_obstacle_counts_the_tilt_only_away_from_the_obstacle(rt):
    """A 16 deg lean costs sin^2(16 deg) well before the front edge and past the goal line, nothing near or in it."""
    lean = math.radians(16.0)
    x = torch.tensor([0.0, 0.69, 0.71, 1.5, 4.6, 4.8, 0.0])  # front edge 1.2, margin 0.5, goal line 4.7
    s = make_state(7, base_pos=torch.stack([x, torch.zeros(7), torch.full((7,), 0.3)], dim=1))
    s.projected_gravity = torch.tensor([0.0, -math.sin(lean), -math.cos(lean)]).repeat(7, 1)
    s.projected_gravity[6] = torch.tensor([0.0, 0.0, -1.0])  # upright, far before the obstacle
    s.course = types.SimpleNamespace(cfg=types.SimpleNamespace(start_x=1.2), goal_x=torch.full((7,), 4.7))
    r = term("lean_away_from_obstacle", s)
    expected = math.sin(lean) ** 2
    torch.testing.assert_close(r, torch.tensor([expected, expected, 0.0, 0.0, 0.0, expected, 0.0]))
