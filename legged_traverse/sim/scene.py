"""Builds the simulated scene (robot + ground + contact sensors) as one compiled MuJoCo model.

The robot MJCF holds only the robot. Everything a task adds around it — the floor, per-link contact sensors, and
(later) obstacle geometry — is added here through ``mujoco.MjSpec``, so the robot file stays reusable.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import mujoco

# Contact sensor data spec: bit 0 = "found" (number of contacts), bit 1 = "force" (3 values).
_CONTACT_DATA_FOUND_FORCE = 1 | 2
_CONTACT_REDUCE_NETFORCE = 3
FLOOR_GEOM = "floor"


@dataclass
class ContactSensorGroup:
    """Where one set of per-link contact sensors lives in ``sensordata``.

    Attributes:
        links: Body names, one sensor each.
        adr: Start index in ``sensordata`` of each sensor (its data are [found, fx, fy, fz]).
    """

    links: list[str]
    adr: list[int]


@dataclass
class Scene:
    """The compiled scene and the bookkeeping the env needs to read it."""

    model: mujoco.MjModel
    floor_contacts: ContactSensorGroup


def build_scene(
    robot_xml: str,
    link_bodies: list[str],
    timestep: float,
    solver_iterations: int,
    ls_iterations: int,
) -> Scene:
    """Compile robot + flat floor + one ``link``–``floor`` net-force contact sensor per link.

    Args:
        robot_xml: Path of the robot MJCF.
        link_bodies: Bodies to sense contact on (e.g. base, hips, thighs, calves, feet).
        timestep: Physics time step in seconds.
        solver_iterations: Constraint solver iterations.
        ls_iterations: Line-search iterations.
    """
    if not os.path.isfile(robot_xml):
        raise FileNotFoundError(f"robot model not found: {robot_xml}")
    spec = mujoco.MjSpec.from_file(robot_xml)
    spec.option.timestep = timestep
    spec.option.iterations = solver_iterations
    spec.option.ls_iterations = ls_iterations
    known = {b.name for b in spec.bodies}
    missing = [b for b in link_bodies if b not in known]
    if missing:
        raise KeyError(f"link bodies not in {os.path.basename(robot_xml)}: {missing}")

    floor = spec.worldbody.add_geom()
    floor.name = FLOOR_GEOM
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [0.0, 0.0, 0.05]
    floor.contype = 1
    floor.conaffinity = 1

    for link in link_bodies:
        sensor = spec.add_sensor()
        sensor.name = f"floor_contact_{link}"
        sensor.type = mujoco.mjtSensor.mjSENS_CONTACT
        sensor.objtype = mujoco.mjtObj.mjOBJ_BODY
        sensor.objname = link
        sensor.reftype = mujoco.mjtObj.mjOBJ_GEOM
        sensor.refname = FLOOR_GEOM
        sensor.intprm = [_CONTACT_DATA_FOUND_FORCE, _CONTACT_REDUCE_NETFORCE, 1]

    model = spec.compile()
    adr = [int(model.sensor_adr[model.sensor(f"floor_contact_{link}").id]) for link in link_bodies]
    return Scene(model=model, floor_contacts=ContactSensorGroup(links=list(link_bodies), adr=adr))
