"""Course meshes come from the same boxes the simulator uses; the show_course script writes its three outputs."""

from __future__ import annotations

import numpy as np
import pytest
import torch
import trimesh

import legged_traverse.tasks  # noqa: F401
from legged_traverse.registry import task_registry
from legged_traverse.terrain.meshes import boxes_mesh, export_course


def test_box_mesh_bounds_are_the_boxes():
    centers = np.array([[2.0, 0.0, 0.1], [0.0, 0.0, -10.0]])  # the second one is parked: skipped
    halves = np.array([[1.0, 0.5, 0.1], [0.01, 0.01, 0.01]])
    mesh = boxes_mesh(centers, halves)
    np.testing.assert_allclose(mesh.bounds, [[1.0, -0.5, 0.0], [3.0, 0.5, 0.2]], atol=1e-9)
    assert mesh.is_watertight


def test_exported_course_matches_the_sim_geometry(tmp_path):
    cfg, _ = task_registry.make_cfgs("go2_traverse")
    cfg.env.num_envs = 4
    env = task_registry.make_env("go2_traverse", cfg, verbose=False)
    path = export_course(env.course, [0], str(tmp_path / "course.obj"))
    loaded = trimesh.load(path, force="mesh")
    slots = env.slot_geoms
    pos = env.sim.model_view("geom_pos")[0, slots].numpy()
    size = env.sim.model_view("geom_size")[0, slots].numpy()
    live = pos[:, 2] > -5
    lo, hi = (pos - size)[live].min(axis=0), (pos + size)[live].max(axis=0)
    np.testing.assert_allclose(loaded.bounds, np.stack([lo, hi]), atol=1e-5)


def test_show_course_writes_png_mesh_and_recording(tmp_path):
    pytest.importorskip("rerun")
    from legged_traverse.scripts import show_course

    png, mesh, rrd = tmp_path / "c.png", tmp_path / "c.glb", tmp_path / "c.rrd"
    show_course.main(["--levels", "0", "9", "--steps", "2", "--png", str(png), "--mesh", str(mesh), "--rrd", str(rrd)])
    for f in (png, mesh, rrd):
        assert f.stat().st_size > 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(SystemExit):
        show_course.main(["--levels", "12"])  # one line: levels out of range


def test_traverse_recording_has_obstacles_and_collision_domain(tmp_path):
    pytest.importorskip("rerun")
    import os
    import subprocess
    import sys

    from legged_traverse.recording.rerun_recorder import RerunRecorder

    cfg, _ = task_registry.make_cfgs("go2_traverse")
    cfg.env.num_envs = 2
    env = task_registry.make_env("go2_traverse", cfg, verbose=False)
    # a box right around the robot's front so the collision domain has occupied points to draw
    env.course.centers[0, 0] = torch.tensor([0.45, 0.0, 0.3])
    env.course.halves[0, 0] = torch.tensor([0.1, 0.5, 0.3])
    env._write_slot_geometry(torch.tensor([0]))
    rec = RerunRecorder(str(tmp_path / "t.rrd"), env, num_envs=2)
    for t in range(2):
        env.step(torch.zeros(2, env.num_actions))
        rec.log_step(env, t)
    assert env.collision_domain[0].any()
    path = rec.close()
    cli = os.path.join(os.path.dirname(sys.executable), "rerun")
    if not os.path.exists(cli):
        pytest.skip("rerun command-line tool not installed next to python")
    printed = subprocess.run([cli, "rrd", "print", path], capture_output=True, text=True, timeout=120).stdout
    for entity in ("world/env0/obstacle", "world/env0/collision_domain", "world/env0/colliding_links"):
        assert entity in printed
