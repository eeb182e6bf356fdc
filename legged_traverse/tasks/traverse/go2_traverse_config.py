"""Unitree Go2 walking into obstacles it cannot see: the ``go2_traverse`` task and its teacher.

Paper §II, Tables I, III and V. The student's configs are in
:mod:`legged_traverse.tasks.traverse.go2_traverse_student_config`.
"""

from __future__ import annotations

from legged_traverse.tasks.flat.go2_flat_config import Go2FlatCfg, Go2FlatCfgPPO
from legged_traverse.utils.config import moved_key


class Go2TraverseCfg(Go2FlatCfg):
    """Env config of ``go2_traverse``: the Go2 on an obstacle course, with the traverse rewards and terminations."""

    class commands(Go2FlatCfg.commands):
        heading_command = True

        class ranges(Go2FlatCfg.commands.ranges):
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
        # [m] the stall clock (stall_time, which terminations.stall reads) restarts each time the base gets this much
        # further along x
        stall_progress = 0.1

        class penetrable:
            # The penetrable-wall stage (legged_traverse/terrain/penetrable_walls.py, docs/guides/curriculum.md): the
            # walls of these obstacle types start penetrable, no contact but the wall_penetration reward term instead,
            # and turn solid over the ramp below. [] = off.
            types: list = []
            # Ramp of the probability that a reset env of a listed type gets solid walls, 0 at solid_from_step to 1 at
            # solid_full_step, in policy steps of the env's common_step_counter: iterations x
            # runner.num_steps_per_env (24), e.g. 48000 = iteration 2000. Equal: all solid from that step on.
            solid_from_step = 0
            solid_full_step = 0
            # [m] One radius for spheres around every link body's origin. Not per-link radii from the collision geoms:
            # a sphere that covers the trunk box (0.2 m) is wider than any crack, so it would charge an upright robot
            # centred in the crack as much as a rolled one. The thigh, calf and foot origins, |y| 0.14-0.17 m in the
            # default pose, are the widest points of an upright robot; 0.02 m is about the legs' half thickness.
            penetration_link_radius = 0.02

    class collision_domain:
        size = [0.90, 0.40, 0.50]  # [m] length x width x height, centred on the base in its yaw frame
        resolution = 0.05  # [m]; must divide every extent

    class asset(Go2FlatCfg.asset):
        collision_force_threshold = 1.0  # [N] link-obstacle force above which c_t = 1
        feet_support_is_ground = True  # a foot standing on an obstacle's top is support, not a collision

    class rewards(Go2FlatCfg.rewards):
        only_positive_rewards = False  # the goal-velocity penalty for moving backwards (K-) must reach PPO

        class params(Go2FlatCfg.rewards.params):
            class goal_velocity:
                k_positive = 1.0  # K+
                k_negative = -3.0  # K-

            class yaw_tracking:
                k = 4.0  # exp(-k |w_cmd - w|)

            class hip_position:
                guide_weight = 0.5  # W1
                natural_weight = 0.5  # W2

        class scales:  # Table III (a fresh group: none of go2_flat's terms)
            goal_velocity = 1.5
            yaw_tracking = 0.5
            hip_position = -0.5
            # Table III's collision term at its -10: contact force on the penalised links (asset.penalize_contacts_on:
            # thighs and calves, as legged_gym), saturating at rewards.params.collision_force.saturation per link. The
            # head and hips that probe an obstacle are free. The shipped teacher was trained with collision_links = -2
            # instead (all links, counted; docs/experiments/2026-12-13_collision_weight.md); their GPU A/B is owed.
            collision_force = -10.0
            collision_links = 0.0
            # Not in Table III: forward speed above the command, squared. Without it the shipped teacher runs
            # ~1.6 m/s at every command from 0.4 to 1.0 m/s (docs/results/speed_sweep.jsonl).
            overspeed = -2.0
            lin_vel_z = -0.5
            ang_vel_xy = -0.01
            dof_acc = -2.5e-7
            action_rate_norm = -0.1
            delta_torques = -1.0e-7
            torques = -1.0e-5
            dof_error = -0.04
            feet_stumble = -1.0
            dof_pos_limits = -10.0
            feet_air_time = 1.0  # not in Table III: lifts the feet (docs/experiments/2026-12-13_collision_weight.md)
            # Not in Table III: -500 x the policy dt (0.02 s) = -10 per fall. Without it a fall is free, and the
            # teacher on the paper's terms learned to put its chin on the floor as soon as it sensed a highland or a
            # crack (0 % even at their easiest); -1 per fall stopped that at the highland, the crack needed -10
            # (docs/experiments/2026-12-13_fall_penalty.md). 0.0 gives the paper's reward.
            termination = -500.0
            # Not in Table III: a one-off bonus on crossing the goal line (500 x 0.02 s = +10, the fall penalty's
            # mirror). 0 = off (docs/experiments/2026-12-14_highland.md).
            goal_reached = 0.0
            # Penetrable-wall stage only (obstacles.penetrable): summed depth [m] of the link spheres in penetrable
            # walls. 0 = off. Suggested with the stage on: -5.0 (untrained guess; an upright Go2 centred in a 0.28 m
            # crack reaches 0.32 m in, -1.6 per s, about the goal-velocity reward; docs/guides/curriculum.md).
            wall_penetration = 0.0

    class terminations(Go2FlatCfg.terminations):
        class lane:
            # [m] An episode ends, as a failure, if the base gets farther than this sideways from where it started
            # before it passes the obstacle's goal line: each world holds one obstacle on open ground, and without a
            # lane the teacher learned to walk around the highland, the tunnel and the crack. Narrower than each of
            # them (less a robot's half width), wide enough to sidestep a barrier.
            # docs/experiments/2026-12-13_lane_rule.md
            half_width = 0.75

        class stall:
            # [s] > 0: an episode also ends, as a failure, when the robot, commanded to walk, has not got
            # obstacles.stall_progress further along x for this long before the goal line: a stop in front of an
            # obstacle. 0 = off.
            timeout_s = 0.0

    class observations(Go2FlatCfg.observations):
        collision_domain = ["collision_domain"]  # h_t (privileged)
        collision_labels = ["collision_labels"]  # c_t (label)
        collision_forces = ["collision_forces"]  # per-link |F| against obstacles (label)
        history_length = 10

    class sim(Go2FlatCfg.sim):
        nconmax = 64
        njmax = 320


