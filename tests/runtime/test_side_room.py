"""Release spots beside a target (:func:`free_side_spots`, :meth:`ReleaseSpots._beside`): the search
covers the whole band where ``right_of``/``left_of`` holds, keeps off the table's edge and off what stands
there, and where it finds nothing the release does not come down on something taller than the fingertips."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from runtime.embodied import sim_backend
from runtime.geometry import yaw_matrix
from runtime.sim.models import model

TASKS = Path(__file__).resolve().parents[2] / "tasks"


def _side_room_oracle(
    nominal: np.ndarray,
    b: tuple[np.ndarray, np.ndarray],
    side: float,
    half: np.ndarray,
    offset: np.ndarray,
    parts: list[Any],
    obstacles: list[Any],
    table: tuple[np.ndarray, np.ndarray],
    bottom: float,
) -> tuple[float, np.ndarray]:
    """The most room (held alone) of any footprint centre on a 2 mm grid over the whole band where
    ``right_of``/``left_of`` holds (the held origin from SIDE_MARGIN_M beyond b's edge out), on the
    table, from SIDE_REACH_M's near end out to its far end or the nominal point's distance from the base,
    and where that is."""
    from runtime.embodied.side_spots import SIDE_MARGIN_M, SIDE_REACH_M, footprint_on_table, side_clearances
    from runtime.sim.predicates import SIDE_ALONG_SLACK_M, SIDE_BAND_M

    centre, bh = (b[0] + b[1]) / 2.0, (b[1] - b[0]) / 2.0
    beyond = np.arange(SIDE_MARGIN_M, SIDE_BAND_M + half[1] - SIDE_MARGIN_M + 1e-9, 0.002)
    reach_x = bh[0] + SIDE_ALONG_SLACK_M - SIDE_MARGIN_M
    xs = np.arange(-reach_x, reach_x + 1e-9, 0.002)
    origins = np.array([[centre[0] + x, centre[1] + side * (bh[1] + y)] for x in xs for y in beyond])
    spots = origins - offset
    radius = np.hypot(spots[:, 0], spots[:, 1])
    out_to = max(SIDE_REACH_M[1], float(np.hypot(*nominal)))
    ok = (radius >= SIDE_REACH_M[0] + 0.002) & (radius < out_to - 0.002)
    ok &= np.array([footprint_on_table(s, half, *table) for s in spots])
    room = np.where(ok, side_clearances(spots, parts[:1], obstacles, bottom), -np.inf)
    k = int(np.argmax(room))
    return float(room[k]), spots[k]


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_beside_a_plate_near_the_tables_edge_the_search_covers_the_whole_band_where_the_check_holds(
    side: float,
) -> None:
    # cooking_prep's plates stand 9-10 cm from the table's side edges, and a place beside one out toward
    # the edge found no spot and failed (generated G29, G47, G65, G78): the band's rows started with the
    # held footprint's near side beyond the plate's edge, where the check takes the held object's middle
    # anywhere from that edge out (a moka pot, its origin 1.6 cm from its footprint's centre, had room
    # only with its footprint over the plate's side), and round bodies counted as their boxes, whose
    # corners left no room on the diagonal. Over plate positions and held objects (a bowl, a can, a
    # moka pot): every spot the search returns satisfies side_of, lies on the table, keeps TIGHT_ROOM_M
    # from everything and lies within SIDE_REACH_M or nearer the base than the nominal point; where a
    # scan of the whole band
    # finds room with a few millimetres to spare, the search finds a spot; where it finds none, none.
    from runtime.embodied.side_spots import (
        SIDE_REACH_M,
        TIGHT_ROOM_M,
        body_disc,
        footprint_on_table,
        free_side_spots,
        release_parts,
        side_clearances,
    )
    from runtime.sim.predicates import side_of

    table = (np.array([0.15, -0.65]), np.array([1.05, 0.65]))
    plate_m, bottom = model("plate"), 0.015
    helds = {  # half extents, origin from the footprint's centre, the model the disc comes from
        "black_bowl": (np.array([0.071, 0.071]), np.zeros(2)),
        "alphabet_soup": (np.array([0.033, 0.033]), np.zeros(2)),
        "moka_pot": (np.array([0.039, 0.037]), np.array([0.002, -0.016 * side])),
    }
    found_some, none_some, problems = 0, 0, []
    for name, (half, offset) in helds.items():
        for px in (0.42, 0.50, 0.58):
            for edge in (0.07, 0.085, 0.10, 0.12, 0.16):  # the plate's rim to the table's side edge
                py = side * (0.65 - edge - 0.093)
                plate_disc = body_disc(plate_m, yaw_matrix(px, py, 0.0, 0.0))
                assert plate_disc is not None
                b = (np.array([px - 0.093, py - 0.093]), np.array([px + 0.093, py + 0.093]))
                obstacles: list[Any] = [(b[0], b[1], 0.02, plate_disc)]
                held_disc = body_disc(model(name), np.eye(4))
                assert held_disc is not None
                disc = (offset, held_disc[1]) if name != "moka_pot" else None
                parts = release_parts(half, np.zeros(2), 0.06, 0.09, np.array([1.0, 0.0]), disc)
                nominal = np.array([px, py + side * (0.093 + half[1] + 0.005)]) - offset
                args = (nominal, b[0], b[1], side, half, obstacles, *table, offset, 4, parts, bottom)
                spots = free_side_spots(*args)
                best, where = _side_room_oracle(
                    nominal, b, side, half, offset, parts, obstacles, table, bottom
                )
                case = (name, px, edge, best, where, spots)
                if best >= TIGHT_ROOM_M + 0.006:
                    found_some += 1
                    if not spots:
                        problems.append(("room missed", case))
                if best < TIGHT_ROOM_M - 0.001:
                    none_some += 1
                    if spots:
                        problems.append(("no room, yet a spot", case))
                for xy in spots:
                    room = float(side_clearances(xy[None], parts[:1], obstacles, bottom)[0])
                    origin = xy + offset
                    r = float(np.hypot(*xy))
                    ok = footprint_on_table(xy, half, *table) and room >= TIGHT_ROOM_M - 1e-9
                    ok &= side_of(origin, np.r_[b[0], 0.0], np.r_[b[1], 0.02], side, float(half[1]))
                    ok &= SIDE_REACH_M[0] <= r <= max(SIDE_REACH_M[1], float(np.hypot(*nominal)))
                    if not ok:
                        problems.append(("bad spot", xy, room, r, case))
    assert not problems, problems
    assert found_some >= 10 and none_some >= 3, (found_some, none_some)


@pytest.mark.sim
@pytest.mark.parametrize("relation", ["right_of", "left_of"])
def test_a_side_release_with_no_free_spot_fails_where_something_taller_than_the_fingertips_stands(
    relation: str,
) -> None:
    # With no spot of the band free, the release fell back to the nominal point even where another
    # object stood there: a mug let go right of a plate came to rest on the mug standing there, a
    # pudding box let go left of a plate knocked a moka pot over (generated teatime G18, G6). Now that
    # the search covers the whole band, a release onto something that reaches above the fingertips is
    # no release the step may make: empty, and no_room names what stands there. Where what stands there
    # is lower (a plate: the held mug comes down on or beside it, and the check may hold) or nothing
    # does, the nominal release is kept. Over target positions, yaws and the occupant's offsets (the
    # band's search stubbed out: none free). The occupants: a mug, or the other plate.
    import runtime.embodied.releases as releases
    from lilo_dsl.check import check_text

    program = f"scene two_mugs\npick(white_mug_1) -> place(white_mug_1, plate_1, relation={relation})\n"
    checked = check_text(program, base_dir=TASKS)
    assert checked.plan is not None, checked.diagnostics
    step = checked.plan.steps[1]
    backend, _timings, sim = sim_backend(TASKS / "scenes" / "two_mugs.yaml", seed=740)
    with sim:
        spots = backend.reacher.spots  # type: ignore[attr-defined]
        side = 1.0 if relation == "right_of" else -1.0
        box_half = np.array(model("plate").half_footprint_m)
        original = releases.free_side_spots
        releases.free_side_spots = lambda *a, **k: []  # type: ignore[assignment]
        sim.holding = lambda: "white_mug_1"  # type: ignore[method-assign]
        try:
            for px, py in [(0.74, -0.08), (0.70, 0.05), (0.66, 0.10 * -side)]:
                for yaw in (0.0, 0.1, -0.1):
                    for along, out in [(0.0, 0.0), (0.02, 0.01), (-0.03, 0.02)]:
                        sim.set_object_pose("plate_1", yaw_matrix(px, py, 0.0, yaw))
                        tcp = sim.ee_pose()[:3, 3]
                        # Held by its rim, as the mug's grasp holds it: the fingertips 6 cm over its bottom.
                        sim.set_object_pose("white_mug_1", yaw_matrix(tcp[0], tcp[1], tcp[2] - 0.07, 0.0))
                        parked = {"red_mug_1": (0.35, -side * 0.30), "plate_2": (0.40, -side * 0.10)}
                        others = [
                            n for n in sim.object_names() if n not in (*parked, "white_mug_1", "plate_1")
                        ]
                        away = {**parked, **{n: (0.25 + 0.1 * k, -side * 0.45) for k, n in enumerate(others)}}
                        for name, (x, y) in away.items():
                            sim.set_object_pose(name, yaw_matrix(x, y, 0.0, 0.0))
                        found = spots.candidates(step)
                        assert found == [None], (px, py, yaw, "nothing stands there", found, spots.no_room)
                        for name in parked:
                            half = float(model(sim.category(name)).half_footprint_m[1])
                            far = py + side * (box_half[1] + half + out)
                            sim.set_object_pose(name, yaw_matrix(px + along, far, 0.0, 0.0))
                            found = spots.candidates(step)
                            case = (name, px, py, yaw, along, out, found, spots.no_room)
                            if name == "red_mug_1":  # 9 cm tall, above the fingertips
                                assert found == [] and spots.no_room and name in spots.no_room, case
                            else:  # a plate, 1.8 cm: lower than the fingertips
                                assert found == [None], case
                            sim.set_object_pose(name, yaw_matrix(*parked[name], 0.0, 0.0))
        finally:
            releases.free_side_spots = original  # type: ignore[assignment]
