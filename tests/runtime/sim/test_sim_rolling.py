"""A lying can set rolling on the level table slows down and stops well before the edge, whatever its
heading, speed and size: nothing the hand knocks over or lets go lying rolls off the table by itself."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pybullet as p
import pytest
from scipy.spatial.transform import Rotation

from runtime.sim import SimWorld
from runtime.sim.bodies import FLOOR_Z_M, TABLE_CENTRE_M, TABLE_HALF_M
from runtime.sim.world import PHYSICS_HZ

pytestmark = pytest.mark.sim
Worlds = Callable[[str], SimWorld]

START_XY_M = TABLE_CENTRE_M
"""The can starts at the table's centre: 45 cm from the front and back edges, 65 cm from the sides."""
SPEEDS_M_S = (0.1, 0.2, 0.3)
"""What a can knocked by the hand or let go lying rolls at."""


def _clear_table(world: SimWorld, keep: str) -> None:
    """Every object but ``keep`` down on the floor, out of its way."""
    for k, name in enumerate(n for n in world.object_names() if n != keep):
        T = np.eye(4)
        T[:3, 3] = (-2.0, -2.5 + 0.3 * k, FLOOR_Z_M + 0.01)
        world.set_object_pose(name, T)


def _roll(world: SimWorld, can: str, heading_rad: float, speed_m_s: float) -> tuple[list[float], float]:
    """Lay ``can`` on its side at the table's centre, axis across ``heading_rad``, rolling along it
    without slipping at ``speed_m_s``; return its speeds every 0.1 s over 4 s and the distance it went."""
    e = world.entity(can)
    radius = e.model.half_footprint_m[0]
    direction = np.array([math.cos(heading_rad), math.sin(heading_rad), 0.0])
    R = Rotation.from_euler("xz", [math.pi / 2.0, heading_rad]).as_matrix()  # the can's axis level, across
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = np.array([*START_XY_M, radius]) - R @ np.array(e.model.com_m)
    world.set_object_pose(can, T)
    world.step(PHYSICS_HZ // 4)
    start = world.object_pose(can)[:3, 3] + R @ np.array(e.model.com_m)
    omega = np.cross([0.0, 0.0, 1.0], direction) * speed_m_s / radius
    p.resetBaseVelocity(e.body_id, list(direction * speed_m_s), list(omega), physicsClientId=world.client_id)
    speeds = []
    for _ in range(40):
        world.step(PHYSICS_HZ // 10)
        lin, _ang = p.getBaseVelocity(e.body_id, physicsClientId=world.client_id)
        speeds.append(float(np.linalg.norm(lin)))
    centre = world.object_pose(can)[:3, 3] + world.object_pose(can)[:3, :3] @ np.array(e.model.com_m)
    return speeds, float(np.linalg.norm((centre - start)[:2]))


@pytest.mark.parametrize("can", ["alphabet_soup_1", "tomato_sauce_1"])
@pytest.mark.parametrize("heading_deg", [0.0, 90.0, 180.0, -135.0])
def test_a_lying_can_rolls_to_a_stop_on_the_table(worlds: Worlds, can: str, heading_deg: float) -> None:
    world = worlds("soup_tomato")
    world.reset(3)
    _clear_table(world, can)
    edge_m = min(TABLE_HALF_M[0], TABLE_HALF_M[1])
    for speed in SPEEDS_M_S:
        speeds, went = _roll(world, can, math.radians(heading_deg), speed)
        label = f"{can} at {speed} m/s, heading {heading_deg}°"
        assert max(speeds) < speed, f"{label}: sped up to {max(speeds):.3f} m/s"
        assert speeds[len(speeds) // 2] < 0.5 * speed, f"{label}: still at {speeds[20]:.3f} m/s after 2 s"
        assert world.at_rest(can), f"{label}: still rolling after 4 s at {speeds[-1]:.3f} m/s"
        assert went < edge_m - 0.1, f"{label}: rolled {went * 100:.0f} cm (the edge is {edge_m * 100:.0f} cm)"
        assert abs(world.object_pose(can)[2, 3]) < 0.05, f"{label}: left the table"


WOBBLES = ((8.0, 0.0, 3.0), (10.0, 90.0, 4.0), (6.0, 45.0, 2.5), (12.0, 200.0, 5.0), (8.0, 300.0, 4.7))
"""(tilt, degrees; heading of the tilt's axis, degrees; angular speed, rad/s) of a mug set wobbling on its
base's rim, as one a pick's finger tipped and its tip guard let go (7 degrees, 3 rad/s measured)."""


def _wobble(world: SimWorld, mug: str, tilt_deg: float, heading_deg: float, spin_rad_s: float) -> None:
    """Stand ``mug`` at the table's centre tilted ``tilt_deg`` about a level axis at ``heading_deg``, rolling
    on its base's rim at ``spin_rad_s`` (the angular velocity level, square to that axis)."""
    e = world.entity(mug)
    axis = np.array([math.cos(math.radians(heading_deg)), math.sin(math.radians(heading_deg)), 0.0])
    T = np.eye(4)
    T[:3, :3] = Rotation.from_rotvec(math.radians(tilt_deg) * axis).as_matrix()
    T[:3, 3] = (*START_XY_M, 0.006)
    world.set_object_pose(mug, T)
    omega = np.cross([0.0, 0.0, 1.0], axis) * spin_rad_s
    p.resetBaseVelocity(e.body_id, [0.0, 0.0, 0.0], list(omega), physicsClientId=world.client_id)


@pytest.mark.parametrize(
    ("scene", "mug"),
    [
        ("two_mugs", "white_mug_1"),
        ("two_mugs", "yellow_white_mug_1"),
        ("two_mugs", "red_mug_1"),
        ("stove_moka", "moka_pot_1"),
    ],
)
def test_a_wobbling_mug_comes_to_rest_before_a_step_perceives_it(
    worlds: Worlds, scene: str, mug: str
) -> None:
    """A mug a failed pick left wobbling (or a moka pot let go tipped beside a target) is upright and at
    rest within the time a step waits for its reference (:data:`~runtime.embodied.adapter.PERCEIVE_SETTLE_S`),
    so the retry plans from where it stands, not from a pose in motion, and a place's check finds it
    settled."""
    from runtime.embodied.adapter import PERCEIVE_SETTLE_S

    world = worlds(scene)
    world.reset(3)
    _clear_table(world, mug)
    for tilt_deg, heading_deg, spin in WOBBLES:
        label = f"{mug} tilted {tilt_deg}° at {heading_deg}°, {spin} rad/s"
        _wobble(world, mug, tilt_deg, heading_deg, spin)
        assert world.settle(PERCEIVE_SETTLE_S, (mug,)), f"{label}: still moving after {PERCEIVE_SETTLE_S} s"
        world.step(PHYSICS_HZ // 2)
        up = world.object_pose(mug)[:3, 2]
        assert world.at_rest(mug), f"{label}: moving again 0.5 s after it seemed at rest"
        assert math.degrees(math.acos(min(1.0, float(up[2])))) < 2.0, f"{label}: at rest tilted, up={up}"