# The traverse reward parameters, settings of the rewards group before they became the terms' own (rewards.params).
moved_key("rewards.goal_velocity_k_positive", "rewards.params.goal_velocity.k_positive")
moved_key("rewards.goal_velocity_k_negative", "rewards.params.goal_velocity.k_negative")
moved_key("rewards.yaw_tracking_k", "rewards.params.yaw_tracking.k")
moved_key("rewards.hip_guide_weight", "rewards.params.hip_position.guide_weight")
moved_key("rewards.hip_natural_weight", "rewards.params.hip_position.natural_weight")
# The lane and stall rules' thresholds, settings of the obstacles group before they became the terms' own.
moved_key("obstacles.lane_half_width", "terminations.lane.half_width")
moved_key("obstacles.stall_timeout_s", "terminations.stall.timeout_s")


class Go2TraverseCfgPPO(Go2FlatCfgPPO):
    """The teacher: PPO (Table V) with the estimator losses, on the Table I networks."""

    class runner(Go2FlatCfgPPO.runner):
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

    class algorithm(Go2FlatCfgPPO.algorithm):
        class_name = "rsl_ext.algorithms.ppo_aux:PPOAux"
        # Table V: yes. Off until a GPU A/B shows it costs no success (rsl_ext/algorithms/reward_normalization.py).
        reward_normalization = False
        learning_rate = 2.0e-4
        schedule = "fixed"
        gamma = 0.99
        lam = 0.95
        num_learning_epochs = 5
        num_mini_batches = 4
        # Table V: 0.01. With it the action std of every teacher whose episodes mostly fail grew to ~2 (0.5 rad of noise
        # on each joint target); 0.001 let it fall to 0.4 (docs/experiments/2026-12-13_collision_weight.md).
        entropy_coef = 0.001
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

    class actor(Go2FlatCfgPPO.actor):
        class_name = "rsl_ext.models.teacher:TeacherModel"
        hidden_dims = [512, 256, 128]
        domain_encoder_dims = [256, 128, 64]
        domain_latent_dim = 32
        privileged_encoder_dims = [64, 32]
        privileged_latent_dim = 8
        velocity_dims = [128, 64]
        collision_steps = 10
        privileged_steps = 5
