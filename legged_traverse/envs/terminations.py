"""Termination terms: what ends an episode, each a pure function of the env state registered under a name.

The config's ``terminations`` group lists the terms in use, each as a group of its keyword parameters (empty for a
term that takes none; ``None`` turns an inherited term off). Every step the env evaluates each term, keeps its result
in the term's own buffer (e.g. ``tilt_fall_buf``, which evaluation reads) and ends the episodes where any term fires.
A term marked ``time_out`` ends them as time-outs (bootstrapped by PPO), every other one as a failure. The share of
finished episodes that each term ended is logged as ``Episode/<episode_key>``.

Tasks register their own terms with :func:`termination` (e.g. the traverse task's lane and stall rules in
``legged_traverse/tasks/traverse/terminations.py``). A non-finite physics state is no term: the env resets such
worlds whatever the config says.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch

from legged_traverse.envs.terms import TermRegistry, bind_params


@dataclass(frozen=True)
class TerminationTerm:
    """One registered termination term.

    Attributes:
        fn: ``fn(s, **params) -> Tensor`` of shape (num_envs,), bool: the episodes this term ends now.
        episode_key: Logged as ``Episode/<episode_key>``: the share of finished episodes the term ended.
        buffer: The env attribute that holds the term's latest result.
        time_out: The term ends episodes as time-outs (``time_out_buf``), not failures.
    """

    fn: Callable[..., torch.Tensor]
    episode_key: str
    buffer: str
    time_out: bool = False


TERMINATIONS: TermRegistry[TerminationTerm] = TermRegistry("termination")


def termination(episode_key: str, buffer: str, time_out: bool = False) -> Callable:
    """Decorator: register the function as the termination term of the same name.

    Raises:
        DuplicateTermError: if the name is taken.
    """

    def register(fn: Callable[..., torch.Tensor]) -> Callable[..., torch.Tensor]:
        TERMINATIONS.add(fn.__name__, TerminationTerm(fn, episode_key, buffer, time_out))
        return fn

    return register


def resolve_termination_terms(spec: dict[str, dict | None]) -> dict[str, tuple[TerminationTerm, Callable]]:
    """Map each term of the config's ``terminations`` group (as a dict) to (term, function with its parameters bound).

    Raises:
        KeyError: an unknown term name, or parameters missing or unknown.
    """
    TERMINATIONS.lookup(spec, "terminations")
    return {
        name: (TERMINATIONS[name], bind_params(TERMINATIONS[name].fn, params, f"terminations.{name}"))
        for name, params in spec.items()
        if params is not None
    }


@termination("timed_out", "time_out_buf", time_out=True)
def time_out(s) -> torch.Tensor:
    """The episode has lasted ``env.episode_length_s``."""
    return s.episode_length_buf >= s.max_episode_length


@termination("fell_by_contact", "contact_fall_buf")
def base_contact(s) -> torch.Tensor:
    """A link of ``asset.terminate_after_contacts_on`` (e.g. the base) touches the floor.

    Touching is a force above ``asset.contact_force_threshold``, the contact threshold every contact check of the env
    uses.
    """
    contact = s.link_floor_force[:, s.termination_idx] > s.cfg.asset.contact_force_threshold
    return contact.any(dim=1)


@termination("fell_by_tilt", "tilt_fall_buf")
def tilt(s, max_gravity_z: float) -> torch.Tensor:
    """The base is tilted so far that gravity's z in the base frame exceeds ``max_gravity_z`` (-0.5: past 60°)."""
    return s.projected_gravity[:, 2] > max_gravity_z
