"""rsl_ext hooks rsl-rl-lib through overrides of its methods: an upgrade of rsl-rl-lib that changes a hooked method, or
the loop that calls them, fails here instead of silently skipping a save, a health check or a recording.

The hooks: the runners override ``OnPolicyRunner.__init__`` (the logger), ``learn`` (one rsl-rl iteration per call,
our work between them), ``save``, ``load`` and ``_configure_multi_gpu``; ``LeggedLogger`` overrides ``Logger``'s
``init_logging_writer``, ``stop_logging_writer``, ``abort_logging_writer`` and ``log``; ``RecordingEnv`` is a
``VecEnv``.
"""

from __future__ import annotations

import ast
import copy
import inspect
import os
import textwrap

import pytest
import torch
from rsl_rl.env import VecEnv
from rsl_rl.runners import DistillationRunner, OnPolicyRunner
from rsl_rl.utils.logger import Logger

from rsl_ext.runners import LeggedOnPolicyRunner, StudentRunner, TeacherRunner
from rsl_ext.runners.logger import LeggedLogger
from rsl_ext.runners.recording_env import RecordingEnv
from tests.test_teacher import DummyEnv, train_cfg

# (our class, the rsl-rl class it extends): every method of ours that rsl-rl's class also has must keep its signature
OVERRIDES = (
    (LeggedOnPolicyRunner, OnPolicyRunner),
    (TeacherRunner, OnPolicyRunner),
    (StudentRunner, DistillationRunner),
    (LeggedLogger, Logger),
    (RecordingEnv, VecEnv),
)
# what rsl-rl-lib 5.5.1 has, by name: the methods hooked, and what our code calls of rsl-rl's
HOOKED = {
    OnPolicyRunner: ("__init__", "learn", "save", "load", "_configure_multi_gpu"),
    DistillationRunner: ("learn",),
    Logger: ("__init__", "init_logging_writer", "stop_logging_writer", "abort_logging_writer", "log", "save_model"),
}


def _params(fn) -> list[tuple[str, object, object]]:
    return [(p.name, p.kind, p.default) for p in inspect.signature(fn).parameters.values()]


def _defined(klass: type, package: str) -> set[str]:
    """The functions that the classes of ``package`` in ``klass``'s MRO define."""
    return {
        n
        for k in klass.__mro__
        if k.__module__.startswith(package)
        for n, v in vars(k).items()
        if inspect.isfunction(v)
    }


def _overridden(ours: type, base: type) -> list[str]:
    return sorted(_defined(ours, "rsl_ext") & _defined(base, "rsl_rl"))


@pytest.mark.parametrize(("ours", "base"), OVERRIDES, ids=lambda c: c.__name__)
def test_every_override_keeps_rsl_rl_s_signature(ours, base):
    overridden = _overridden(ours, base)
    assert overridden, f"{ours.__name__} overrides nothing of {base.__name__}"
    for name in overridden:
        mine, theirs = getattr(ours, name), getattr(base, name)
        assert _params(mine) == _params(theirs), f"{ours.__name__}.{name} no longer matches rsl-rl's {base.__name__}"


def test_the_hooked_methods_are_still_rsl_rl_s():
    for klass, names in HOOKED.items():
        for name in names:
            assert name in vars(klass), f"rsl-rl's {klass.__name__} no longer defines {name}"
    assert set(_overridden(LeggedOnPolicyRunner, OnPolicyRunner)) >= {"__init__", "learn", "save", "load"}


def _source_tree(fn) -> ast.AST:
    return ast.parse(textwrap.dedent(inspect.getsource(fn)))


def _attribute_calls(tree: ast.AST, owner: str) -> set[str]:
    """Names ``X`` of the calls ``self.<owner>.X(...)`` (owner "" : ``self.X(...)``) in ``tree``."""
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
            value = node.func.value
            on_owner = isinstance(value, ast.Attribute) and value.attr == owner
            on_self = isinstance(value, ast.Name) and value.id == "self"
            if (owner and on_owner) or (not owner and on_self):
                found.add(node.func.attr)
    return found


