"""legged_gym-style nested configuration classes for every legged task.

Subclass a config and override only what differs::

    class MyCfg(LeggedRobotCfg):
        class rewards(LeggedRobotCfg.rewards):
            class scales(LeggedRobotCfg.rewards.scales):
                collision = -10.0

A fresh instance is built per env (see ``legged_traverse.utils.config.instantiate``), so edits never leak.
"""

from __future__ import annotations

import math
import os

from legged_traverse.utils.config import moved_key, switched_key

RESOURCES_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "resources")


class LeggedRobotCfg:
    """Env config of the base :class:`~legged_traverse.envs.legged_robot.LeggedRobot`; tasks subclass its groups."""

    class env:
        num_envs = 4096
        num_actions = 12
        episode_length_s = 20.0  # episode time-out, reported separately (bootstrapped by PPO)

    class terrain:
        friction = 1.0  # nominal friction of every geom (randomised by events.friction)

    class commands:
        resampling_time = 10.0  # [s]
        heading_command = True  # yaw rate computed from a heading error
        heading_stiffness = 0.5  # yaw-rate command per rad of heading error
        small_command_threshold = 0.1  # planar speed commands below this [m/s] become zero (standing)

        class ranges:
            lin_vel_x = [0.0, 1.0]  # [m/s]
            lin_vel_y = [0.0, 0.0]  # [m/s]
            ang_vel_yaw = [-1.0, 1.0]  # [rad/s]
            heading = [-math.pi, math.pi]  # [rad]

    class init_state:
        pos = [0.0, 0.0, 0.32]  # base position [m]
        rot = [1.0, 0.0, 0.0, 0.0]  # base quaternion, MuJoCo order w x y z
        default_joint_angles: dict[str, float] = {}  # joint name -> target angle [rad] at action 0
        dof_pos_reset_scale = [0.5, 1.5]  # reset joint angles = default * U(range)
        base_vel_reset = 0.5  # reset base linear/angular velocity ~ U(-v, v)

    class control:
        stiffness = 20.0  # PD kp of the position actuators [N m / rad]
        damping = 0.5  # PD kd [N m s / rad]
        action_scale = 0.25  # target = default + scale * action
        decimation = 4  # physics steps per policy step
        # The PD law, legged_gym's by default: tau = clip(kp (q* - q) - kd qd, -tau_max, tau_max) every physics step,
        # from an unclamped target q* and the model's per-joint torque limits (actuator forcerange). True clamps q* to
        # the joint range first (the position actuators' ctrlrange): the law of policies trained before 2026-12-16,
        # which caps e.g. the Go2 knee's extension torque far below its limit; their env_cfg.json records it.
        clamp_targets_to_joint_range = False

    class asset:
        file = ""
        foot_bodies: list[str] = []
        hip_joints: list[str] = []  # abduction joints, in the order FL, FR, RL, RR
        link_bodies: list[str] = []  # every body that gets a contact sensor
        penalize_contacts_on: list[str] = []  # substrings of link bodies (collision reward)
        terminate_after_contacts_on: list[str] = []  # substrings of link bodies (termination)
        contact_force_threshold = 1.0  # [N] above this a sensed contact counts

    class events:
        """Domain randomisation and pushes (``envs/events.py``), each a group of its parameters.

        ``None`` turns an inherited event off (CLI: ``--set env.events.push=None``). Reset events draw anew at every
        reset; an interval event fires on a per-env timer of ``interval_s``.
        """

        class friction:
            range = [0.5, 1.25]  # x the nominal friction of every geom

        class added_mass:
            range = [-1.0, 2.0]  # [kg] on the base

        class com_displacement:
            range = [-0.05, 0.05]  # [m] per axis, the base's centre of mass

        class motor_strength:
            range = [0.9, 1.1]  # multiplies kp and kd (the whole PD torque)

        class push:
            interval_s = 15.0
            max_vel_xy = 1.0  # [m/s]

    class rewards:
        class scales:
            termination = -0.0
            tracking_lin_vel = 1.0
            tracking_ang_vel = 0.5
            lin_vel_z = -2.0
            ang_vel_xy = -0.05
            orientation = -0.0
            torques = -0.0002
            dof_vel = -0.0
            dof_acc = -2.5e-7
            base_height = -0.0
            feet_air_time = 1.0
            collision = -1.0
            action_rate = -0.01
            stand_still = -0.0
            dof_pos_limits = -0.0

        class params:
            """Each term's keyword parameters, by term name (the term's scale is in ``scales``).

            Every parameter a term takes must be given here, for the terms with a non-zero scale.
            """

            class tracking_lin_vel:
                sigma = 0.25

            class tracking_ang_vel:
                sigma = 0.25

            class feet_air_time:
                target = 0.5  # [s]

            class feet_clearance:
                target = 0.08  # [m] height of a swinging foot's centre

            class base_height:
                target = 0.3  # [m]

            class collision_force:
                saturation = 20.0  # [N] a penalised link's contact force at which the term counts 1

        only_positive_rewards = True  # clip the summed reward at zero (helps early training)
        soft_dof_pos_limit = 0.9  # fraction of the joint range before dof_pos_limits penalises (the env's soft limits)

    class terminations:
        """Terms that end an episode (``envs/terminations.py`` and the task's own), each a group of its parameters.

        ``None`` turns an inherited term off. Each logs the share of finished episodes it ended under ``Episode/``.
        """

        class time_out:
            """``env.episode_length_s`` reached: a time-out, bootstrapped by PPO."""

        class base_contact:
            """A link of ``asset.terminate_after_contacts_on`` on the floor."""

        class tilt:
            max_gravity_z = -0.5  # gravity's z in the base frame above this: tilted past 60°

    class normalization:
        class obs_scales:
            lin_vel = 2.0
            ang_vel = 0.25
            dof_pos = 1.0
            dof_vel = 0.05

        clip_observations = 100.0
        clip_actions = 100.0

    class noise:
        add_noise = True
        noise_level = 1.0

        class noise_scales:  # uniform noise half-width per observation term, before the term's scale
            dof_pos = 0.01
            dof_vel = 1.5
            lin_vel = 0.1
            ang_vel = 0.2
            gravity = 0.05

    class observations:
        """Each list is an observation group of named terms (see envs/observations.py)."""

        policy = ["base_ang_vel", "projected_gravity", "commands", "dof_pos", "dof_vel", "actions"]
        privileged = ["friction", "added_mass", "com_displacement", "motor_strength"]
        base_velocity = ["base_lin_vel"]  # true base velocity: a label group, no actor reads it
        noisy_groups = ["policy"]  # groups that get sensor noise
        history_length = 0  # > 0: a "history" group of the last K policy observations, oldest first, flattened

        class params:
            """Each observation term's keyword parameters, by term name, for the terms that take any."""

    class sim:
        dt = 0.005
        solver_iterations = 4
        ls_iterations = 8
        nconmax = 48  # contacts per world (pooled over worlds)
        njmax = 256  # constraint rows per world
        use_cuda_graph = True  # on CUDA devices
        # Also replay the torch part of a step after the physics as a CUDA graph (legged_traverse/envs/step_graph.py),
        # on CUDA devices. Off until tests/test_step_graph.py's GPU comparison with the eager step has run on a card.
        cuda_graph_step = False
        overflow_check_interval = 24  # env steps between reads of the overflow flags (a host sync)


