"""What a checkpoint keeps of an env, so that a resumed run continues its episodes as if training had never stopped.

The state is taken generically, so that a buffer a later change adds is kept too:

- every tensor attribute of the env (episode lengths, commands, the observation history, the last actions, push
  timers, domain-randomisation draws, per-env memory, counters), the dicts of them (``episode_sums``,
  ``event_countdown``, ...), the last observations (a ``TensorDict``) and every number attribute (the policy-step
  counter ``common_step_counter``);
- the same of each object the env names in its class attribute ``env_state_parts`` (a tuple of attribute names; the
  traverse task's obstacle course and penetrable walls: levels, sides, boxes, fall rates, solid/penetrable draws);
- the physics, :meth:`~legged_traverse.sim.warp_sim.WarpSim.state_dict`: qpos, qvel, ctrl, the solver's warm start,
  sensors, and what domain randomisation and the course wrote into the per-world model fields.

Constants come along (index tensors, nominal values): a state is restored only into an env of the same class built
from the same config (every setting, ``env.num_envs`` included), where they are equal anyway. Another config means
other constants, other buffers or another course: :func:`restore` then changes nothing and says why, and the env keeps
the fresh episodes it was built with. Restored tensors are copied into the env's own buffers where shapes match, so
views and captured graphs keep pointing at live memory. A state saved by earlier code is read in today's config keys
and attribute names (:mod:`legged_traverse.utils.legacy_keys`). Random generators are the runner's to keep (torch, CUDA,
numpy); no Warp generator is used.
"""

from __future__ import annotations

import json
import os
from typing import Any

import torch
from tensordict import TensorDict

from legged_traverse.utils import legacy_keys
from legged_traverse.utils.config import class_to_dict, differences

VERSION = 1
_SKIPPED = ("cfg", "device", "scene", "sim")  # the config, the device, the model and the sim (taken on its own)


def _is_tensor_tree(value: Any) -> bool:
    """A tensor, or a dict of str to tensors and such dicts (e.g. ``extras``)."""
    if isinstance(value, torch.Tensor):
        return True
    return isinstance(value, dict) and all(isinstance(k, str) and _is_tensor_tree(v) for k, v in value.items())


def _take(value: Any) -> Any:
    if isinstance(value, torch.Tensor):
        return value.detach().clone()
    if isinstance(value, TensorDict):
        return {"tensordict": {k: v.detach().clone() for k, v in value.items()}, "batch_size": list(value.batch_size)}
    if isinstance(value, dict):
        return {k: _take(v) for k, v in value.items()}
    return value


def _attributes(obj: Any) -> dict[str, Any]:
    """The state attributes of ``obj``: tensors, trees of them, TensorDicts and numbers."""
    out = {}
    for name, value in vars(obj).items():
        if name in _SKIPPED:
            continue
        kept = isinstance(value, TensorDict) or _is_tensor_tree(value)
        if kept or (isinstance(value, (bool, int, float)) and not isinstance(value, torch.Tensor)):
            out[name] = _take(value)
    return out


def _config(env) -> dict:
    """The env's config as JSON, the robot file by its name: its folder is wherever the repository is checked out."""
    cfg = json.loads(json.dumps(class_to_dict(env.cfg), default=str))
    asset = cfg.get("asset")
    if isinstance(asset, dict) and isinstance(asset.get("file"), str):
        asset["file"] = os.path.basename(asset["file"])
    return cfg


def capture(env) -> dict:
    """The env's state (see the module doc): tensors on the env's device, cloned."""
    return {
        "version": VERSION,
        "env_class": type(env).__name__,
        "config": _config(env),
        "attributes": _attributes(env),
        "parts": {name: _attributes(getattr(env, name)) for name in getattr(env, "env_state_parts", ())},
        "sim": env.sim.state_dict(),
    }


def mismatch(env, state: dict) -> str | None:
    """Why ``state`` cannot be restored into ``env`` (one line), or ``None`` when it can."""
    if state.get("version") != VERSION:
        return f"it has format {state.get('version')}, this code reads {VERSION}"
    if state.get("env_class") != type(env).__name__:
        return f"it is of a {state.get('env_class')} env, this is a {type(env).__name__}"
    now = _config(env)
    lines = differences(state["config"], now, tuple(sorted(set(state["config"]) | set(now))))
    if lines:
        more = f" and {len(lines) - 2} more" if len(lines) > 2 else ""
        return f"the env config differs from the run's ({'; '.join(lines[:2])}{more})"
    missing = [name for name in state["parts"] if not hasattr(env, name)]
    if missing:
        return f"this env has no {missing[0]}"
    return None


def _put(current: Any, saved: Any, device: torch.device) -> Any:
    """``saved`` written into ``current`` where it fits (in place), else as a new value; returns the value to keep."""
    if isinstance(saved, torch.Tensor):
        if isinstance(current, torch.Tensor) and current.shape == saved.shape and current.dtype == saved.dtype:
            current.copy_(saved)
            return current
        return saved.to(device)
    if isinstance(saved, dict) and "tensordict" in saved:
        values = saved["tensordict"]
        if isinstance(current, TensorDict) and set(current.keys()) == set(values):
            for k, v in values.items():
                current[k] = _put(current[k], v, device)
            return current
        return TensorDict({k: v.to(device) for k, v in values.items()}, batch_size=saved["batch_size"], device=device)
    if isinstance(saved, dict):
        if not isinstance(current, dict):
            current = {}
        for k in [k for k in current if k not in saved]:
            del current[k]
        for k, v in saved.items():
            current[k] = _put(current.get(k), v, device)
        return current
    return saved


def _put_attributes(obj: Any, saved: dict, device: torch.device) -> None:
    for name, value in saved.items():
        setattr(obj, name, _put(getattr(obj, name, None), value, device))


def restore(env, state: dict) -> str | None:
    """Write a :func:`capture` back into ``env``; returns ``None``, or why nothing was restored (one line)."""
    why = mismatch(env, state)
    if why is not None:
        return why
    env.sim.load_state_dict(state["sim"])
    _put_attributes(env, legacy_keys.current_attributes(dict(state["attributes"])), env.device)
    for name, saved in state["parts"].items():
        _put_attributes(getattr(env, name), saved, env.device)
    return None
