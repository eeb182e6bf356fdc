"""A legged robot walking into obstacles it cannot see: per-env obstacles, collision labels, collision domain."""

from __future__ import annotations

import torch

from legged_traverse.envs.legged_robot import LeggedRobot
from legged_traverse.sim.scene import Scene, build_scene
from legged_traverse.sim.warp_sim import body_ids
from legged_traverse.tasks.traverse import collision
from legged_traverse.terrain.course import ObstacleCourse, make_obstacles
from legged_traverse.terrain.penetrable_walls import PenetrableWalls, penetrable_settings
from legged_traverse.utils.host_syncs import env_mask
from legged_traverse.utils.math import quat_from_angle_axis, yaw_from_quat

# Slot geometry per world: position and size, and the bounding data the broadphase reads.
SLOT_FIELDS = ("geom_pos", "geom_size", "geom_rbound", "geom_aabb")
MIN_COMMANDED_DISTANCE = 0.2  # [m] episodes commanded less than this are left out of the logged travel ratio


class LeggedTraverse(LeggedRobot):
    """:class:`LeggedRobot` plus an obstacle course (``cfg.obstacles``) and the collision observations.

    Its own terms (rewards, observations, the lane and stall terminations) are in this package's modules.

    Extra state: ``course`` (types, levels, boxes), ``link_obstacle_force`` (n, links) [N],
    ``collision_labels`` c_t (n, links) bool, ``collision_domain`` h_t (n, points) bool,
    ``commanded_distance`` and ``start_pos`` for the curriculum, ``passed_goal`` (the base got past the obstacle's goal
    line this episode) and ``goal_crossed`` (it first did on this step); ``penetrable_walls`` and
    ``wall_penetration_depth`` (n,) [m] for the penetrable-wall stage (``cfg.obstacles.penetrable``).
    """

    env_state_parts = ("course", "penetrable_walls")  # their levels, sides, boxes and draws go into checkpoints

    def batched_fields(self) -> tuple[str, ...]:
        """The base env's per-world fields plus the obstacle slot geoms' fields."""
        return super().batched_fields() + SLOT_FIELDS

    def _validate_cfg(self) -> None:
        super()._validate_cfg()
        o = self.cfg.obstacles
        make_obstacles(o)  # unknown names / bad proportions / reversed ranges fail at start-up
        penetrable_settings(o)  # the penetrable-wall stage's types, ramp and radius
        lane, stall = getattr(self.cfg.terminations, "lane", None), getattr(self.cfg.terminations, "stall", None)
        if lane is not None and not float(lane.half_width) > 0.0:
            raise ValueError(f"terminations.lane.half_width must be positive, got {lane.half_width}")
        timeout = 0.0 if stall is None else float(stall.timeout_s)
        if timeout < 0.0 or (timeout > 0.0 and not float(o.stall_progress) > 0.0):
            raise ValueError(
                f"terminations.stall.timeout_s must be >= 0 (0 = off) and, when on, obstacles.stall_progress "
                f"positive; got {timeout} and {o.stall_progress}"
            )
        if not float(self.cfg.asset.collision_force_threshold) >= 0.0:
            raise ValueError(
                f"asset.collision_force_threshold must be >= 0 N, got {self.cfg.asset.collision_force_threshold} "
                "(below 0 links in free space read as colliding)"
            )
        cd = self.cfg.collision_domain
        collision.grid_offsets(tuple(cd.size), float(cd.resolution))

    def _build_scene(self) -> Scene:
        obstacles, _ = make_obstacles(self.cfg.obstacles)
        self._num_slots = max(o.num_boxes for o in obstacles)
        c = self.cfg
        scene = build_scene(
            c.asset.file,
            list(c.asset.link_bodies),
            c.sim.dt,
            int(c.sim.solver_iterations),
            int(c.sim.ls_iterations),
            obstacle_slots=self._num_slots,
        )
        self._configure_model(scene.model)
        return scene

    def _init_buffers(self) -> None:
        super()._init_buffers()
        dev = self.device
        self.course = ObstacleCourse(self.cfg.obstacles, self.num_envs, dev)
        links = torch.tensor(body_ids(self.scene.model, self.link_names), device=dev, dtype=torch.long)
        self.penetrable_walls = PenetrableWalls(self.cfg.obstacles, self.course.type_idx, self.course.names, links)
        cd = self.cfg.collision_domain
        self.domain_offsets = collision.grid_offsets(tuple(cd.size), float(cd.resolution), dev)
        adr = torch.tensor(self.scene.obstacle_contacts.adr, device=dev, dtype=torch.long)
        self.obstacle_force_idx = adr.unsqueeze(1) + 1 + torch.arange(3, device=dev)
        self.is_foot = torch.zeros(len(self.link_names), dtype=torch.bool, device=dev)
        self.is_foot[self.feet_idx] = True
        self.slot_geoms = torch.tensor(self.scene.slot_geoms, device=dev, dtype=torch.long)
        self.commanded_distance = torch.zeros(self.num_envs, device=dev)
        self.start_pos = torch.zeros(self.num_envs, 3, device=dev)
        self.passed_goal = torch.zeros(self.num_envs, dtype=torch.bool, device=dev)  # this episode, so far
        self.goal_crossed = torch.zeros(self.num_envs, dtype=torch.bool, device=dev)  # first crossed this step
        self.stall_anchor_x = torch.zeros(self.num_envs, device=dev)  # where the base last made progress
        self.stall_time = torch.zeros(self.num_envs, device=dev)  # [s] commanded to walk since then
        self.collision_domain = torch.zeros(self.num_envs, self.domain_offsets.shape[0], dtype=torch.bool, device=dev)

    # ------------------------------------------------------------------ state
    def _read_physics_state(self) -> None:
        super()._read_physics_state()
        force = self.sim.sensordata[:, self.obstacle_force_idx]  # (n, links, 3), world frame
        self.link_obstacle_force = torch.norm(force, dim=-1)
        # the penalised links' contact force against anything, floor and obstacles (legged_gym's contact forces)
        floor = self.sim.sensordata[:, self.floor_force_idx]
        self.penalized_contact_force = torch.norm(floor + force, dim=-1)[:, self.penalized_idx]
        self.feet_force = self.feet_force + force[:, self.feet_idx]  # ground + obstacle support/stumble forces
        self.collision_labels = collision.link_collisions(
            force,
            float(self.cfg.asset.collision_force_threshold),
            self.is_foot,
            bool(self.cfg.asset.feet_support_is_ground),
        )
        body_pos, course = self.sim.data_view("xpos"), self.course  # link spheres in penetrable walls (0 if solid)
        self.wall_penetration_depth = self.penetrable_walls.depth(body_pos, course.centers, course.halves)

    def _update_collision_domain(self) -> None:
        """h_t of every env from its base pose and its obstacle's boxes."""
        self.collision_domain = collision.occupancy(
            self.base_pos, yaw_from_quat(self.base_quat), self.domain_offsets, self.course.centers, self.course.halves
        )

    def _compute_observations(self):
        # h_t only feeds observations: computed once per step, after resets, not on every state read
        self._update_collision_domain()
        return super()._compute_observations()

    def _update_state(self) -> None:
        super()._update_state()
        speed = torch.norm(self.commands[:, :2], dim=1)
        self.commanded_distance += speed * self.policy_dt
        o = self.cfg.obstacles
        progressed = self.base_pos[:, 0] > self.stall_anchor_x + float(o.stall_progress)
        self.stall_anchor_x = torch.where(progressed, self.base_pos[:, 0], self.stall_anchor_x)
        walking = speed > self.cfg.commands.small_command_threshold
        self.stall_time = torch.where(progressed | ~walking, torch.zeros_like(self.stall_time), self.stall_time)
        self.stall_time += self.policy_dt * walking
        past = self.base_pos[:, 0] >= self.course.goal_x
        self.goal_crossed = past & ~self.passed_goal
        self.passed_goal |= past

    def _step_log(self) -> dict[str, torch.Tensor]:
        log = super()._step_log()
        log["/collision/links_in_collision"] = self.collision_labels.float().sum(dim=1).mean()
        for name, level in self.course.mean_level_per_type().items():
            log[f"/curriculum/level_{name}"] = level
        for name, rate in self.course.fall_rate_per_type().items():
            log[f"/curriculum/fall_rate_{name}"] = rate
        for name, fraction in self.penetrable_walls.solid_fraction_per_type().items():
            log[f"/curriculum/solid_fraction_{name}"] = fraction
        return log

    # ------------------------------------------------------------------ curriculum in checkpoints
    def curriculum_state(self) -> dict:
        """The obstacle course's levels and the policy-step counter, for a checkpoint."""
        # the policy-step counter is the clock of the penetrable-wall stage: a resume carries the stage on exactly
        return {"obstacle_course": self.course.state_dict(), "common_step_counter": self.common_step_counter}

    def load_curriculum_state(self, state: dict) -> None:
        """Resume the policy-step counter and the obstacle levels of a checkpoint.

        Every env's obstacle (and its solid/penetrable draw) is rebuilt to match.
        """
        self.common_step_counter = int(state.get("common_step_counter", self.common_step_counter))
        if "obstacle_course" not in state:
            return
        self.course.load_state_dict(state["obstacle_course"])
        every = torch.arange(self.num_envs, device=self.device)
        self.course.rebuild(every)
        self.penetrable_walls.redraw(every, self.common_step_counter)
        self._write_slot_geometry(every)

    # ------------------------------------------------------------------ resets
    def reset_idx(self, envs: torch.Tensor) -> None:
        """:meth:`LeggedRobot.reset_idx` plus the curriculum and a new obstacle for ``envs`` (mask or ids)."""
        if envs.dtype != torch.bool and len(envs) == 0:
            return
        mask = env_mask(envs, self.num_envs)
        travelled = (self.sim.qpos[:, 0] - self.start_pos[:, 0]).clamp(min=0.0)
        self.course.update_levels(mask, travelled, self._judged_distance())
        stepped = self.episode_length_buf > 0  # not the start-up reset
        self.course.record_episodes(mask, stepped, ~self.time_out_buf)
        super().reset_idx(mask)
        self.course.rebuild(mask)
        self.penetrable_walls.redraw(mask, self.common_step_counter)
        self._write_slot_geometry(mask)
        self.commanded_distance.masked_fill_(mask, 0.0)
        self.start_pos.copy_(torch.where(mask.unsqueeze(1), self.sim.qpos[:, 0:3], self.start_pos))
        self.stall_anchor_x.copy_(torch.where(mask, self.start_pos[:, 0], self.stall_anchor_x))
        self.stall_time.masked_fill_(mask, 0.0)
        self.passed_goal.masked_fill_(mask, False)

    def _judged_distance(self) -> torch.Tensor:
        """The commanded distance a finished episode is judged against by the curriculum, for every env (n,).

        A fall ends an episode early, so it is judged against what the whole episode would have asked for (the rest
        at the last command): walking a metre and falling never counts as a pass. Envs that have not taken a step
        (the reset at start-up) get 0, which leaves their level alone.
        """
        left = (self.max_episode_length - self.episode_length_buf).clamp(min=0) * self.policy_dt
        fell = ~self.time_out_buf
        rest = torch.norm(self.commands[:, :2], dim=1) * left * fell
        return (self.commanded_distance + rest) * (self.episode_length_buf > 0)

    def _write_slot_geometry(self, envs: torch.Tensor) -> None:
        """Copy the course boxes of ``envs`` (a boolean mask over all envs, or env ids) into their worlds' slot geoms.

        Bounding data is included; the boxes of penetrable walls are parked instead. No host sync: every world's slots
        are rewritten, the others with what they held.
        """
        mask, cols = env_mask(envs, self.num_envs), self.slot_geoms
        keep = mask.view(-1, 1, 1)
        centers, halves = self.penetrable_walls.physical_boxes(self.course.centers, self.course.halves)
        aabb = self.sim.model_view("geom_aabb")  # (n, ngeom, 2, 3): local-frame centre and half size
        for view, value in (
            (self.sim.model_view("geom_pos"), centers),
            (self.sim.model_view("geom_size"), halves),
            (self.sim.model_view("geom_rbound"), torch.norm(halves, dim=-1)),
            (aabb[:, :, 0], torch.zeros_like(halves)),
            (aabb[:, :, 1], halves),
        ):
            old = view[:, cols]
            view[:, cols] = torch.where(keep if old.dim() == 3 else mask.view(-1, 1), value, old)

    def _log_episodes(self, envs: torch.Tensor) -> None:
        super()._log_episodes(envs)
        mask = env_mask(envs, self.num_envs)
        # Distance made good over distance commanded, among episodes that were commanded to go somewhere (a
        # standing command has no ratio; without the mask one such reset logged a drift of cm over ~0 m): with no
        # such episode finished, the last ratio is kept.
        moving = (mask & (self.commanded_distance > MIN_COMMANDED_DISTANCE)).float()
        travelled = self.sim.qpos[:, 0] - self.start_pos[:, 0]
        ratio = (travelled * moving).sum() / (self.commanded_distance * moving).sum().clamp(min=1e-9)
        self._log_held({"travel_ratio": ratio}, moving.sum() > 0)

    # ------------------------------------------------------------------ inspection
    def place_robot(self, env_ids, pos, yaw=0.0, dof_pos=None) -> None:
        """Put the robots of ``env_ids`` at a pose, at rest, and recompute what they sense there.

        For checking an obstacle's collision domain h_t and collision labels c_t at a chosen pose. The base goes to
        ``pos`` (course frame: x along the obstacle, the robot spawns at x = 0), turned ``yaw`` about z; the joints
        go to ``dof_pos`` (default: the default pose); every velocity is zero. Contacts and sensors are then
        recomputed without advancing time, and with them ``base_pos``, ``link_obstacle_force``,
        ``collision_labels`` and ``collision_domain``. The episode's bookkeeping (``start_pos`` for the lane,
        commands, curriculum) is left alone, and the next :meth:`step` starts the history of these envs afresh.

        Args:
            env_ids: Envs to place. Shape: (k,) (a list or tensor of indices).
            pos: Base position [m]. Shape: (3,) or (k, 3).
            yaw: Heading [rad] about z, 0 facing +x. A float or shape (k,).
            dof_pos: Joint positions [rad] in ``dof_names`` order. Shape: (num_actions,) or (k, num_actions).

        Raises:
            ValueError: for a shape that does not fit, or an env index out of range.
        """
        ids = torch.as_tensor(env_ids, dtype=torch.long, device=self.device).flatten()
        k = len(ids)
        if k == 0 or int(ids.min()) < 0 or int(ids.max()) >= self.num_envs:
            raise ValueError(f"place_robot: env_ids must be indices in [0, {self.num_envs}), got {ids.tolist()}")

        def per_env(name, value, shape):  # one env's value broadcast to all k, or one per env
            t = torch.as_tensor(value, dtype=torch.float, device=self.device)
            try:
                return t.expand(shape).clone()
            except RuntimeError:
                raise ValueError(
                    f"place_robot: {name} must have shape {shape[1:]} or {shape}, got {tuple(t.shape)}"
                ) from None

        pos = per_env("pos", pos, (k, 3))
        yaw = per_env("yaw", yaw, (k,))
        joints = per_env("dof_pos", self.default_dof_pos if dof_pos is None else dof_pos, (k, self.num_actions))
        up = torch.tensor([0.0, 0.0, 1.0], device=self.device).expand(k, 3)
        self.sim.qpos[ids, 0:3] = pos
        self.sim.qpos[ids, 3:7] = quat_from_angle_axis(yaw, up)
        self.sim.qpos[ids.unsqueeze(1), self.qpos_idx.unsqueeze(0)] = joints
        self.sim.qvel[ids] = 0.0
        self.sim.ctrl[ids] = joints
        self.sim.clear_warmstart(ids)
        self.sim.forward()
        self._read_physics_state()
        self._update_collision_domain()
        self.feet_pos_fresh[ids] = True
        self.history_fresh[ids] = True
