"""Event terms: what the env does to the worlds at a reset or on a timer (domain randomisation, pushes).

The config's ``events`` group lists the events in use, each as a group of its keyword parameters (``None`` turns an
inherited event off). An event is registered once under a name with its mode (``@event(mode=...)``):

- ``"reset"``: run at every reset for the envs being reset (e.g. a new friction draw);
- ``"interval"``: run on a per-env timer of ``interval_s`` seconds (a setting of its group, read by the env, not a
  parameter of the function). Each env's first firing is drawn at its reset, uniform over one interval, so the envs
  are not all pushed in the same step.

An event is ``fn(s, envs, **params)``: ``envs`` is a boolean mask over all envs, and every random draw is made for all
envs and kept for the masked ones, so no count reaches the host. The reset events then write every world's model
field from its draw (one kernel each, no select): the worlds not reset get again the value they hold. Events run in
the order they were registered, not in the config's order, so a config that lists them differently draws the same
random stream.

An event that draws a quantity the policy's critic observes keeps it in ``env.dr[<event name>]`` (e.g.
``env.dr["friction"]``), which holds the ``nominal`` value the event registered while the event is off; the
``privileged`` observation terms read it. Tasks register their own events with :func:`event`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch

from legged_traverse.envs.commands import uniform
from legged_traverse.envs.terms import TermRegistry
from legged_traverse.utils.host_syncs import put_rows
from legged_traverse.utils.ranges import Range

MODES = ("reset", "interval")
INTERVAL_S = Range(low=0, low_open=True, unit="s")  # an interval event's seconds between firings


@dataclass(frozen=True)
class EventTerm:
    """One registered event.

    Attributes:
        fn: ``fn(s, envs, **params) -> None``; ``envs`` is a bool mask of shape (num_envs,).
        mode: ``"reset"`` or ``"interval"``.
        check: ``check(params, where)`` raises ValueError for parameters the event cannot use (``None``: no check).
        nominal: ``nominal(n, num_actions, device)``: the value of the event's draw in ``env.dr`` while the event is
            off (``None``: the event keeps no draw).
    """

    fn: Callable[..., None]
    mode: str
    check: Callable[[dict, str], None] | None = None
    nominal: Callable[[int, int, torch.device], torch.Tensor] | None = None

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ValueError(f"event mode must be one of {MODES}, got {self.mode!r}")

    @property
    def settings(self) -> tuple[str, ...]:
        """What the env reads of the event's config group itself: an interval event's ``interval_s``."""
        return ("interval_s",) if self.mode == "interval" else ()


@dataclass(frozen=True)
class BoundEvent:
    """An event of the config, its parameters bound.

    Attributes:
        name: The event's name.
        fn: ``fn(s, envs)``.
        mode: ``"reset"`` or ``"interval"``.
        interval: Policy steps between firings (interval events; 0 for reset events).
    """

    name: str
    fn: Callable[..., None]
    mode: str
    interval: int = 0


EVENTS: TermRegistry[EventTerm] = TermRegistry("event", EventTerm, leading=2)
event = EVENTS.register  # ``@event(mode="reset" | "interval", check=..., nominal=...)``: register the function


def resolve_event_terms(spec: dict[str, dict | None], policy_dt: float) -> list[BoundEvent]:
    """The events of the config's ``events`` group (as a dict), in registration order, their parameters bound.

    Raises:
        KeyError: an unknown event, or parameters missing or unknown.
        ValueError: parameters the event cannot use (e.g. a reversed range, a non-positive interval).
    """
    bound = EVENTS.resolve(spec, "events")
    events = []
    for name in [n for n in EVENTS if n in bound]:
        b, where, interval = bound[name], f"events.{name}", 0
        if b.term.mode == "interval":
            if "interval_s" not in b.settings:
                raise KeyError(f"{where}: missing setting 'interval_s' (seconds between firings)")
            interval_s = float(b.settings["interval_s"])
            INTERVAL_S.check(f"{where}.interval_s", interval_s)
            interval = max(1, int(round(interval_s / policy_dt)))
        if b.term.check is not None:
            b.term.check(b.params, where)
        events.append(BoundEvent(name, b.fn, b.term.mode, interval))
    return events


def nominal_draws(n: int, num_actions: int, device) -> dict[str, torch.Tensor]:
    """``env.dr`` with every randomisation off: each registered draw's nominal value, by event name."""
    return {name: e.nominal(n, num_actions, device) for name, e in EVENTS.items() if e.nominal is not None}


