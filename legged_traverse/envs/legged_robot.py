"""A legged robot task on MuJoCo-Warp, implementing rsl-rl-lib's ``VecEnv``.

``step`` reads like a table of contents: physics, health checks, state update, events, terminations, rewards,
resets, observations. Rewards, observation and termination terms, commands and events are pure functions in sibling
modules (a task adds its own terms to the same registries, and the base env names none of a task's attributes); all
mutable per-env state is updated in :meth:`_update_state` and reset in :meth:`reset_idx`, nowhere else.
"""

from __future__ import annotations

import math

import mujoco
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from legged_traverse.envs import commands as cmd_fns
from legged_traverse.envs import env_state, events
from legged_traverse.envs.observations import ObservationGroup
from legged_traverse.envs.rewards import format_reward_table, resolve_reward_terms
from legged_traverse.envs.terminations import resolve_termination_terms
from legged_traverse.sim.actuators import apply_pd_law
from legged_traverse.sim.scene import FLOOR_GEOM, Scene, build_scene
from legged_traverse.sim.warp_sim import SimOptions, WarpSim, body_ids
from legged_traverse.utils.config import class_to_dict
from legged_traverse.utils.declared_ranges import check_added_mass, check_env_cfg
from legged_traverse.utils.host_syncs import env_mask
from legged_traverse.utils.math import projected_gravity, quat_rotate_inverse, yaw_from_quat

# Model fields given one copy per world: friction, base mass and CoM, and motor strength (the PD gains).
DR_FIELDS = ("geom_friction", "body_mass", "body_ipos", "actuator_gainprm", "actuator_biasprm")


