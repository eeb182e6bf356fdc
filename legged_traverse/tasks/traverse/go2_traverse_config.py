"""Unitree Go2 walking into obstacles it cannot see: the ``go2_traverse`` task and its teacher.

Paper §II, Tables I, III and V. The student's configs are in
:mod:`legged_traverse.tasks.traverse.go2_traverse_student_config`.
"""

from __future__ import annotations

from legged_traverse.envs.base_config import LeggedRobotCfg, LeggedRobotCfgPPO
from legged_traverse.robots.go2 import Go2Cfg

# Every default that departs from the paper carries a one-line reason here; the experiments behind them are listed,
# setting by setting, in docs/experiments/README.md.


class Go2TraverseCfg(Go2Cfg):
    """Env config of ``go2_traverse``: the Go2 on an obstacle course, with the traverse rewards and terminations."""

    class commands(Go2Cfg.commands):
        heading_command = True

        class ranges(Go2Cfg.commands.ranges):
            lin_vel_x = [0.0, 1.0]  # speed along the obstacle direction [m/s]
            lin_vel_y = [0.0, 0.0]
            ang_vel_yaw = [-1.0, 1.0]  # limits of the heading controller's yaw-rate command
            heading = [0.0, 0.0]  # the obstacle direction (course +x)

    class obstacles:
        # Relative share of envs per obstacle type (names of registered Obstacle subclasses).
        proportions = {"highland": 1.0, "barrier": 1.0, "tunnel": 1.0, "crack": 1.0}
        overrides: dict = {}  # per type attribute overrides, e.g. {"tunnel": {"length": 3.0}}
        num_levels = 10  # curriculum levels from easy (0) to hard (num_levels - 1)
        max_init_level = 3
        use_test_ranges = False  # evaluate on the paper's test ranges instead of the train ranges
        start_x = 1.2  # [m] front edge of the obstacle ahead of the spawn point
        curriculum = True
        travel_fraction_up = 0.5  # travelled > this x commanded distance -> harder, else easier

        class penetrable:
            """The penetrable-wall stage (docs/guides/curriculum.md); ``types = []``: off."""

            types: list = []  # obstacle types whose walls start penetrable (no contact, wall_penetration instead)
            solid_from_step = 0  # policy steps (iterations x 24): the solid-wall probability ramps from 0 here ...
            solid_full_step = 0  # ... to 1 here
            penetration_link_radius = 0.02  # [m] one sphere radius for every link body (curriculum.md: why one)

    class collision_domain:
        size = [0.90, 0.40, 0.50]  # [m] length x width x height, centred on the base in its yaw frame
        resolution = 0.05  # [m]; must divide every extent

    class asset(Go2Cfg.asset):
        collision_force_threshold = 1.0  # [N] link-obstacle force above which c_t = 1
        feet_support_is_ground = True  # a foot standing on an obstacle's top is support, not a collision

    class rewards:
        """Table III's terms, and the additions that each carry their reason (a fresh group: no base term)."""

        only_positive_rewards = False  # the goal-velocity penalty for moving backwards (K-) must reach PPO
        soft_dof_pos_limit = LeggedRobotCfg.rewards.soft_dof_pos_limit

        class goal_velocity:
            weight = 1.5
            k_positive = 1.0  # K+
            k_negative = -3.0  # K-

        class yaw_tracking:
            weight = 0.5
            k = 4.0  # exp(-k |w_cmd - w|)

        class hip_position:
            weight = -0.5
            guide_weight = 0.5  # W1
            natural_weight = 0.5  # W2

        # Table III's collision term at its -10, as contact force on the thighs and calves; the shipped teacher was
        # trained with collision_links = -2 instead (2026-12-13_collision_weight.md).
        class collision_force(LeggedRobotCfg.rewards.collision_force):
            weight = -10.0

        class collision_links:
            weight = 0.0

        class overspeed:
            weight = -2.0  # not in Table III: without it the teacher runs ~1.6 m/s at every command (speed sweep)

        class lean_away_from_obstacle:
            weight = 0.0  # off (not in Table III); the teachers lean 10-19 deg on open ground (speed sweep roll_deg)
            margin = 0.5  # [m] before the front edge where the tilt stops counting (the head touches at ~0.34 m)

        class lin_vel_z:
            weight = -0.5

        class ang_vel_xy:
            weight = -0.01

        class dof_acc:
            weight = -2.5e-7

        class action_rate_norm:
            weight = -0.1

        class delta_torques:
            weight = -1.0e-7

        class torques:
            weight = -1.0e-5

        class dof_error:
            weight = -0.04

        class feet_stumble:
            weight = -1.0

        class dof_pos_limits:
            weight = -10.0

        class feet_air_time(LeggedRobotCfg.rewards.feet_air_time):
            weight = 1.0  # not in Table III: lifts the feet (2026-12-13_teacher_from_scratch.md)

        class termination:
            weight = -500.0  # not in Table III: -10 per fall; a free fall taught the teacher to dive (fall_penalty)

        class goal_reached:
            weight = 0.0  # not in Table III: a one-off bonus at the goal line, 500 = +10 (2026-12-14_highland.md)

        class wall_penetration:
            weight = 0.0  # the penetrable-wall stage's term; -5.0 suggested with it on (docs/guides/curriculum.md)

        class feet_clearance(LeggedRobotCfg.rewards.feet_clearance):
            """Off; the highland fine-tunes turn it on (weight -30, target 0.1: 2026-12-14_highland.md)."""

    class terminations(Go2Cfg.terminations):
        class lane:
            half_width = 0.75  # [m] sideways before the goal line: a failure (else it walks around; lane_rule)

        class stall:
            timeout_s = 0.0  # [s] > 0: walking-commanded this long without progress is a failure; 0 = off
            progress = 0.1  # [m] along x that restarts the stall clock (stall_time)

    class observations(Go2Cfg.observations):
        history_length = 10

        class groups(Go2Cfg.observations.groups):
            collision_domain = ["collision_domain"]  # h_t (privileged)
            collision_labels = ["collision_labels"]  # c_t (label)
            collision_forces = ["collision_forces"]  # per-link |F| against obstacles (label)

        class terms(Go2Cfg.observations.terms):
            class collision_domain:
                """h_t: which grid points around the base lie inside an obstacle."""

            class collision_labels:
                """c_t: which links collide with an obstacle."""

            class collision_forces:
                """|F| per link against obstacles [N]."""

    class sim(Go2Cfg.sim):
        nconmax = 64
        njmax = 320