def test_rsl_rl_s_loop_calls_what_we_hook():
    loop = _source_tree(OnPolicyRunner.learn)
    # the writer opened and stopped per call (LeggedLogger spans them), one log per iteration, rsl-rl's own saves
    assert {"init_logging_writer", "log", "stop_logging_writer", "abort_logging_writer", "process_env_step"} <= (
        _attribute_calls(loop, "logger")
    )
    assert "save" in _attribute_calls(loop, "")
    # after its loop rsl-rl names the iteration by its index: learn() sets the count of updates after each call
    assigned = [
        n.value.id
        for n in ast.walk(loop)
        if isinstance(n, ast.Assign)
        and any(isinstance(t, ast.Attribute) and t.attr == "current_learning_iteration" for t in n.targets)
        and isinstance(n.value, ast.Name)
    ]
    assert assigned == ["it"]


def test_the_recording_env_has_all_rsl_rl_reads_of_an_env():
    read = set()
    for fn in (OnPolicyRunner.learn, OnPolicyRunner.__init__):
        for node in ast.walk(_source_tree(fn)):
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Attribute) and node.value.attr == "env":
                read.add(node.attr)
    assert read, "rsl-rl's runner reads nothing of its env any more?"
    missing = sorted(n for n in read if not hasattr(RecordingEnv, n))
    assert not missing, f"RecordingEnv lacks what rsl-rl reads of an env: {missing}"


def test_the_logger_is_built_with_rsl_rl_s_arguments():
    calls = [
        n
        for n in ast.walk(_source_tree(OnPolicyRunner.__init__))
        if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id == "Logger"
    ]
    assert len(calls) == 1
    theirs = {k.arg for k in calls[0].keywords}
    ours = next(
        {k.arg for k in n.keywords}
        for n in ast.walk(_source_tree(LeggedLogger.for_runner))
        if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id == "cls"
    )
    assert ours == theirs == set(inspect.signature(Logger.__init__).parameters) - {"self"}


class _CountingEnv(DummyEnv):
    health_checks = 0

    def check_health(self) -> None:
        self.health_checks += 1


def test_one_run_is_one_writer_one_log_per_update_and_saves_by_update_count(tmp_path, monkeypatch):
    import torch.utils.tensorboard as tb

    opened, logged = [], []
    real_writer = tb.SummaryWriter
    monkeypatch.setattr(tb, "SummaryWriter", lambda *a, **k: opened.append(1) or real_writer(*a, **k))
    monkeypatch.setattr(
        Logger, "log", lambda self, it, start_it, total_it, *a, **k: logged.append((it, start_it, total_it))
    )
    cfg = train_cfg()
    cfg["save_interval"] = 2
    torch.manual_seed(0)
    env = _CountingEnv()
    runner = LeggedOnPolicyRunner(env, copy.deepcopy(cfg), log_dir=str(tmp_path), device="cpu")
    assert isinstance(runner.logger, LeggedLogger)
    runner.learn(3)
    assert len(opened) == 1  # one writer for the run (rsl-rl opens one per call of its learn)
    assert logged == [(0, 0, 3), (1, 0, 3), (2, 0, 3)]  # the console counts the whole run
    assert env.health_checks == 3
    assert runner.current_learning_iteration == 3
    assert sorted(f for f in os.listdir(tmp_path) if f.startswith("model_")) == ["model_2.pt", "model_3.pt"]
    runner.learn(1)  # a second run opens a writer of its own, as rsl-rl's learn does
    assert len(opened) == 2 and logged[-1] == (3, 3, 4)


def test_an_error_in_a_run_aborts_the_writer_once(tmp_path, monkeypatch):
    aborted = []
    monkeypatch.setattr(Logger, "abort_logging_writer", lambda self: aborted.append(1))

    class FailingEnv(DummyEnv):
        def check_health(self) -> None:
            raise RuntimeError("overflow")

    runner = LeggedOnPolicyRunner(FailingEnv(), copy.deepcopy(train_cfg()), log_dir=str(tmp_path), device="cpu")
    with pytest.raises(RuntimeError, match="overflow"):
        runner.learn(2)
    assert aborted == [1]
    assert not [f for f in os.listdir(tmp_path) if f.startswith("model_")]


