"""Termination terms: what ends an episode, each a pure function of the env state registered under a name.

The config's ``terminations`` group lists the terms in use, each as a group of its keyword parameters (empty for a
term that takes none; ``None`` turns an inherited term off). Every step the env evaluates each term into a column of
``termination_fired`` (n, terms); ``termination_results[name]`` is the column of the term ``name`` (what evaluation
reads), and the episodes end where any term fires. A term registered with ``time_out=True`` ends them as time-outs
(bootstrapped by PPO), every other one as a failure. The share of finished episodes that each term ended is logged as
``Episode/<episode_key>`` (the term's name unless it says otherwise).

Tasks register their own terms with :func:`termination` (e.g. the traverse task's lane and stall rules in
``legged_traverse/tasks/traverse/terminations.py``). A non-finite physics state is no term: the env resets such
worlds whatever the config says.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch

from legged_traverse.envs.terms import BoundTerm, TermRegistry


@dataclass(frozen=True)
class TerminationTerm:
    """One registered termination term.

    Attributes:
        fn: ``fn(s, **params) -> Tensor`` of shape (num_envs,), bool: the episodes this term ends now.
        episode_key: Logged as ``Episode/<episode_key>``: the share of finished episodes the term ended (default: the
            term's name).
        time_out: The term ends episodes as time-outs (``time_out_buf``), not failures.
        settings: Names in the term's config group that the env reads itself (the stall rule's ``progress``).
    """

    fn: Callable[..., torch.Tensor]
    episode_key: str = ""
    time_out: bool = False
    settings: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not self.episode_key:
            object.__setattr__(self, "episode_key", self.fn.__name__)


TERMINATIONS: TermRegistry[TerminationTerm] = TermRegistry("termination", TerminationTerm)
termination = TERMINATIONS.register  # ``@termination(episode_key=..., time_out=...)``: register the function


def resolve_termination_terms(spec: dict[str, dict | None]) -> dict[str, BoundTerm[TerminationTerm]]:
    """The terms of the config's ``terminations`` group (as a dict) that are on, their parameters bound.

    Raises:
        KeyError: an unknown term name, or parameters missing or unknown.
    """
    return TERMINATIONS.resolve(spec, "terminations")


@termination(episode_key="timed_out", time_out=True)
def time_out(s) -> torch.Tensor:
    """The episode has lasted ``env.episode_length_s``."""
    return s.episode_length_buf >= s.max_episode_length


@termination(episode_key="fell_by_contact")
def base_contact(s) -> torch.Tensor:
    """A link of ``asset.terminate_after_contacts_on`` (e.g. the base) touches the floor.

    Touching is a force above ``asset.contact_force_threshold``, the contact threshold every contact check of the env
    uses.
    """
    contact = s.link_floor_force[:, s.termination_idx] > s.cfg.asset.contact_force_threshold
    return contact.any(dim=1)


@termination(episode_key="fell_by_tilt")
def tilt(s, max_gravity_z: float) -> torch.Tensor:
    """The base is tilted so far that gravity's z in the base frame exceeds ``max_gravity_z`` (-0.5: past 60°)."""
    return s.projected_gravity[:, 2] > max_gravity_z