# Reward parameters that were settings of the rewards group before they became the terms' own (rewards.params).
moved_key("rewards.tracking_sigma", "rewards.params.tracking_lin_vel.sigma", "rewards.params.tracking_ang_vel.sigma")
moved_key("rewards.feet_air_time_target", "rewards.params.feet_air_time.target")
moved_key("rewards.feet_clearance_target", "rewards.params.feet_clearance.target")
moved_key("rewards.base_height_target", "rewards.params.base_height.target")
moved_key("rewards.collision_force_saturation", "rewards.params.collision_force.saturation")

# Domain randomisation and pushes were the legged_gym ``domain_rand`` group before they became event terms (events).
for _name in ("friction", "added_mass", "com_displacement", "motor_strength"):
    moved_key(f"domain_rand.{_name}_range", f"events.{_name}.range")
moved_key("domain_rand.push_interval_s", "events.push.interval_s")
moved_key("domain_rand.max_push_vel_xy", "events.push.max_vel_xy")
switched_key("domain_rand.randomize_friction", "events.friction")
switched_key("domain_rand.randomize_base_mass", "events.added_mass")
switched_key("domain_rand.randomize_com", "events.com_displacement")
switched_key("domain_rand.randomize_motor_strength", "events.motor_strength")
switched_key("domain_rand.push_robots", "events.push")


class LeggedRobotCfgPPO:
    """Train config (runner, algorithm, models) of the base env; tasks subclass its groups."""

    seed = 1

    class runner:
        class_name = "rsl_ext.runners.on_policy_runner:LeggedOnPolicyRunner"
        num_steps_per_env = 24
        max_iterations = 1500
        time_limit_s = None  # wall-clock seconds; the run then saves and stops (CLI: --time_limit)
        save_interval = 50
        experiment_name = "legged"
        run_name = ""
        logger = "tensorboard"
        check_for_nan = True
        tf32 = True  # on CUDA: TF32 matmuls in the learning loop (rsl-rl: torch's default, off); an A/B is owed
        obs_groups = {"actor": ["policy"], "critic": ["policy", "privileged", "base_velocity"]}
        # resume
        resume = False
        load_run = -1  # -1: the latest run
        checkpoint = -1  # -1: the latest checkpoint

    class algorithm:
        class_name = "PPO"
        value_loss_coef = 1.0
        use_clipped_value_loss = True
        clip_param = 0.2
        entropy_coef = 0.01
        num_learning_epochs = 5
        num_mini_batches = 4
        learning_rate = 1.0e-3
        schedule = "adaptive"
        gamma = 0.99
        lam = 0.95
        desired_kl = 0.01
        max_grad_norm = 1.0

    class actor:
        class_name = "MLPModel"
        hidden_dims = [512, 256, 128]
        activation = "elu"
        obs_normalization = True

        class distribution_cfg:
            class_name = "GaussianDistribution"
            init_std = 1.0
            std_type = "scalar"

    class critic:
        class_name = "MLPModel"
        hidden_dims = [512, 256, 128]
        activation = "elu"
        obs_normalization = True