class _Recorder:
    def __init__(self, path, env, num_envs):
        self.path, self.steps, self.closed = path, [], False

    def log_step(self, env, t):
        assert isinstance(env, DummyEnv)  # the env itself, not the wrapper
        self.steps.append(t)

    def close(self):
        self.closed = True


def test_the_teacher_records_one_whole_rollout_through_the_recording_env(tmp_path):
    made = []
    cfg = {**train_cfg(), "record_interval": 2, "record_envs": 1}
    torch.manual_seed(0)
    env = DummyEnv()
    runner = TeacherRunner(env, copy.deepcopy(cfg), log_dir=str(tmp_path), device="cpu")
    runner.recorder_factory = lambda path, e, n: made.append(_Recorder(path, e, n)) or made[-1]
    runner.learn(4)  # recorded after iterations 0 and 2: the rollouts of 1 and 3; none after the last
    assert [os.path.basename(r.path) for r in made] == ["it_0.rrd", "it_2.rrd"]
    assert all(r.closed and r.steps == list(range(cfg["num_steps_per_env"])) for r in made)
    assert runner.env is env  # trained on the env itself again


class _NonFiniteEnv(DummyEnv):
    """Puts NaN into one part of its output (an observation group or the rewards) at step ``at``."""

    def __init__(self, part: str, at: int = 5) -> None:
        super().__init__()
        self.part, self.at, self.steps = part, at, 0

    def step(self, actions):
        obs, reward, dones, extras = super().step(actions)
        self.steps += 1
        if self.steps == self.at:
            (reward if self.part == "rewards" else obs[self.part])[3] = float("nan")
        return obs, reward, dones, extras


def test_rsl_rl_s_loop_still_reads_check_for_nan_which_the_runner_turns_into_one_check_per_iteration():
    keys = {
        n.args[0].value
        for n in ast.walk(_source_tree(OnPolicyRunner.learn))
        if isinstance(n, ast.Call) and isinstance(n.func, ast.Attribute) and n.func.attr == "get" and n.args
        if isinstance(n.args[0], ast.Constant)
    }
    assert "check_for_nan" in keys


@pytest.mark.parametrize("part", ["rewards", "policy"])
def test_a_non_finite_rollout_stops_the_run_before_its_update_is_saved(tmp_path, part):
    cfg = train_cfg()
    cfg["save_interval"] = 1
    at = int(cfg["num_steps_per_env"]) + 3  # a step of the second iteration
    runner = LeggedOnPolicyRunner(_NonFiniteEnv(part, at), copy.deepcopy(cfg), log_dir=str(tmp_path), device="cpu")
    name = "rewards" if part == "rewards" else f"observation group '{part}'"
    with pytest.raises(ValueError, match=f"rollout of update 2 holds NaN or Inf in: {name}"):
        runner.learn(3)
    assert sorted(f for f in os.listdir(tmp_path) if f.startswith("model_")) == ["model_1.pt"]
    assert runner.cfg["check_for_nan"] is True  # the run's own setting is left as it was


def test_the_finite_check_costs_one_host_sync_an_iteration_not_one_per_step_and_group(tmp_path):
    from legged_traverse.utils.host_syncs import count_host_syncs

    totals = {}
    for check in (True, False):
        cfg = train_cfg()
        cfg["check_for_nan"] = check
        torch.manual_seed(0)
        runner = LeggedOnPolicyRunner(DummyEnv(), cfg, log_dir=str(tmp_path / str(check)), device="cpu")
        runner.learn(1)
        with count_host_syncs() as syncs:
            runner.learn(1)
        totals[check] = syncs.total
    assert totals[True] - totals[False] == 1
