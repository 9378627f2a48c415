"""Release spots on a surface that already carries something (:func:`free_surface_spots`,
:meth:`ReleaseSpots._crowded`): a second object placed on a plate keeps off the first, or fails saying so."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from runtime.embodied import SimWorldAdapter, sim_backend
from runtime.embodied.release_spots import SPOT_GAP_M
from runtime.embodied.side_spots import (
    ON_CROWDED_SHARE,
    Obstacle,
    free_surface_spots,
    release_parts,
    side_clearance,
)
from runtime.geometry import yaw_matrix
from runtime.sim.models import model

TASKS = Path(__file__).resolve().parents[2] / "tasks"
PLATE_HALF = np.array(model("plate").half_footprint_m)
RADIUS = ON_CROWDED_SHARE * model("plate").on_tolerance_m
HELD = {  # half footprints (world-aligned) of held objects: a box, a can, a mug's body across its handle
    "box": np.array([0.030, 0.040]),
    "can": np.array([0.036, 0.036]),
    "mug": np.array([0.052, 0.041]),
}
OCCUPANTS = {
    "box": np.array([0.040, 0.030]),
    "can": np.array([0.036, 0.036]),
    "mug": np.array([0.040, 0.052]),
}


def _parts(held_half: np.ndarray) -> list:
    """The held object, fingers closing along world x (opened 1 cm wider than it), hand, as released."""
    return release_parts(held_half, np.zeros(2), 0.05, 2.0 * float(held_half[0]) + 0.01, np.array([1.0, 0.0]))


@pytest.mark.parametrize("held", sorted(HELD))
@pytest.mark.parametrize("occupant", sorted(OCCUPANTS))
def test_a_spot_beside_what_stands_on_a_plate_keeps_off_it_in_the_on_radius(held: str, occupant: str) -> None:
    # Many layouts: the occupant anywhere within the radius, in eight directions from the middle.
    centre = np.array([0.60, 0.10])
    half, other = HELD[held], OCCUPANTS[occupant]
    parts = _parts(half)
    for r in (0.0, 0.02, RADIUS):
        for turn in np.linspace(0.0, 2.0 * np.pi, 8, endpoint=False):
            at = centre + r * np.array([np.cos(turn), np.sin(turn)])
            obstacles: list[Obstacle] = [(at - other, at + other, 0.08)]
            spots = free_surface_spots(
                centre, RADIUS, half, obstacles, parts, 0.02, centre - PLATE_HALF, centre + PLATE_HALF
            )
            for spot in spots:
                assert float(np.hypot(*(spot - centre))) <= RADIUS + 1e-9, "within the on radius"
                assert np.all(spot - half >= centre - PLATE_HALF - 1e-9), "on the plate's top"
                assert np.all(spot + half <= centre + PLATE_HALF + 1e-9), "on the plate's top"
                room = side_clearance(spot, parts, obstacles, 0.02)
                assert room >= SPOT_GAP_M - 1e-9, "the object, fingers and hand off the occupant"
            d = [float(np.hypot(*(s - centre))) for s in spots]
            assert d == sorted(d), "nearest the plate's middle first"
            # Where the occupant stands at the radius across the fingers' line (world y), the far side
            # leaves room for a box beside a box.
            if r == RADIUS and held == "box" and occupant == "box" and np.isclose(np.cos(turn), 0.0):
                assert spots, (turn, "a box beside a box at the plate's edge")


def test_no_spot_on_a_plate_when_what_stands_on_it_leaves_no_room() -> None:
    centre = np.array([0.60, 0.10])
    mug = OCCUPANTS["mug"]
    obstacles: list[Obstacle] = [(centre - mug, centre + mug, 0.10)]  # a mug in the middle
    for half in HELD.values():
        spots = free_surface_spots(
            centre, RADIUS, half, obstacles, _parts(half), 0.02, centre - PLATE_HALF, centre + PLATE_HALF
        )
        assert spots == []


def test_an_empty_plate_that_takes_a_second_object_later_gets_the_first_toward_its_edge() -> None:
    centre = np.array([0.60, 0.10])
    half = HELD["box"]
    toward = centre + np.array([0.0, RADIUS])
    spots = free_surface_spots(
        centre, RADIUS, half, [], _parts(half), 0.02, centre - PLATE_HALF, centre + PLATE_HALF, toward
    )
    assert spots and np.allclose(spots[0], toward, atol=1e-9)


@pytest.mark.sim
def test_a_mug_placed_on_a_plate_that_holds_a_pudding_box_keeps_it_there_or_fails_saying_so() -> None:
    # The pudding box stands on the plate, at its edge (room for the mug on the other side) or in its
    # middle (no room). The place either leaves both on the plate, or fails before it comes down,
    # saying there is no free spot, with the box still where it stood: never knocks it off.
    from lilo_dsl.check import check_text
    from runtime.interpreter import Backend, Interpreter

    class AsBuilt(SimWorldAdapter):
        def reset(self, seed: int) -> None:
            pass

    program = "scene mug_pudding\npick(white_mug_1) [retries=0] -> place(white_mug_1, plate_1) [retries=0]\n"
    checked = check_text(program, base_dir=TASKS)
    assert checked.plan is not None, checked.diagnostics
    px, py = 0.62, 0.05
    layouts = [(0.0, 0.045, 0.0), (0.0, -0.045, 0.0), (0.01, 0.045, 0.2), (0.0, 0.0, 0.3)]
    placed, outcomes = 0, []
    for seed, (dx, dy, yaw) in zip(range(900, 904), layouts, strict=True):
        backend, _timings, sim = sim_backend(TASKS / "scenes" / "mug_pudding.yaml", seed=seed)
        try:
            sim.set_object_pose("plate_1", yaw_matrix(px, py, 0.0, 0.0))
            sim.set_object_pose("red_mug_1", yaw_matrix(0.40, -0.30, 0.0, 0.0))
            sim.set_object_pose("white_mug_1", yaw_matrix(0.45, -0.15, 0.0, 0.0))
            sim.set_object_pose("chocolate_pudding_1", yaw_matrix(px + dx, py + dy, 0.012, yaw))
            assert sim.settle(2.0), seed
            before = sim.object_pose("chocolate_pudding_1")[:3, 3].copy()
            assert sim.evaluate("on", ["chocolate_pudding_1", "plate_1"]), seed
            trace = Interpreter(
                checked.plan, Backend(AsBuilt(sim), backend.reacher, backend.executor), world_name="sim"
            ).run(seed=seed)
            mug_on = sim.evaluate("on", ["white_mug_1", "plate_1"])
            box_on = sim.evaluate("on", ["chocolate_pudding_1", "plate_1"])
            said = any("no free spot on plate_1" in e.message for e in trace.events if e.step == 2)
            moved = float(np.linalg.norm(sim.object_pose("chocolate_pudding_1")[:3, 3] - before))
            outcomes.append((seed, mug_on, box_on, said, round(moved, 3)))
            assert box_on, outcomes
            assert mug_on or (said and moved < 0.005), outcomes
            placed += mug_on and box_on
        finally:
            sim.close()
    assert outcomes[-1][3], ("a box in the middle leaves no room", outcomes)
    assert placed >= 2, outcomes
