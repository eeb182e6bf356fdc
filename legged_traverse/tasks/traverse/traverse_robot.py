"""A legged robot walking into obstacles it cannot see: per-env obstacles, collision labels, collision domain."""

from __future__ import annotations

import warnings

import torch

from legged_traverse.envs.legged_robot import LeggedRobot
from legged_traverse.sim.scene import Scene, build_scene
from legged_traverse.sim.warp_sim import body_ids
from legged_traverse.tasks.traverse import collision
from legged_traverse.tasks.traverse.rewards import heading_speed
from legged_traverse.terrain.course import ObstacleCourse, make_obstacles
from legged_traverse.terrain.penetrable_walls import PenetrableWalls, penetrable_settings
from legged_traverse.utils.host_syncs import env_mask, put_rows
from legged_traverse.utils.math import quat_from_angle_axis
from legged_traverse.utils.views import vector_rows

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
        lane, stall = getattr(self.cfg.terminations, "lane", None), self._stall_rule()
        if lane is not None and not float(lane.half_width) > 0.0:
            raise ValueError(f"terminations.lane.half_width must be positive, got {lane.half_width}")
        if stall is not None and (float(stall.timeout_s) < 0.0 or not float(stall.progress) > 0.0):
            raise ValueError(
                f"terminations.stall.timeout_s must be >= 0 (0 = off) and terminations.stall.progress positive; got "
                f"{stall.timeout_s} and {stall.progress}"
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
        for line in collision.thin_obstacle_lines(self.course, float(cd.resolution)):
            warnings.warn(line, collision.ThinObstacleWarning, stacklevel=2)  # Python shows each line once
        self.is_foot = torch.zeros(len(self.link_names), dtype=torch.bool, device=dev)
        self.is_foot[self.feet_idx] = True
        self.slot_geoms = torch.tensor(self.scene.slot_geoms, device=dev, dtype=torch.long)
        self.start_pos = torch.zeros(self.num_envs, 3, device=dev)
        self.goal_crossed = torch.zeros(self.num_envs, dtype=torch.bool, device=dev)  # first crossed this step
        self.stall_anchor_x = torch.zeros(self.num_envs, device=dev)  # where the base last made progress
        self._fell = torch.zeros(self.num_envs, device=dev)  # 1 where the episode ending now ended early (float)
        self._travelled = torch.zeros(self.num_envs, device=dev)  # [m] along x, of the episode ending now
        self.collision_domain = torch.zeros(self.num_envs, self.domain_offsets.shape[0], dtype=torch.bool, device=dev)

    def _buffers_zeroed_at_reset(self) -> dict[str, tuple[int, torch.dtype]]:
        """The base env's, the commanded distance [m], the stall clock [s] and ``passed_goal``.

        The stall clock ``stall_time`` is the time commanded to walk since the base last made progress.
        """
        clocks = {"commanded_distance": (0, torch.float), "stall_time": (0, torch.float)}
        return super()._buffers_zeroed_at_reset() | clocks | {"passed_goal": (0, torch.bool)}

    # ------------------------------------------------------------------ state
    def _read_sensors(self) -> None:
        super()._read_sensors()
        force = vector_rows(self.sim.sensordata, self.scene.obstacle_contacts.adr, 1, 3)  # (n, links, 3), world
        self.link_obstacle_force = torch.norm(force, dim=-1)
        # the penalised links' contact force against anything, floor and obstacles (legged_gym's contact forces)
        floor = vector_rows(self.sim.sensordata, self.scene.floor_contacts.adr, 1, 3)
        self.penalized_contact_force = torch.norm(floor[:, self._penalized] + force[:, self._penalized], dim=-1)
        self.feet_force = self.feet_force + force[:, self._feet]  # ground + obstacle support/stumble forces
        self.collision_labels = collision.link_collisions(
            force,
            float(self.cfg.asset.collision_force_threshold),
            self.is_foot,
            bool(self.cfg.asset.feet_support_is_ground),
            magnitude=self.link_obstacle_force,
        )
        body_pos, course = self.sim.data_view("xpos"), self.course  # link spheres in penetrable walls (0 if solid)
        self.wall_penetration_depth = self.penetrable_walls.depth(body_pos, course.centers, course.halves)

    def _clear_sensors(self, mask: torch.Tensor) -> None:
        super()._clear_sensors(mask)
        for derived in (self.link_obstacle_force, self.collision_labels):
            derived.masked_fill_(mask.unsqueeze(1), 0)

    def _write_host_settings(self) -> None:
        super()._write_host_settings()
        self.penetrable_walls.set_step(self.common_step_counter)  # the solid-wall ramp's probability now

    def _update_collision_domain(self) -> None:
        """h_t of every env from its base pose and its obstacle's boxes."""
        self.collision_domain = collision.occupancy(
            self.base_pos, self.base_yaw, self.domain_offsets, self.course.centers, self.course.halves
        )

    def _compute_observations(self):
        # h_t only feeds observations: computed once per step, after resets, not on every state read
        self._update_collision_domain()
        return super()._compute_observations()

    def _update_state(self) -> None:
        super()._update_state()
        speed = torch.norm(self.commands[:, :2], dim=1)
        self.commanded_distance.add_(speed, alpha=self.policy_dt)
        stall = self._stall_rule()
        if stall is not None:  # the stall clock, which only the stall rule reads
            progressed = self.base_pos[:, 0] > self.stall_anchor_x + float(stall.progress)
            put_rows(progressed, self.base_pos[:, 0], self.stall_anchor_x)
            walking = speed > self.cfg.commands.small_command_threshold
            # the clock runs while commanded to walk, from 0 again where the base progressed; a stand command stops it
            self.stall_time.masked_fill_(progressed, 0.0)
            torch.mul(self.stall_time + self.policy_dt, walking, out=self.stall_time)
        past = self.base_pos[:, 0] >= self.course.goal_x
        self.goal_crossed = past & ~self.passed_goal
        self.passed_goal |= past

    def _compute_reward(self) -> None:
        self.heading_speed = heading_speed(self)  # read by goal_velocity and overspeed: computed once per step
        super()._compute_reward()

    def _stall_rule(self):
        """The stall rule's config group (``terminations.stall``), or ``None`` where it is off."""
        return getattr(self.cfg.terminations, "stall", None)

    def _step_metrics(self) -> dict[str, torch.Tensor]:
        metrics = super()._step_metrics()
        metrics["/collision/links_in_collision"] = self.collision_labels.sum(dtype=torch.float) / self.num_envs
        return metrics

    def _book_log(self) -> dict[str, torch.Tensor]:
        """The base env's statistics, the travel ratio, and each type's fall rate, level and solid-wall share."""
        log = super()._book_log()
        travelled, commanded = log.pop("_travelled"), log.pop("_commanded")
        log["travel_ratio"] = travelled / commanded.clamp(min=1e-9)
        for name, level in self.course.mean_level_per_type().items():
            log[f"/curriculum/level_{name}"] = level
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
    def _reset(self, envs: torch.Tensor) -> None:
        """The base env's reset plus a new obstacle for ``envs`` (mask or ids); the curriculum: ``_end_episodes``."""
        if envs.dtype != torch.bool and len(envs) == 0:
            return
        mask = env_mask(envs, self.num_envs)
        super()._reset(mask)
        self.course.rebuild(mask)
        self.penetrable_walls.redraw(mask)
        self._write_slot_geometry(mask)
        put_rows(mask, self.sim.qpos[:, 0:3], self.start_pos)
        put_rows(mask, self.start_pos[:, 0], self.stall_anchor_x)

    def _judged_distance(self, fell: torch.Tensor) -> torch.Tensor:
        """The commanded distance a finished episode is judged against by the curriculum, for every env (n,).

        A fall ends an episode early (``fell``: (n,), 1 for an episode that ended before its time-out), so it is judged
        against what the whole episode would have asked for (the rest at the last command): walking a metre and falling
        never counts as a pass.
        """
        left = (self.max_episode_length - self.episode_length_buf).clamp(min=0) * self.policy_dt
        return torch.addcmul(self.commanded_distance, torch.norm(self.commands[:, :2], dim=1) * left, fell)

    def _write_slot_geometry(self, envs: torch.Tensor) -> None:
        """Copy the course boxes of ``envs`` (a boolean mask over all envs, or env ids) into their worlds' slot geoms.

        Bounding data is included; the boxes of penetrable walls are parked instead. No host sync: every world's slots
        are rewritten, the others with what they held.
        """
        mask = env_mask(envs, self.num_envs)
        centers, halves = self.penetrable_walls.physical_boxes(self.course.centers, self.course.halves)
        pos, size, rbound, aabb_half = self._slot_views()
        put_rows(mask, centers, pos)
        put_rows(mask, halves, size)
        put_rows(mask, halves, aabb_half)
        put_rows(mask, torch.norm(halves, dim=-1), rbound)

    def _slot_views(self) -> tuple[torch.Tensor, ...]:
        """Views of the slot geoms' ``geom_pos``, ``geom_size``, ``geom_rbound`` and AABB half sizes, (n, slots, ...).

        The slots are consecutive geoms of one body, so these are slices of the model fields (writes go straight in).
        The AABB centres of the boxes are 0 (a box is centred on its frame); they are set once here.
        """
        if "_slots" not in self.__dict__:
            ids = self.scene.slot_geoms
            if ids != list(range(ids[0], ids[0] + len(ids))):
                raise RuntimeError(f"the obstacle slot geoms are not consecutive: {ids}")
            cols = slice(ids[0], ids[0] + len(ids))
            aabb = self.sim.model_view("geom_aabb")  # (n, ngeom, 2, 3): local-frame centre and half size
            aabb[:, cols, 0] = 0.0
            self._slots = tuple(self.sim.model_view(f)[:, cols] for f in ("geom_pos", "geom_size", "geom_rbound"))
            self._slots += (aabb[:, cols, 1],)
        return self._slots

    def _end_episodes(self, finished: torch.Tensor) -> None:
        """The curriculum judges the finished episodes (then the base env logs them)."""
        self._travelled = self.sim.qpos[:, 0] - self.start_pos[:, 0]  # along x since the start (may be < 0)
        torch.logical_not(self.time_out_buf, out=self._fell)  # 1 where it ended before the time-out: a fall, the lane
        self.course.update_levels(finished, self._travelled.clamp(min=0.0), self._judged_distance(self._fell))
        super()._end_episodes(finished)

    def _episode_log_blocks(self, finished: torch.Tensor) -> list:
        """The base env's blocks, each type's fall rate and the travel ratio (from ``_end_episodes``' figures).

        The fall rate of a type is the share of its finished episodes that ended before the time-out (a fall, or leaving
        the lane). The travel ratio is the distance made good over the distance commanded, among episodes that were
        commanded to go somewhere (a standing command has no ratio).
        """
        moving = finished * (self.commanded_distance > MIN_COMMANDED_DISTANCE)
        travel = torch.stack([self._travelled, self.commanded_distance], dim=1)
        fall_names = [[f"/curriculum/fall_rate_{name}"] for name in self.course.names]
        return super()._episode_log_blocks(finished) + [
            (fall_names, self.course.type_onehot * finished, self._fell.unsqueeze(1)),
            ([["_travelled", "_commanded"]], moving.unsqueeze(0), travel),
        ]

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
