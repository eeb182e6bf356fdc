"""Unitree Go2 walking into obstacles it cannot see: the ``go2_traverse`` task (paper §II, Table I)."""

from __future__ import annotations


from legged_traverse.envs.go2.go2_flat_config import Go2FlatCfg, Go2FlatCfgPPO


class Go2TraverseCfg(Go2FlatCfg):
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

    class collision_domain:
        size = [0.90, 0.40, 0.50]  # [m] length x width x height, centred on the base in its yaw frame
        resolution = 0.05  # [m]; must divide every extent

    class asset(Go2FlatCfg.asset):
        collision_force_threshold = 1.0  # [N] link-obstacle force above which c_t = 1
        feet_support_is_ground = True  # a foot standing on an obstacle's top is support, not a collision

    class observations(Go2FlatCfg.observations):
        collision_domain = ["collision_domain"]  # h_t (privileged)
        collision_labels = ["collision_labels"]  # c_t (label)
        collision_forces = ["collision_forces"]  # per-link |F| against obstacles (label, collision penalty)
        history_length = 10

    class sim(Go2FlatCfg.sim):
        nconmax = 64
        njmax = 320


class Go2TraverseCfgPPO(Go2FlatCfgPPO):
    class runner(Go2FlatCfgPPO.runner):
        experiment_name = "go2_traverse"
        obs_groups = {"actor": ["policy"], "critic": ["policy", "privileged", "base_velocity", "collision_domain"]}


