"""The embodied backend's release spots: where a ``place ... in`` lets go in a container that holds
something, and the end-to-end effect (a second and further objects land beside the first)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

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


def test_of_equal_corners_the_one_nearest_the_preferred_point_is_taken() -> None:
    far = free_release_spot(BASKET_LO, BASKET_HI, CAN, [], prefer_xy_m=np.array([0.5, 0.3]))
    near = free_release_spot(BASKET_LO, BASKET_HI, CAN, [], prefer_xy_m=np.array([-0.5, -0.3]))
    limit = BASKET_HI[:2] - CAN - SPOT_WALL_M
    assert np.allclose(far[:2], limit, atol=1e-9) and np.allclose(near[:2], -limit, atol=1e-9)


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


def test_in_a_full_container_an_object_goes_on_the_low_occupants_not_the_tall_ones() -> None:
    # Cans (10 cm) fill the near half, boxes (3.6 cm) the far half: nothing is free.
    cans = [(np.array([x, y]), CAN) for x in (-0.10, -0.03) for y in (-0.055, 0.055)]
    boxes = [(np.array([0.085, y]), BOX) for y in (-0.07, 0.0, 0.07)]
    tops = [0.10] * len(cans) + [0.036] * len(boxes)
    spot = free_release_spot(BASKET_LO, BASKET_HI, CAN, cans + boxes, tops_m=tops, rest_limit_m=0.05)
    assert spot[0] > 0.03 and spot[2] == pytest.approx(0.036)
    # Where even the lowest occupant is too tall to stay inside on top of it, the old rule holds.
    spot = free_release_spot(BASKET_LO, BASKET_HI, CAN, cans + boxes, tops_m=tops, rest_limit_m=0.02)
    assert spot[2] == 0.0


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


@pytest.mark.sim
def test_a_lone_box_goes_to_the_far_end_of_a_basket_near_the_table_edge() -> None:
    # kitchen_org's basket stands 10 cm from the table's near edge; its near end put the release over it.
    from lilo_dsl.check import check_text
    from runtime.interpreter import Interpreter

    program = "scene kitchen_org\npick(cream_cheese_1) -> place(cream_cheese_1, basket_1)\n"
    checked = check_text(program, base_dir=TASKS)
    assert checked.plan is not None, checked.diagnostics
    backend, _timings, sim = sim_backend(TASKS / "scenes" / "kitchen_org.yaml", seed=0)
    try:
        contract = Interpreter(checked.plan, backend, world_name="sim").run(seed=0).contract()
        assert contract["result"] == "success", contract["reason"]
        lo, hi = (np.asarray(c) for c in sim.entity("basket_1").model.inner_box_m)  # type: ignore[union-attr]
        middle = sim.object_pose("basket_1") @ np.r_[(lo + hi) / 2.0, 1.0]
        beyond = sim.object_pose("cream_cheese_1")[0, 3] - middle[0]  # along world x, away from the base
        assert beyond > 0.02, beyond
    finally:
        sim.close()


@pytest.mark.sim
def test_a_bowl_a_backtrack_drops_in_the_drawer_is_picked_again() -> None:
    # The drawer place fails (injected) with the bowl over the drawer; the backtrack lets it go there,
    # and the re-pick must reach it: the release spot lies in the part of the drawer out of the cabinet.
    from runtime.interpreter import Interpreter
    from runtime.interpreter.inject import FailureSchedule

    checked = check_file(TASKS / "table_org.lilo")
    assert checked.plan is not None
    step = next(s.index for s in checked.plan.steps if s.text == "place(black_bowl_1, bottom_drawer)")
    backend, _timings, sim = sim_backend(TASKS / "scenes" / "table_org.yaml", seed=1011817017)
    try:
        interp = Interpreter(checked.plan, backend, world_name="sim", inject=FailureSchedule([step]))
        contract = interp.run(seed=1011817017).contract()
        assert contract["result"] == "success", contract["reason"]
        decisions = [(e["step"], e["decision"]) for e in contract["events"]]
        assert (step, "backtrack") in decisions
    finally:
        sim.close()


class _Frames:
    """What a Recorder reads of a world: the simulated time and the two cameras' images."""

    def __init__(self) -> None:
        self.simulated_time_s = 0.0

    def render(self, camera: str) -> Any:
        shade = 60 if camera == "agentview" else 200
        rgb = np.full((24, 32, 3), shade, dtype=np.uint8)
        rgb[:, :4] = (255, 0, 0)  # a red band on the left: the channel order must survive
        rgb[0, 8 + round(self.simulated_time_s * 10)] = 0  # every frame differs (GIFs merge repeats)
        return type("View", (), {"rgb": rgb})()


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
def test_the_recorder_writes_both_views_side_by_side(tmp_path: Path, suffix: str) -> None:
    import cv2
    import imageio.v3 as iio

    from runtime.embodied import Recorder

    out = tmp_path / f"run{suffix}"
    recorder = Recorder(out, fps=10.0, scale=2)
    world = _Frames()
    for k in range(5):
        world.simulated_time_s = 0.1 * k
        recorder(world)  # type: ignore[arg-type]
    recorder.close()
    assert recorder.frames == 5 and out.stat().st_size > 0
    if suffix == ".gif":
        frames = iio.imread(out, index=None)
        assert frames.shape[:3] == (5, 48, 128)
        first = frames[0]
    else:
        video = cv2.VideoCapture(str(out))
        ok, bgr = video.read()
        assert ok and bgr.shape[:2] == (48, 128)
        count = 1 + sum(1 for _ in iter(lambda: video.read()[0], False))
        assert count == 5
        first = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    assert first[24, 2, 0] > 200 and first[24, 2, 2] < 60  # red stays red
    assert abs(int(first[24, 40, 1]) - 60) < 20 and abs(int(first[24, 100, 1]) - 200) < 20


def test_the_recorder_refuses_an_unwritable_path_before_the_run(tmp_path: Path) -> None:
    from runtime.embodied import Recorder
    from runtime.worlds import WorldUnavailable

    with pytest.raises(WorldUnavailable, match="cannot write"):
        Recorder(tmp_path / "missing" / "run.mp4")