def range_check(low_bound: float | None = None) -> Callable[[dict, str], None]:
    """A check that ``params["range"]`` is ``[low, high]`` with low <= high (and low >= ``low_bound``).

    The range is a :class:`~legged_traverse.utils.ranges.Range`, so its error is the one-line wording of every range.
    """
    rng = Range(low=low_bound, length=2, ordered=True)

    def check(params: dict, where: str) -> None:
        if "range" in params:  # else bind_params names the missing parameter
            rng.check(f"{where}.range", params["range"])

    return check


# ---------------------------------------------------------------------------------------------- reset events
@event(mode="reset", check=range_check(0.0), nominal=lambda n, a, dev: torch.ones(n, device=dev))
def friction(s, envs: torch.Tensor, range: list[float]) -> None:
    """Scale every geom's sliding friction by one draw per env from ``range`` (x nominal)."""
    put_rows(envs, uniform(*range, s.num_envs, device=s.device), s.dr["friction"])
    torch.mul(s.nominal_friction, s.dr["friction"].unsqueeze(1), out=s.sim.model_view("geom_friction")[:, :, 0])


@event(mode="reset", check=range_check(), nominal=lambda n, a, dev: torch.zeros(n, device=dev))
def added_mass(s, envs: torch.Tensor, range: list[float]) -> None:
    """Add one draw per env from ``range`` [kg] to the base's mass."""
    put_rows(envs, uniform(*range, s.num_envs, device=s.device), s.dr["added_mass"])
    torch.add(s.dr["added_mass"], s.nominal_base_mass, out=s.sim.model_view("body_mass")[:, s.base_body])


@event(mode="reset", check=range_check(), nominal=lambda n, a, dev: torch.zeros(n, 3, device=dev))
def com_displacement(s, envs: torch.Tensor, range: list[float]) -> None:
    """Move the base's centre of mass by a draw per env and axis from ``range`` [m]."""
    put_rows(envs, uniform(*range, s.num_envs, 3, device=s.device), s.dr["com_displacement"])
    torch.add(s.nominal_base_ipos, s.dr["com_displacement"], out=s.sim.model_view("body_ipos")[:, s.base_body])


@event(mode="reset", check=range_check(0.0), nominal=lambda n, a, dev: torch.ones(n, a, device=dev))
def motor_strength(s, envs: torch.Tensor, range: list[float]) -> None:
    """Scale each motor's PD gains (the whole PD torque, kp and kd) by a draw per env and motor from ``range``."""
    put_rows(envs, uniform(*range, s.num_envs, s.num_actions, device=s.device), s.dr["motor_strength"])
    strength = s.dr["motor_strength"]
    torch.mul(s.joint_kp, strength, out=s.sim.model_view("actuator_gainprm")[:, :, 0])
    torch.mul(strength.unsqueeze(2), s.pd_bias, out=s.sim.model_view("actuator_biasprm")[:, :, 1:3])


# ------------------------------------------------------------------------------------------- interval events
def push_velocity(n: int, max_vel_xy: float, device) -> torch.Tensor:
    """Planar base velocity kicks, uniform in ``[-max_vel_xy, max_vel_xy]`` per axis. Shape: (n, 2)."""
    reach = abs(float(max_vel_xy))
    return uniform(-reach, reach, n, 2, device=device)


@event(mode="interval")
def push(s, envs: torch.Tensor, max_vel_xy: float) -> None:
    """Set the base's planar velocity of the envs due to a kick (:func:`push_velocity`) [m/s]."""
    kick = push_velocity(s.num_envs, max_vel_xy, s.device)
    put_rows(envs, kick, s.sim.qvel[:, 0:2])


# ------------------------------------------------------------------------------------------------- timers
def draw_countdown(interval: int, n: int, device) -> torch.Tensor:
    """Policy steps to each env's first firing, uniform over 1..``interval``. Shape: (n,), long."""
    return torch.randint(1, interval + 1, (n,), device=device)


def advance_timers(countdown: torch.Tensor, interval: int) -> torch.Tensor:
    """One policy step of per-env timers ``countdown`` (n,), in place; returns the envs due now (n,).

    A due env's timer starts again at ``interval``.
    """
    countdown -= 1
    due = countdown <= 0
    countdown.masked_fill_(due, interval)
    return due
