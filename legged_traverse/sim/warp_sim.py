"""The one class that owns MuJoCo-Warp: model upload, data, the decimation loop and zero-copy torch views.

Everything the env reads or writes about the physics goes through :class:`WarpSim`, so that no other module
needs to know about Warp arrays, CUDA graphs, streams or contact buffers.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import mujoco_warp as mjw
import torch
import warp as wp
from mujoco_warp._src.types import OverflowType

from legged_traverse.sim.warp_init import init_warp

wp.config.log_level = 30  # WARNING: kernel load/compile chatter would hide the training log
init_warp()

# Overflows that mean the simulation silently lost constraints or contacts. Solver iteration limits are not in
# this set: reaching them is normal with few iterations and does not corrupt the state.
_FATAL_OVERFLOWS = (
    OverflowType.NEFC
    | OverflowType.NJMAX_NNZ
    | OverflowType.BROADPHASE
    | OverflowType.NARROWPHASE
    | OverflowType.CCD
    | OverflowType.HFIELD
    | OverflowType.CONTACT_MATCH
)
# Not a buffer: EPA's fixed-size horizon (MJ_MAX_EPAHORIZON, a compile-time constant) ran out for one convex pair, which
# then gets no contact that step. Rare (1 world of 4096 in ~100 iterations of teacher training), not fixable by any
# setting, and the next step computes the pair afresh: counted, never fatal.
_COUNTED_OVERFLOWS = OverflowType.EPA_HORIZON


# What a checkpoint keeps of each world, so that a resumed run steps on exactly as the run it continues:
# MuJoCo's integration state (mjSTATE_INTEGRATION: time, qpos, qvel, act, history, plastic, the solver's warm start,
# ctrl, applied forces, eq_active, mocap, userdata) and the sleep counters; what the env reads between two steps
# (sensors, actuator forces, body positions, accelerations); and the overflow flags. Everything else in Data is
# recomputed from these by the next step. No Warp random generator is used, so there is none to keep.
STATE_FIELDS = (
    "time",
    "qpos",
    "qvel",
    "act",
    "history",
    "plastic",
    "qacc_warmstart",
    "ctrl",
    "qfrc_applied",
    "xfrc_applied",
    "eq_active",
    "mocap_pos",
    "mocap_quat",
    "userdata",
    "tree_asleep",
    "sensordata",
    "actuator_force",
    "xpos",
    "qacc",
    "overflow",
)


class SimOverflowError(RuntimeError):
    """Raised when a contact or constraint buffer overflowed: results would silently lose contacts."""


@dataclass
class SimOptions:
    """Settings of one :class:`WarpSim`.

    Attributes:
        num_worlds: Number of parallel worlds (one per env).
        device: ``"cpu"`` or ``"cuda[:i]"``.
        decimation: Physics steps per :meth:`WarpSim.step` call.
        nconmax: Contacts allocated per world (pooled over all worlds).
        njmax: Constraint rows allocated per world (a hard per-world limit).
        batched_fields: Model fields given one copy per world (domain randomisation, per-env geometry).
        use_cuda_graph: Capture the decimation loop as a CUDA graph (``None``: on CUDA only).
    """

    num_worlds: int
    device: str = "cpu"
    decimation: int = 4
    nconmax: int = 48
    njmax: int = 256
    batched_fields: tuple[str, ...] = ()
    use_cuda_graph: bool | None = None


def warp_device_name(device: str) -> str:
    """Map a torch device string to Warp's name (``cuda`` → ``cuda:0``)."""
    dev = torch.device(device)
    if dev.type == "cuda":
        return f"cuda:{dev.index or 0}"
    if dev.type == "cpu":
        return "cpu"
    raise ValueError(f"unsupported device {device!r}: use 'cpu' or 'cuda[:i]'")


