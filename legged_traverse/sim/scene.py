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
# Collision bits of the geoms the scene adds (floor, obstacle slots). The robot's geoms are contype 1, conaffinity 0
# (no self-collision); world geoms are contype 2, conaffinity 1, so a robot-world pair matches (1 & 1) and a
# world-world pair never does (2 & 1 == 0), whatever the bodies: both engines also skip pairs of two dof-less
# bodies today, but the bits keep a floor-box pair out of the broadphase even if an obstacle body got a joint.
WORLD_CONTYPE = 2
WORLD_CONAFFINITY = 1


@dataclass
class ContactSensorGroup:
    """Where one set of per-link contact sensors lives in ``sensordata``.

    Attributes:
        links: Body names, one sensor each.
        adr: Start index in ``sensordata`` of each sensor (its data are [found, fx, fy, fz]).
    """

    links: list[str]
    adr: list[int]


OBSTACLE_BODY = "obstacles"


@dataclass
class Scene:
    """The compiled scene and the bookkeeping the env needs to read it.

    Attributes:
        model: The compiled model.
        floor_contacts: One link–floor contact sensor per link.
        obstacle_contacts: One link–obstacles contact sensor per link (``None`` without obstacle slots).
        slot_geoms: Geom ids of the obstacle slot boxes (on the mocap body ``obstacles``), in slot order.
    """

    model: mujoco.MjModel
    floor_contacts: ContactSensorGroup
    obstacle_contacts: ContactSensorGroup | None = None
    slot_geoms: list[int] | None = None


def add_contact_sensor(spec: mujoco.MjSpec, name: str, link: str, reftype, refname: str) -> None:
    """Add a contact sensor ``name``: the net contact force [found, fx, fy, fz] of body ``link`` against ``refname``.

    The force is the vector sum over the pair's contacts (reduce = netforce), world frame; ``sim2sim`` adds the same
    sensor for its fall rule.
    """
    sensor = spec.add_sensor()
    sensor.name = name
    sensor.type = mujoco.mjtSensor.mjSENS_CONTACT
    sensor.objtype = mujoco.mjtObj.mjOBJ_BODY
    sensor.objname = link
    sensor.reftype = reftype
    sensor.refname = refname
    sensor.intprm = [_CONTACT_DATA_FOUND_FORCE, _CONTACT_REDUCE_NETFORCE, 1]


def _add_obstacle_slots(spec: mujoco.MjSpec, num_slots: int) -> None:
    """Add ``num_slots`` obstacle box geoms on one mocap body, parked below the floor.

    Per-world ``geom_pos``/``geom_size`` (with ``geom_rbound``/``geom_aabb``) then give every world its own obstacle;
    geoms on the world body would ignore a per-world ``geom_pos``.
    """
    body = spec.worldbody.add_body()
    body.name = OBSTACLE_BODY
    body.mocap = True
    for i in range(num_slots):
        g = body.add_geom()
        g.name = f"obstacle_slot_{i}"
        g.type = mujoco.mjtGeom.mjGEOM_BOX
        g.size = [0.01, 0.01, 0.01]
        g.pos = [0.0, 0.0, -10.0]  # parked below the floor until the course places it
        g.contype = WORLD_CONTYPE
        g.conaffinity = WORLD_CONAFFINITY
        g.rgba = [0.55, 0.45, 0.35, 1.0]


def build_scene(
    robot_xml: str,
    link_bodies: list[str],
    timestep: float,
    solver_iterations: int,
    ls_iterations: int,
    obstacle_slots: int = 0,
) -> Scene:
    """Compile robot + flat floor + one ``link``–``floor`` net-force contact sensor per link.

    With ``obstacle_slots`` > 0 the scene also gets a mocap body of obstacle slot boxes and one
    ``link``–``obstacles`` sensor per link.

    Args:
        robot_xml: Path of the robot MJCF.
        link_bodies: Bodies to sense contact on (e.g. base, hips, thighs, calves, feet).
        timestep: Physics time step in seconds.
        solver_iterations: Constraint solver iterations.
        ls_iterations: Line-search iterations.
        obstacle_slots: Number of obstacle box slots (0: flat ground only).

    Returns:
        The compiled scene with its contact sensor and slot bookkeeping.

    Raises:
        FileNotFoundError: ``robot_xml`` does not exist.
        KeyError: A name in ``link_bodies`` is not a body of the robot model.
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
    floor.contype = WORLD_CONTYPE
    floor.conaffinity = WORLD_CONAFFINITY

    for link in link_bodies:
        add_contact_sensor(spec, f"floor_contact_{link}", link, mujoco.mjtObj.mjOBJ_GEOM, FLOOR_GEOM)
    if obstacle_slots > 0:
        _add_obstacle_slots(spec, obstacle_slots)
        for link in link_bodies:
            add_contact_sensor(spec, f"obstacle_contact_{link}", link, mujoco.mjtObj.mjOBJ_BODY, OBSTACLE_BODY)

    model = spec.compile()

    def group(prefix: str) -> ContactSensorGroup:
        adr = [int(model.sensor_adr[model.sensor(f"{prefix}_{link}").id]) for link in link_bodies]
        return ContactSensorGroup(links=list(link_bodies), adr=adr)

    scene = Scene(model=model, floor_contacts=group("floor_contact"))
    if obstacle_slots > 0:
        scene.obstacle_contacts = group("obstacle_contact")
        scene.slot_geoms = [model.geom(f"obstacle_slot_{i}").id for i in range(obstacle_slots)]
    return scene
