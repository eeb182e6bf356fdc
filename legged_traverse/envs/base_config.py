"""legged_gym-style nested configuration classes for every legged task.

Subclass a config and override only what differs::

    class MyCfg(Go2Cfg):
        class rewards(Go2Cfg.rewards):
            class collision(Go2Cfg.rewards.collision):
                weight = -10.0

Every term (reward, observation, termination, event) is one group of its own that holds all its settings
(``envs/terms.py``); ``None`` turns it off. A robot's facts (model, bodies, pose, gains) are its module's
(``legged_traverse/robots/``), not a task's. A fresh instance is built per env (see
``legged_traverse.utils.config.instantiate``), so edits never leak.
"""

from __future__ import annotations

import math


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
        stiffness: dict[str, float] = {}  # joint name -> PD kp [N m/rad], every actuated joint (the robot's)
        damping: dict[str, float] = {}  # joint name -> PD kd [N m s/rad]
        action_scale = 0.25  # target = default + scale * action
        clip_actions = 100.0  # actions are clipped to +-this before the scale
        decimation = 4  # physics steps per policy step
        # legged_gym's law, tau = clip(kp (q* - q) - kd qd, +-tau_max), from an unclamped q* (sim/actuators.py). True
        # clamps q* to the joint range first: the law of the policies trained before 2026-12-16 (their env_cfg.json).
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
        """Reward terms (``envs/rewards.py`` and the task's), one group each: its ``weight`` and its parameters.

        The env adds ``weight * dt * term`` every step; a weight of 0, or ``None`` for the group, turns a term off
        (CLI: ``--set env.rewards.feet_clearance.weight=-1.0``, ``--set env.rewards.collision=None``).
        """

        only_positive_rewards = True  # clip the summed reward at zero (helps early training)
        soft_dof_pos_limit = 0.9  # fraction of the joint range before dof_pos_limits penalises (the env's soft limits)

        class termination:
            weight = -0.0

        class tracking_lin_vel:
            weight = 1.0
            sigma = 0.25

        class tracking_ang_vel:
            weight = 0.5
            sigma = 0.25

        class lin_vel_z:
            weight = -2.0

        class ang_vel_xy:
            weight = -0.05

        class orientation:
            weight = -0.0

        class torques:
            weight = -0.0002

        class dof_vel:
            weight = -0.0

        class dof_acc:
            weight = -2.5e-7

        class base_height:
            weight = -0.0
            target = 0.3  # [m]

        class feet_air_time:
            weight = 1.0
            target = 0.5  # [s]

        class collision:
            weight = -1.0

        class action_rate:
            weight = -0.01

        class stand_still:
            weight = -0.0

        class dof_pos_limits:
            weight = -0.0

        class feet_clearance:
            weight = 0.0  # not in legged_gym's defaults
            target = 0.08  # [m] height of a swinging foot's centre

        class collision_force:
            weight = 0.0  # not in legged_gym's defaults
            saturation = 20.0  # [N] a penalised link's contact force at which the term counts 1

    class terminations:
        """Terms that end an episode (``envs/terminations.py`` and the task's), each a group of its parameters.

        ``None`` turns an inherited term off. Each logs the share of finished episodes it ended under ``Episode/``.
        """

        class time_out:
            """``env.episode_length_s`` reached: a time-out, bootstrapped by PPO."""

        class base_contact:
            """A link of ``asset.terminate_after_contacts_on`` on the floor."""

        class tilt:
            max_gravity_z = -0.5  # gravity's z in the base frame above this: tilted past 60°

    class observations:
        """Observation terms (``envs/observations.py`` and the task's) and the groups that list them."""

        noisy_groups = ["policy"]  # groups that get sensor noise
        add_noise = True
        noise_level = 1.0  # x every term's noise
        clip = 100.0  # every term is clipped to +-this after its scale (or to its own: observations.terms.<name>.clip)
        history_length = 0  # > 0: a "history" group of the last K policy observations, oldest first, flattened

        class groups:
            """Each list is an observation group: its terms' names, in order (the policy's input layout)."""

            policy = ["base_ang_vel", "projected_gravity", "commands", "dof_pos", "dof_vel", "actions"]
            privileged = ["friction", "added_mass", "com_displacement", "motor_strength"]
            base_velocity = ["base_lin_vel"]  # true base velocity: a label group, no actor reads it

        class terms:
            """One group per term: its ``scale``, ``noise``, ``clip`` and parameters (``None``: out of every group).

            ``scale`` defaults to 1 (one per column allowed); ``noise`` is a uniform half-width before the scale, in
            noisy groups only (default 0); ``clip`` defaults to ``observations.clip``.
            """

            class base_ang_vel:
                scale = 0.25
                noise = 0.2  # [rad/s]

            class projected_gravity:
                noise = 0.05

            class commands:
                scale = [2.0, 2.0, 0.25]  # v_x, v_y, yaw rate: legged_gym's lin_vel and ang_vel scales

            class dof_pos:
                scale = 1.0
                noise = 0.01  # [rad]

            class dof_vel:
                scale = 0.05
                noise = 1.5  # [rad/s]

            class actions:
                """The last clipped actions."""

            class friction:
                """The friction draw (events.friction): privileged."""

            class added_mass:
                """The base-mass draw (events.added_mass): privileged."""

            class com_displacement:
                """The centre-of-mass draw (events.com_displacement): privileged."""

            class motor_strength:
                """The motor-strength draw (events.motor_strength): privileged."""

            class base_lin_vel:
                """The true base velocity [m/s]: the velocity estimator's label."""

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