class LeggedRobot(VecEnv):
    """Batched legged locomotion task.

    Args:
        cfg: An *instance* of a :class:`~legged_traverse.envs.base_config.LeggedRobotCfg` subclass.
        device: ``"cpu"`` or ``"cuda[:i]"``.
        verbose: Print the resolved reward table.
    """

    def __init__(self, cfg, device: str = "cpu", verbose: bool = True) -> None:
        self.cfg = cfg
        self.device = torch.device(device)
        self.num_envs = int(cfg.env.num_envs)
        if self.num_envs < 1:
            raise ValueError(f"num_envs must be at least 1, got {self.num_envs}")
        self.num_actions = int(cfg.env.num_actions)
        self._validate_cfg()
        check_env_cfg(cfg)  # every numeric setting in its declared range, before anything is built
        self.scene = self._build_scene()
        self.sim = WarpSim(
            self.scene.model,
            SimOptions(
                num_worlds=self.num_envs,
                device=str(self.device),
                decimation=int(cfg.control.decimation),
                nconmax=int(cfg.sim.nconmax),
                njmax=int(cfg.sim.njmax),
                batched_fields=self.batched_fields(),
                use_cuda_graph=bool(cfg.sim.use_cuda_graph) if self.device.type == "cuda" else False,
            ),
        )
        self.policy_dt = cfg.sim.dt * cfg.control.decimation
        self.max_episode_length_s = float(cfg.env.episode_length_s)
        self.max_episode_length = int(math.ceil(self.max_episode_length_s / self.policy_dt))

        self._init_indices()
        check_added_mass(cfg, self.nominal_base_mass)  # the base keeps a positive mass
        self._init_buffers()
        self.reward_terms = resolve_reward_terms(
            class_to_dict(cfg.rewards.scales), self.policy_dt, class_to_dict(cfg.rewards.params)
        )
        if verbose:
            print(format_reward_table(self.reward_terms, self.policy_dt))
        self.obs_groups = self._make_observation_groups()

        self.reset_idx(torch.arange(self.num_envs, device=self.device))
        self._read_physics_state()
        self.obs = self._compute_observations()

    # ================================================================== set-up
    def _validate_cfg(self) -> None:
        cmd_fns.validate_ranges(self.cfg.commands.ranges)
        if not float(self.cfg.asset.contact_force_threshold) >= 0.0:
            raise ValueError(
                f"asset.contact_force_threshold must be >= 0 N, got {self.cfg.asset.contact_force_threshold} "
                "(below 0 every link reads as in contact and every episode ends after one step)"
            )
        if self.cfg.control.decimation < 1:
            raise ValueError(f"control.decimation must be at least 1, got {self.cfg.control.decimation}")
        if int(getattr(self.cfg.observations, "history_length", 0)) < 0:
            raise ValueError(
                f"observations.history_length must be non-negative, got {self.cfg.observations.history_length}"
            )

    def batched_fields(self) -> tuple[str, ...]:
        """Model fields that get one copy per world. Subclasses add theirs (e.g. obstacle geometry)."""
        return DR_FIELDS

    def _build_scene(self) -> Scene:
        c = self.cfg
        scene = build_scene(
            c.asset.file, list(c.asset.link_bodies), c.sim.dt, int(c.sim.solver_iterations), int(c.sim.ls_iterations)
        )
        self._configure_model(scene.model)
        return scene

    def _configure_model(self, m: mujoco.MjModel) -> None:
        """Task settings that live in the model: floor friction and the PD law of the actuators."""
        c = self.cfg
        m.geom_friction[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, FLOOR_GEOM), 0] = c.terrain.friction
        apply_pd_law(m, c.control.stiffness, c.control.damping, c.control.clamp_targets_to_joint_range)

    def _init_indices(self) -> None:
        m, c, dev = self.scene.model, self.cfg, self.device
        if m.nu != self.num_actions:
            raise ValueError(f"the model has {m.nu} actuators but env.num_actions = {self.num_actions}")
        act_joints = m.actuator_trnid[:, 0]
        self.joint_names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, int(j)) for j in act_joints]
        self.qpos_idx = torch.tensor(m.jnt_qposadr[act_joints], device=dev, dtype=torch.long)
        self.qvel_idx = torch.tensor(m.jnt_dofadr[act_joints], device=dev, dtype=torch.long)
        unknown = sorted(set(c.init_state.default_joint_angles) - set(self.joint_names))
        if unknown:
            raise KeyError(f"init_state.default_joint_angles names unknown joints {unknown}")
        self.default_dof_pos = torch.tensor(
            [c.init_state.default_joint_angles.get(n, 0.0) for n in self.joint_names], device=dev
        ).unsqueeze(0)
        rng = torch.tensor(m.jnt_range[act_joints], device=dev, dtype=torch.float)
        mid, half = rng.mean(dim=1), 0.5 * (rng[:, 1] - rng[:, 0]) * c.rewards.soft_dof_pos_limit
        self.dof_pos_soft_limits = torch.stack([mid - half, mid + half], dim=1)  # (num_actions, 2)

        links = list(c.asset.link_bodies)
        self.link_names = links

        def select(patterns: list[str]) -> torch.Tensor:
            return torch.tensor(
                [i for i, n in enumerate(links) if any(p in n for p in patterns)], device=dev, dtype=torch.long
            )

        self.feet_idx = torch.tensor([links.index(f) for f in c.asset.foot_bodies], device=dev, dtype=torch.long)
        self.feet_body_ids = torch.tensor(body_ids(m, list(c.asset.foot_bodies)), device=dev, dtype=torch.long)
        hips = list(getattr(c.asset, "hip_joints", []))
        unknown_hips = [h for h in hips if h not in self.joint_names]
        if unknown_hips:
            raise KeyError(f"asset.hip_joints names unknown joints {unknown_hips}")
        self.hip_dof_idx = torch.tensor([self.joint_names.index(h) for h in hips], device=dev, dtype=torch.long)
        self.penalized_idx = select(list(c.asset.penalize_contacts_on))
        self.termination_idx = select(list(c.asset.terminate_after_contacts_on))
        adr = torch.tensor(self.scene.floor_contacts.adr, device=dev, dtype=torch.long)
        self.floor_force_idx = adr.unsqueeze(1) + 1 + torch.arange(3, device=dev)  # (num_links, 3)
        self.base_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, links[0]) if links else 1
        self.nominal_base_mass = float(m.body_mass[self.base_body])
        self.nominal_base_ipos = torch.tensor(m.body_ipos[self.base_body], device=dev, dtype=torch.float)
        self.nominal_friction = torch.tensor(m.geom_friction[:, 0], device=dev, dtype=torch.float)

    def _init_buffers(self) -> None:
        n, a, dev = self.num_envs, self.num_actions, self.device
        z = lambda *shape, dtype=torch.float: torch.zeros(*shape, device=dev, dtype=dtype)  # noqa: E731
        self.actions, self.last_actions = z(n, a), z(n, a)
        self.last_dof_vel, self.last_torques = z(n, a), z(n, a)
        self.commands = z(n, 4)
        self.num_feet = len(self.cfg.asset.foot_bodies)
        self.feet_air_time, self.feet_air_time_at_touchdown = z(n, self.num_feet), z(n, self.num_feet)
        self.feet_first_contact = z(n, self.num_feet)
        self.last_feet_contact = z(n, self.num_feet, dtype=torch.bool)
        self.feet_pos, self.last_feet_pos = z(n, self.num_feet, 3), z(n, self.num_feet, 3)
        self.feet_vel = z(n, self.num_feet, 3)  # finite difference over one policy step; zero on an episode's first
        self.feet_pos_fresh = torch.ones(n, dtype=torch.bool, device=dev)
        self.episode_length_buf = z(n, dtype=torch.long)
        self.reset_buf, self.time_out_buf = z(n, dtype=torch.bool), z(n, dtype=torch.bool)
        self.nonfinite_buf = z(n, dtype=torch.bool)
        self.nonfinite_total = z((), dtype=torch.long)
        self.epa_dropped_total = z((), dtype=torch.long)  # worlds where EPA dropped a contact, summed over checks
        self.rew_buf = z(n)
        self.common_step_counter = 0
        self.episode_sums: dict[str, torch.Tensor] = {}
        self.extras: dict = {}
        for name, nominal in events.nominal_draws(n, a, dev).items():  # dr_friction, ...: the privileged group
            setattr(self, name, nominal)
        self.event_terms = events.resolve_event_terms(class_to_dict(self.cfg.events), self.policy_dt)
        self.reset_events = [e for e in self.event_terms if e.mode == "reset"]
        self.interval_events = [e for e in self.event_terms if e.mode == "interval"]
        self.event_countdown = {e.name: z(n, dtype=torch.long) for e in self.interval_events}  # drawn at reset
        # drawn at construction too, not only at the first reset, as the env always has: a seed gives the same worlds
        self._run_reset_events(torch.ones(n, dtype=torch.bool, device=dev))
        init = self.cfg.init_state
        self.init_qpos_root = torch.tensor(list(init.pos) + list(init.rot), device=dev, dtype=torch.float)
        self.safe_qpos = torch.zeros(1, self.scene.model.nq, device=dev)  # where a non-finite world is put back
        self.safe_qpos[:, :7] = self.init_qpos_root
        self.safe_qpos[:, self.qpos_idx] = self.default_dof_pos
        self.termination_terms = resolve_termination_terms(class_to_dict(self.cfg.terminations))
        for term, _ in self.termination_terms.values():  # each term's latest result, e.g. tilt_fall_buf
            setattr(self, term.buffer, z(n, dtype=torch.bool))
        self.resample_interval = max(1, int(round(self.cfg.commands.resampling_time / self.policy_dt)))

    def _make_observation_groups(self) -> dict[str, ObservationGroup]:
        spec = class_to_dict(self.cfg.observations)
        noisy = set(spec.pop("noisy_groups", []))
        self.history_length = int(spec.pop("history_length", 0))
        spec.pop("params", None)  # the terms' parameters, which each group binds
        unknown = sorted(noisy - set(spec))
        if unknown:
            raise KeyError(f"observations.noisy_groups names unknown groups {unknown}")
        if self.history_length and "policy" not in spec:
            raise KeyError("observations.history_length needs a 'policy' group to stack")
        self.history = None  # (num_envs, history_length, policy_dim), filled on first use
        self.history_fresh = torch.ones(self.num_envs, dtype=torch.bool, device=self.device)
        return {
            name: ObservationGroup(name, list(terms), self.cfg, noisy=name in noisy) for name, terms in spec.items()
        }

    # ================================================================== VecEnv
    def get_observations(self) -> TensorDict:
        """The observation groups of the current step (as :meth:`step` last returned them)."""
        return self.obs

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        """Apply clipped actions as joint targets, step the physics for one policy step and reset finished envs.

        Args:
            actions: Policy actions, scaled by ``control.action_scale`` around the default joint positions.
                Shape: (num_envs, num_actions).

        Returns:
            ``(observations, rewards, dones, extras)``: rsl-rl's VecEnv step tuple.
        """
        clip = self.cfg.normalization.clip_actions
        self.actions = torch.clip(actions.to(self.device), -clip, clip)
        self.sim.ctrl.copy_(self.default_dof_pos + self.cfg.control.action_scale * self.actions)
        self.sim.step()
        self._guard_physics()

        self.episode_length_buf += 1
        self.common_step_counter += 1
        self._read_physics_state()
        self._update_state()
        self._apply_events()
        self._check_termination()
        self._compute_reward()

        self.extras = {"time_outs": self.time_out_buf.clone(), "log": self._step_log()}
        self.reset_idx(self.reset_buf)  # a mask: no host sync, whether or not any env finished
        self._read_physics_state()
        self.last_actions.copy_(self.actions)
        self.last_dof_vel.copy_(self.dof_vel)
        self.last_torques.copy_(self.torques)
        self.obs = self._compute_observations()
        return self.obs, self.rew_buf, self.reset_buf, self.extras

    def check_health(self) -> None:
        """Read the physics health flags on the host.

        Raises :class:`~legged_traverse.sim.warp_sim.SimOverflowError` on a contact/constraint buffer overflow since
        the last check, and adds the worlds where EPA dropped a contact to ``epa_dropped_total``.

        This is a host sync: call it once per learning iteration (the runner's log step). Once it has been called
        from outside, :meth:`step` no longer checks by itself every ``sim.overflow_check_interval`` steps, so the
        steps stay free of host syncs.
        """
        self._health_checked_by_caller = True
        with torch.inference_mode():  # the counters are updated in the rollout, under rsl-rl's inference mode
            self._read_health()

    _health_checked_by_caller = False  # until a caller takes over, step checks every sim.overflow_check_interval

    def _read_health(self) -> None:
        self.epa_dropped_total += self.sim.check_overflow()

    # ================================================================== step parts
    def _guard_physics(self) -> None:
        """Put worlds whose state went non-finite back to a finite state at once, and count them.

        They are reset as terminated this step, so nothing non-finite reaches the learner. Buffer overflows stop the
        run: read in :meth:`check_health`, or here every ``sim.overflow_check_interval`` steps while no caller does.
        """
        bad = self.sim.nonfinite_worlds()
        self.nonfinite_buf = bad
        self.nonfinite_total += bad.sum()
        col = bad.unsqueeze(1)
        self.sim.qpos.copy_(torch.where(col, self.safe_qpos, self.sim.qpos))
        self.sim.qvel.masked_fill_(col, 0.0)
        for name in ("sensordata", "actuator_force", "qacc", "qacc_warmstart"):
            self.sim.data_view(name).masked_fill_(col, 0.0)
        interval = int(self.cfg.sim.overflow_check_interval)
        if not self._health_checked_by_caller and interval > 0 and self.common_step_counter % interval == 0:
            self._read_health()

    def _read_physics_state(self) -> None:
        """Derived views of the physics state (no per-env memory: recomputed from qpos/qvel/sensors)."""
        qpos, qvel = self.sim.qpos, self.sim.qvel
        self.base_pos = qpos[:, 0:3]
        self.base_quat = qpos[:, 3:7]
        self.base_lin_vel = quat_rotate_inverse(self.base_quat, qvel[:, 0:3])  # free joint: world-frame linear vel
        self.base_ang_vel = qvel[:, 3:6]  # free joint: angular velocity is already in the body frame
        self.projected_gravity = projected_gravity(self.base_quat)
        self.dof_pos = qpos[:, self.qpos_idx]
        self.dof_vel = qvel[:, self.qvel_idx]
        self.torques = self.sim.data_view("actuator_force")
        forces = self.sim.sensordata[:, self.floor_force_idx]  # (num_envs, num_links, 3)
        self.link_floor_force = torch.norm(forces, dim=-1)
        self.penalized_contact_force = self.link_floor_force[:, self.penalized_idx]
        self.feet_force = forces[:, self.feet_idx]  # (num_envs, feet, 3) world frame; obstacle tasks add theirs
        self.feet_pos = self.sim.data_view("xpos")[:, self.feet_body_ids]  # (num_envs, feet, 3) foot centres

    def _update_state(self) -> None:
        """The one place where per-env memory advances (air time, foot velocity); reset in :meth:`reset_idx`."""
        step = (self.feet_pos - self.last_feet_pos) / self.policy_dt
        self.feet_vel = torch.where(self.feet_pos_fresh.view(-1, 1, 1), torch.zeros_like(step), step)
        self.last_feet_pos = self.feet_pos.clone()
        self.feet_pos_fresh[:] = False
        # any support counts as contact: the floor, or an obstacle the task adds to feet_force (a platform's top)
        contact = torch.norm(self.feet_force, dim=-1) > self.cfg.asset.contact_force_threshold
        filtered = contact | self.last_feet_contact
        first = (self.feet_air_time > 0.0) & filtered
        self.feet_air_time += self.policy_dt
        self.feet_first_contact = first.float()
        self.feet_air_time_at_touchdown = self.feet_air_time * self.feet_first_contact
        self.feet_air_time *= ~filtered
        self.last_feet_contact = contact

    def _apply_events(self) -> None:
        resample = (self.episode_length_buf % self.resample_interval) == 0
        fresh = cmd_fns.sample_commands(
            self.cfg.commands.ranges, self.num_envs, self.cfg.commands.small_command_threshold, self.device
        )
        self.commands = torch.where(resample.unsqueeze(1), fresh, self.commands)
        if self.cfg.commands.heading_command:
            yaw = yaw_from_quat(self.base_quat)
            self.commands[:, 2] = cmd_fns.heading_to_yaw_rate(
                self.commands[:, 3], yaw, self.cfg.commands.heading_stiffness, self.cfg.commands.ranges.ang_vel_yaw
            )
        for e in self.interval_events:  # each env on its own timer, so envs are not all pushed in the same step
            self.event_countdown[e.name], due = events.advance_timers(self.event_countdown[e.name], e.interval)
            e.fn(self, due)

    def _check_termination(self) -> None:
        """Evaluate every termination term (``cfg.terminations``) into its buffer.

        An episode ends where any fires or the physics went non-finite, as a time-out where only time-out terms fire.
        """
        self.reset_buf = self.nonfinite_buf.clone()
        time_out = torch.zeros_like(self.reset_buf)
        for term, fn in self.termination_terms.values():
            fired = fn(self)
            setattr(self, term.buffer, fired)
            self.reset_buf |= fired
            if term.time_out:
                time_out |= fired
        self.time_out_buf = time_out

    def _compute_reward(self) -> None:
        self.rew_buf = torch.zeros(self.num_envs, device=self.device)
        for name, (fn, scale) in self.reward_terms.items():
            r = fn(self) * scale
            self.rew_buf += r
            self.episode_sums.setdefault(name, torch.zeros(self.num_envs, device=self.device)).add_(r)
        if self.cfg.rewards.only_positive_rewards:
            self.rew_buf.clip_(min=0.0)
        self.rew_buf.masked_fill_(self.nonfinite_buf, 0.0)

    def _step_log(self) -> dict[str, torch.Tensor]:
        err = torch.norm(self.commands[:, :2] - self.base_lin_vel[:, :2], dim=1)
        return {
            "/metrics/lin_vel_error": err.mean(),
            "/sim/nonfinite_worlds": self.nonfinite_buf.sum().float(),
        }

    def _compute_observations(self) -> TensorDict:
        groups = {name: g.compute(self) for name, g in self.obs_groups.items()}
        if self.history_length:
            groups["history"] = self._push_history(groups["policy"])
        return TensorDict(groups, batch_size=[self.num_envs], device=self.device)

    def _push_history(self, policy_obs: torch.Tensor) -> torch.Tensor:
        """Append this step's policy observation to the history (the one place it advances).

        Envs reset since the last push start with their history filled by the current observation.
        Shape: (num_envs, K * dim).
        """
        stacked = policy_obs.unsqueeze(1).expand(-1, self.history_length, -1)
        if self.history is None:
            self.history = stacked.clone()
        else:
            shifted = torch.cat([self.history[:, 1:], policy_obs.unsqueeze(1)], dim=1)
            self.history = torch.where(self.history_fresh.view(-1, 1, 1), stacked, shifted)
        self.history_fresh.zero_()
        return self.history.flatten(1)

    # ================================================================== resets
    def reset_idx(self, envs: torch.Tensor) -> None:
        """Reset physics, domain randomisation draws, commands and every per-env buffer of ``envs``.

        Args:
            envs: A boolean mask over all envs (what :meth:`step` passes: no host sync), or env ids. Every random
                draw is made for all envs and kept for the selected ones only, so a mask needs no count on the host.
        """
        if envs.dtype != torch.bool and len(envs) == 0:
            return
        mask = env_mask(envs, self.num_envs)
        col = mask.unsqueeze(1)
        self._log_episodes(mask)
        self._reset_physics(mask)
        self._run_reset_events(mask)
        for e in self.interval_events:  # no draw at all without interval events: evaluation rollouts stay the same
            fresh = events.draw_countdown(e.interval, self.num_envs, self.device)
            self.event_countdown[e.name] = torch.where(mask, fresh, self.event_countdown[e.name])
        fresh = cmd_fns.sample_commands(
            self.cfg.commands.ranges, self.num_envs, self.cfg.commands.small_command_threshold, self.device
        )
        self.commands = torch.where(col, fresh, self.commands)
        for buf in (self.actions, self.last_actions, self.last_dof_vel, self.last_torques, self.feet_air_time):
            buf.masked_fill_(col, 0.0)
        self.last_feet_contact.masked_fill_(col, False)
        self.feet_pos_fresh |= mask
        self.history_fresh |= mask
        self.episode_length_buf.masked_fill_(mask, 0)
        for s in self.episode_sums.values():
            s.masked_fill_(mask, 0.0)

    def _reset_physics(self, mask: torch.Tensor) -> None:
        """Start pose, velocity, controls and sensor/solver state of the worlds in ``mask`` (drawn for all)."""
        n, init = self.num_envs, self.cfg.init_state
        qpos = torch.zeros(n, self.sim.qpos.shape[1], device=self.device)
        qpos[:, :7] = self.init_qpos_root
        lo, hi = init.dof_pos_reset_scale
        qpos[:, self.qpos_idx] = self.default_dof_pos * (
            lo + (hi - lo) * torch.rand(n, self.num_actions, device=self.device)
        )
        qvel = torch.zeros(n, self.sim.qvel.shape[1], device=self.device)
        qvel[:, 0:6] = (2.0 * torch.rand(n, 6, device=self.device) - 1.0) * init.base_vel_reset
        col = mask.unsqueeze(1)
        self.sim.qpos.copy_(torch.where(col, qpos, self.sim.qpos))
        self.sim.qvel.copy_(torch.where(col, qvel, self.sim.qvel))
        self.sim.ctrl.copy_(torch.where(col, self.default_dof_pos, self.sim.ctrl))
        self.sim.data_view("sensordata").masked_fill_(col, 0.0)
        self.sim.data_view("actuator_force").masked_fill_(col, 0.0)
        self.sim.clear_warmstart(mask)

    def _run_reset_events(self, mask: torch.Tensor) -> None:
        """The reset events of ``cfg.events`` (new friction, base mass, CoM, motor strength, ...) for ``mask``."""
        for e in self.reset_events:
            e.fn(self, mask)

    def _log_episodes(self, envs: torch.Tensor) -> None:
        """Put the episode statistics of finished envs in ``extras["log"]`` beside the per-step metrics.

        rsl-rl's logger reads ``extras["log"]`` only on steps without an ``"episode"`` entry, so one dict keeps
        both. Names without a slash are logged under ``Episode/``.

        ``envs`` (mask or ids) are the finished envs. The keys are there on every step, so that no host sync decides
        them: a step on which no episode finished repeats the values of the last one that did (0 before any).
        """
        mask = env_mask(envs, self.num_envs)
        ep = {
            f"rew_{k}": self._finished_mean(v, mask) / self.max_episode_length_s for k, v in self.episode_sums.items()
        }
        for term, _ in self.termination_terms.values():  # share of the finished episodes that the term ended
            ep[term.episode_key] = self._finished_mean(getattr(self, term.buffer), mask)
        self._log_held(ep, mask.any())
        self.extras["log"]["nonfinite_resets_total"] = self.nonfinite_total.float()
        self.extras["log"]["epa_dropped_contacts_total"] = self.epa_dropped_total.float()

    @staticmethod
    def _finished_mean(values: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """Mean of per-env ``values`` over the envs in ``mask`` (0 for an empty mask), without a host sync."""
        w = mask.float()
        return (values.float() * w).sum() / w.sum().clamp(min=1.0)

    def _log_held(self, stats: dict[str, torch.Tensor], fresh: torch.Tensor) -> None:
        """Put ``stats`` in ``extras["log"]`` where ``fresh`` (0-d bool), else the last fresh values (0 before any)."""
        held = self.__dict__.setdefault("_held_episode_log", {})
        log = self.extras.setdefault("log", {})
        for k, v in stats.items():
            held[k] = torch.where(fresh, v, held.get(k, torch.zeros_like(v)))
            log[k] = held[k]

    # ================================================================== checkpoints: curriculum and env state
    def curriculum_state(self) -> dict:
        """Curriculum progress that a checkpoint keeps.

        A resumed run then does not start over at the easiest level (legged_gym forgets it). None here; tasks with a
        curriculum override this and :meth:`load_curriculum_state`.
        """
        return {}

    def load_curriculum_state(self, state: dict) -> None:
        """Restore what :meth:`curriculum_state` returned; nothing here, as the base env has no curriculum."""

    def env_state(self) -> dict:
        """Everything a resume needs to continue these episodes exactly (:mod:`legged_traverse.envs.env_state`)."""
        return env_state.capture(self)

    def load_env_state(self, state: dict) -> str | None:
        """Restore an :meth:`env_state`; returns ``None``, or why it was not restored (another config, ...)."""
        return env_state.restore(self, state)