class WarpSim:
    """Batched MuJoCo-Warp simulation with torch views of its state.

    Args:
        mj_model: The compiled host model (the scene: robot, floor, obstacles, sensors).
        options: See :class:`SimOptions`.
    """

    def __init__(self, mj_model: mujoco.MjModel, options: SimOptions) -> None:
        if options.num_worlds < 1:
            raise ValueError(f"num_worlds must be at least 1, got {options.num_worlds}")
        if options.decimation < 1:
            raise ValueError(f"decimation must be at least 1, got {options.decimation}")
        self.mj_model = mj_model
        self.options = options
        self.num_worlds = options.num_worlds
        self.torch_device = torch.device(options.device)
        self.wp_device = wp.get_device(warp_device_name(options.device))
        if self.wp_device.is_cuda and not torch.cuda.is_available():
            raise RuntimeError(f"device {options.device!r} requested but torch sees no CUDA device")
        self.use_graph = self.wp_device.is_cuda if options.use_cuda_graph is None else options.use_cuda_graph
        self.dt = float(mj_model.opt.timestep)

        with wp.ScopedDevice(self.wp_device):
            batch = {name: self.num_worlds for name in options.batched_fields}
            self.model = mjw.put_model(mj_model, batch_sizes=batch)
            self.model.opt.warn_overflow = 0  # we report overflows ourselves, with the task's own words
            self.data = mjw.make_data(mj_model, nworld=self.num_worlds, nconmax=options.nconmax, njmax=options.njmax)
        self._stream = self.wp_device.stream if self.wp_device.is_cuda else None
        self._graph = None
        self._views: dict[str, torch.Tensor] = {}

    # ------------------------------------------------------------------ views
    def data_view(self, name: str) -> torch.Tensor:
        """Zero-copy torch view of a ``Data`` array (e.g. ``qpos``: shape (num_worlds, nq)).

        Writes through the view are seen by the next :meth:`step`, captured graph included.
        """
        if name not in self._views:
            arr = getattr(self.data, name)
            self._views[name] = wp.to_torch(arr)
        return self._views[name]

    def model_view(self, name: str) -> torch.Tensor:
        """Zero-copy torch view of a batched ``Model`` field, shape (num_worlds, ...).

        Raises:
            ValueError: if the field was not listed in ``batched_fields`` (it is shared by all worlds, and a
                write would change every world).
        """
        if name not in self.options.batched_fields:
            raise ValueError(
                f"model field {name!r} is not batched; add it to sim batched_fields to change it per world"
            )
        key = f"model.{name}"
        if key not in self._views:
            self._views[key] = wp.to_torch(getattr(self.model, name))
        return self._views[key]

    @property
    def qpos(self) -> torch.Tensor:
        """Shape: (num_worlds, nq)."""
        return self.data_view("qpos")

    @property
    def qvel(self) -> torch.Tensor:
        """Shape: (num_worlds, nv)."""
        return self.data_view("qvel")

    @property
    def ctrl(self) -> torch.Tensor:
        """Shape: (num_worlds, nu)."""
        return self.data_view("ctrl")

    @property
    def sensordata(self) -> torch.Tensor:
        """Shape: (num_worlds, nsensordata)."""
        return self.data_view("sensordata")

    # ------------------------------------------------------------------ checkpoints
    def state_dict(self) -> dict[str, dict[str, torch.Tensor]]:
        """Copies of every world's state (:data:`STATE_FIELDS`) and of the batched model fields.

        The batched fields hold what domain randomisation and per-world geometry wrote into the model (friction,
        masses, centres of mass, gains, obstacle boxes). Tensors stay on the sim's device.
        """
        return {
            "data": {name: self.data_view(name).clone() for name in STATE_FIELDS if hasattr(self.data, name)},
            "model": {name: self.model_view(name).clone() for name in self.options.batched_fields},
        }

    def load_state_dict(self, state: dict[str, dict[str, torch.Tensor]]) -> None:
        """Write a :meth:`state_dict` back in place (a captured CUDA graph keeps its buffers).

        Raises:
            ValueError: a field is missing or has another shape (another model or world count).
        """
        targets = [("data", name, self.data_view) for name in state["data"]]
        targets += [("model", name, self.model_view) for name in self.options.batched_fields]
        for part, name, view in targets:
            saved = state[part].get(name)
            now = view(name)
            if saved is None or tuple(saved.shape) != tuple(now.shape):
                got = "missing" if saved is None else tuple(saved.shape)
                raise ValueError(f"sim state {part}.{name}: {got} does not fit this sim's {tuple(now.shape)}")
        for part, name, view in targets:
            view(name).copy_(state[part][name].to(self.torch_device))

    # ------------------------------------------------------------------ stepping
    def _run_decimation(self) -> None:
        for _ in range(self.options.decimation):
            mjw.step(self.model, self.data)

    def _capture(self) -> None:
        # The first eager run compiles every kernel; a capture must not include module loading. The state before it is
        # put back whole (time and sensors too), so the capture leaves no trace in what a checkpoint keeps.
        state = self.state_dict()["data"]
        with wp.ScopedDevice(self.wp_device), wp.ScopedStream(self._stream):
            self._run_decimation()
            wp.synchronize_device(self.wp_device)
            with wp.ScopedCapture(device=self.wp_device, stream=self._stream) as capture:
                self._run_decimation()
            self._graph = capture.graph
        for k, v in state.items():
            self.data_view(k).copy_(v)

    def step(self) -> None:
        """Advance every world by ``decimation`` physics steps (one policy step)."""
        if not self.use_graph:
            with wp.ScopedDevice(self.wp_device):
                self._run_decimation()
            return
        if self._graph is None:
            torch.cuda.current_stream(self.torch_device).synchronize()
            self._capture()
        torch_stream = wp.stream_from_torch(torch.cuda.current_stream(self.torch_device))
        self._stream.wait_stream(torch_stream)  # writes made by torch are done before physics reads them
        wp.capture_launch(self._graph, stream=self._stream)
        torch_stream.wait_stream(self._stream)  # torch reads the results only after the graph has run

    def forward(self) -> None:
        """Recompute positions, contacts and sensors from the current qpos/qvel without advancing time."""
        with wp.ScopedDevice(self.wp_device):
            if self.wp_device.is_cuda:
                torch_stream = wp.stream_from_torch(torch.cuda.current_stream(self.torch_device))
                self._stream.wait_stream(torch_stream)
                with wp.ScopedStream(self._stream):
                    mjw.forward(self.model, self.data)
                torch_stream.wait_stream(self._stream)
            else:
                mjw.forward(self.model, self.data)

    def clear_warmstart(self, worlds: torch.Tensor) -> None:
        """Forget solver warm-start and accelerations of reset worlds: a teleport must not start from stale forces.

        Args:
            worlds: A boolean mask over all worlds (no host sync), or world ids.
        """
        for name in ("qacc_warmstart", "qacc"):
            view = self.data_view(name)
            if worlds.dtype == torch.bool:
                view.masked_fill_(worlds.unsqueeze(1), 0.0)
            else:
                view[worlds] = 0.0

    # ------------------------------------------------------------------ health
    def overflow_flags(self) -> torch.Tensor:
        """Per-world bitmask of fatal buffer overflows since the last :meth:`clear_overflow`. Shape: (num_worlds,)."""
        return self.data_view("overflow") & int(_FATAL_OVERFLOWS)

    def clear_overflow(self) -> None:
        """Reset every world's overflow bitmask (fatal and counted flags alike)."""
        self.data_view("overflow").zero_()

    def check_overflow(self) -> torch.Tensor:
        """Raise :class:`SimOverflowError` naming the buffer that overflowed (reads device memory: call rarely).

        Clears the counted (non-fatal) flag it reports.

        Returns:
            0-d tensor: the number of worlds in which EPA dropped a contact since the last call (see
            ``_COUNTED_OVERFLOWS``).

        Raises:
            SimOverflowError: A fatal buffer overflow is flagged in some world.
        """
        raw = self.data_view("overflow")
        dropped = ((raw & int(_COUNTED_OVERFLOWS)) != 0).sum()
        raw.bitwise_and_(~int(_COUNTED_OVERFLOWS))
        flags = self.overflow_flags()
        bad = flags != 0
        if not bool(bad.any()):
            return dropped
        combined = 0
        for v in flags[bad].unique().tolist():
            combined |= int(v)
        names = [f.name for f in OverflowType if f.value and not (f.value & (f.value - 1)) and combined & f.value]
        hint = {
            "NEFC": f"sim.njmax (now {self.options.njmax})",
            "BROADPHASE": f"sim.nconmax (now {self.options.nconmax})",
            "NARROWPHASE": f"sim.nconmax (now {self.options.nconmax})",
        }
        fixes = sorted({hint[n] for n in names if n in hint}) or ["the contact/constraint buffers"]
        raise SimOverflowError(
            f"MuJoCo-Warp buffer overflow ({', '.join(names)}) in {int(bad.sum())} of {self.num_worlds} worlds: "
            f"contacts would be silently dropped; increase {' and '.join(fixes)}"
        )

    def nonfinite_worlds(self) -> torch.Tensor:
        """Boolean mask of worlds whose state is NaN or infinite. Shape: (num_worlds,)."""
        # one sum per world: a NaN or an infinity anywhere in the state makes it non-finite, and x - x is NaN then
        total = self.qpos.sum(dim=1) + self.qvel.sum(dim=1)
        return (total - total) != 0.0


def body_ids(mj_model: mujoco.MjModel, names: list[str]) -> list[int]:
    """Ids of named bodies, with a clear error for a missing one."""
    ids = []
    for name in names:
        i = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_BODY, name)
        if i < 0:
            raise KeyError(f"body {name!r} not found in the model")
        ids.append(i)
    return ids
