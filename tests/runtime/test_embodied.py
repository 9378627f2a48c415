"""The embodied backend's release spots: where a ``place ... in`` lets go in a container that holds
something, and the end-to-end effect (a second and further objects land beside the first)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from lilo_dsl.check import check_file
from runtime.embodied import SPOT_GAP_M, SPOT_WALL_M, free_release_spot, sim_backend

BASKET_LO = np.array([-0.14, -0.10, 0.01])
BASKET_HI = np.array([0.14, 0.10, 0.08])
CAN = np.array([0.036, 0.036])
BOX = np.array([0.045, 0.028])
TASKS = Path(__file__).resolve().parents[2] / "tasks"


def gap(spot: np.ndarray, half: np.ndarray, centre: np.ndarray, other: np.ndarray) -> float:
    """Axis-aligned separation of two footprints (negative when they overlap)."""
    return float(np.max(np.abs(spot[:2] - centre) - (half + other)))


def test_the_first_object_goes_to_a_corner_inside_the_walls() -> None:
    spot = free_release_spot(BASKET_LO, BASKET_HI, CAN, [])
    assert spot[2] == 0.0
    limit = BASKET_HI[:2] - CAN - SPOT_WALL_M
    assert np.allclose(np.abs(spot[:2]), limit, atol=1e-9)


def test_a_lone_object_too_big_to_share_goes_in_the_middle() -> None:
    bowl = np.array([0.071, 0.071])
    spot = free_release_spot(np.array([-0.11, -0.135, 0.0]), np.array([0.11, 0.135, 0.08]), bowl, [])
    assert np.allclose(spot, 0.0, atol=1e-9)


def test_six_items_fill_the_basket_without_overlapping() -> None:
    placed: list[tuple[np.ndarray, np.ndarray]] = []
    for half in [CAN, CAN, CAN, CAN, BOX, BOX]:
        spot = free_release_spot(BASKET_LO, BASKET_HI, half, placed)
        assert np.all(np.abs(spot[:2]) <= BASKET_HI[:2] - half - SPOT_WALL_M + 1e-9)
        for centre, other in placed:
            assert gap(spot, half, centre, other) >= SPOT_GAP_M - 1e-9
        placed.append((spot[:2].copy(), half))


def test_a_full_container_gives_the_spot_farthest_from_its_occupants() -> None:
    occupant = (np.zeros(2), np.array([0.14, 0.10]))
    spot = free_release_spot(BASKET_LO, BASKET_HI, CAN, [occupant])
    limit = BASKET_HI[:2] - CAN - SPOT_WALL_M
    assert np.isclose(np.max(np.abs(spot[:2]) - limit), 0.0, atol=1e-9)


@pytest.mark.sim
def test_a_second_object_in_the_basket_lands_beside_the_first() -> None:
    checked = check_file(TASKS / "soup_cheese.lilo")
    assert checked.plan is not None
    from runtime.interpreter import Interpreter

    backend, _timings, sim = sim_backend(TASKS / "scenes" / "soup_cheese.yaml", seed=0)
    try:
        trace = Interpreter(checked.plan, backend, world_name="sim").run(seed=0)
        contract = trace.contract()
        assert contract["goal"], contract["reason"]
        soup, cheese = sim.object_pose("alphabet_soup_1"), sim.object_pose("cream_cheese_1")
        assert np.linalg.norm(soup[:2, 3] - cheese[:2, 3]) > 0.07
        assert all(e["outcome"] == "success" for e in contract["events"])
    finally:
        sim.close()