class Go2TraverseCfgPPO(LeggedRobotCfgPPO):
    """The teacher: PPO (Table V) with the estimator losses, on the Table I networks."""

    class runner(LeggedRobotCfgPPO.runner):
        class_name = "rsl_ext.runners.teacher_runner:TeacherRunner"
        experiment_name = "go2_traverse"
        num_steps_per_env = 24
        max_iterations = 12000  # the paper's teacher budget
        save_interval = 100
        record_interval = 0  # > 0: a rerun recording of a training rollout every N iterations (needs rerun-sdk)
        record_envs = 4
        obs_groups = {
            "actor": ["policy", "history", "privileged", "collision_domain"],
            "critic": ["policy", "privileged", "base_velocity", "collision_domain"],
        }

    class algorithm(LeggedRobotCfgPPO.algorithm):
        class_name = "rsl_ext.algorithms.ppo_aux:PPOAux"
        reward_normalization = False  # Table V: on; off until a GPU A/B shows it costs no success
        learning_rate = 2.0e-4
        schedule = "fixed"
        gamma = 0.99
        lam = 0.95
        num_learning_epochs = 5
        num_mini_batches = 4
        entropy_coef = 0.001  # Table V: 0.01, under which the action std grew to ~2 (2026-12-13_collision_weight.md)
        value_loss_coef = 1.0
        clip_param = 0.2
        aux_cfg = {
            "collision_coef": 1.0,
            "collision_pos_weight": 5.0,  # collisions are rare next to free steps
            "velocity_coef": 1.0,
            "roa_estimator_coef": 1.0,
            "roa_regularizer": {"start": 0.0, "end": 1.0, "start_iter": 500, "end_iter": 3000},
            "learning_rate": 1.0e-3,
        }

    class actor(LeggedRobotCfgPPO.actor):
        class_name = "rsl_ext.models.teacher:TeacherModel"
        hidden_dims = [512, 256, 128]
        domain_encoder_dims = [256, 128, 64]
        domain_latent_dim = 32
        privileged_encoder_dims = [64, 32]
        privileged_latent_dim = 8
        velocity_dims = [128, 64]
        collision_steps = 10
        privileged_steps = 5
