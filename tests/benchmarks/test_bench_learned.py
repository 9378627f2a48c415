"""benchmarks/bench_learned.py: moved and perturbed starts, extra distractors, the table, bad input."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def bench() -> ModuleType:
    spec = importlib.util.spec_from_file_location("bench_learned", ROOT / "benchmarks" / "bench_learned.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up while the class is built
    spec.loader.exec_module(module)
    return module


@pytest.mark.sim
def test_a_moved_reference_stays_within_20_cm_reachable_and_clear(bench: ModuleType) -> None:
    world = bench._world("soup_cheese", 0)
    moved = 0
    for seed in range(4):
        world.reset(seed)
        before = world.object_pose("alphabet_soup_1")[:2, 3].copy()
        ok = bench.move_reference(world, "alphabet_soup_1", np.random.default_rng(seed))
        after = world.object_pose("alphabet_soup_1")[:2, 3]
        d = float(np.linalg.norm(after - before))
        assert d <= bench.MOVE_MAX_M + 0.01
        if not ok:
            assert d < 0.005
            continue
        moved += 1
        assert bench.REACH_M[0] - 0.01 <= float(np.linalg.norm(after)) <= bench.REACH_M[1] + 0.01
        assert world.evaluate("settled", ["alphabet_soup_1"])
        lo, hi = world.object_aabb("alphabet_soup_1")
        for other in world.object_names():
            if other == "alphabet_soup_1" or world.object_aabb(other)[1][2] < -0.1:
                continue
            olo, ohi = world.object_aabb(other)
            assert not (np.all(lo[:2] < ohi[:2]) and np.all(olo[:2] < hi[:2])), other
    assert moved >= 2


@pytest.mark.sim
def test_extra_distractors_are_laid_out(bench: ModuleType) -> None:
    plain, crowded = bench._world("stove_moka", 0), None
    counts = []
    for seed in range(3):
        plain.reset(seed)
        counts.append(len(plain.distractor_names()))
    crowded = bench._world("stove_moka", 3)  # closes the plain one
    more = []
    for seed in range(3):
        crowded.reset(seed)
        more.append(len(crowded.distractor_names()))
    assert min(more) >= min(counts) + 1 and max(more) > max(counts)
    assert bench.has_distractors("stove_moka") and not bench.has_distractors("kitchen_org")


def test_the_table_reports_each_condition_and_the_mean_skill_success(bench: ModuleType) -> None:
    u = bench.Unit("S1", "canonical", "p", 2, 0, 3)
    a = bench.Tally(u, successes=2, ran=2)
    b = bench.Tally(bench.Unit("S2", "canonical", "p", 2, 0, 3), successes=0, ran=2)
    c = bench.Tally(bench.Unit("S1", "moved", "p", 2, 0, 3), successes=1, ran=2)
    text = bench.table([a, b, c], {"S1": "pick", "S2": "place"}, ["canonical", "moved"])
    assert "| S1 | pick | 2/2 | 1/2 |" in text and "| S2 | place | 0/2 | n/a |" in text
    assert "| | **mean skill success** | 0.50 | 0.50 |" in text
    assert "0.80 | 0.75" in text


def test_paired_counts_compare_the_same_skill_and_seed(bench: ModuleType) -> None:
    a = bench.Tally(bench.Unit("S1", "canonical", "p", 3, 0, 3), per_seed={0: True, 1: True, 2: False})
    b = bench.Tally(bench.Unit("S1", "moved", "p", 3, 0, 3), per_seed={0: True, 1: False, 2: True})
    c = bench.Tally(bench.Unit("S2", "moved", "p", 3, 0, 3), per_seed={0: False})
    assert bench.paired([a, b, c], "canonical", "moved") == (1, 1, 1)
    assert bench.paired([a, b, c], "canonical", "unmasked") is None


def test_bad_arguments_are_refused(bench: ModuleType, capsys: pytest.CaptureFixture[str]) -> None:
    assert bench.main(["--policy", "embedded", "--skills", "S99"]) == 2
    assert "unknown S99" in capsys.readouterr().err
    assert bench.main(["--policy", "embedded", "--conditions", "sideways"]) == 2
    assert bench.main(["--policy", "no-such-policy://x"]) == 2
    assert "--policy no-such-policy://x" in capsys.readouterr().err


@pytest.mark.sim
def test_a_perturbed_start_is_2_cm_and_5_degrees_off_the_canonical_one_and_the_same_for_every_policy(
    bench: ModuleType, monkeypatch: pytest.MonkeyPatch
) -> None:
    import runtime.interaction.trials as trials
    from runtime.geometry import log_so3

    starts: dict[tuple[str, str], list[np.ndarray]] = {}
    key: list[tuple[str, str]] = []

    def record_start(world: object, *args: object, **kwargs: object) -> None:
        starts.setdefault(key[-1], []).append(world.ee_pose())  # type: ignore[attr-defined]

    monkeypatch.setattr(trials, "execute", record_start)  # the start pose is all this test needs
    for policy in ("embedded", "embedded:noisy-80"):
        for condition in ("canonical", "perturbed"):
            key.append((policy, condition))
            bench.run_unit(bench.Unit("S1", condition, policy, 3, 40, 0))
    for policy in ("embedded", "embedded:noisy-80"):
        assert len(starts[policy, "canonical"]) == len(starts[policy, "perturbed"]) == 3
        for T0, T1 in zip(starts[policy, "canonical"], starts[policy, "perturbed"], strict=True):
            # The start is reached by IK to within 3 mm and 0.02 rad of the asked pose.
            assert 0.014 <= float(np.linalg.norm(T1[:3, 3] - T0[:3, 3])) <= 0.026
            angle = float(np.linalg.norm(log_so3(T1[:3, :3] @ T0[:3, :3].T)))
            assert abs(angle - np.deg2rad(5.0)) <= 0.045
    for Ta, Tb in zip(starts["embedded", "perturbed"], starts["embedded:noisy-80", "perturbed"], strict=True):
        assert float(np.linalg.norm(Ta[:3, 3] - Tb[:3, 3])) <= 0.006
    offsets = [
        T1[:3, 3] - T0[:3, 3]
        for T0, T1 in zip(starts["embedded", "canonical"], starts["embedded", "perturbed"], strict=True)
    ]
    assert float(np.linalg.norm(offsets[0] - offsets[1])) > 0.005  # each trial's seed draws its own
