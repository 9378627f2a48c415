"""Evaluate a skill policy (the learned one) on the catalogue's atomic skills: spatial robustness, start
perturbation and masking.

Every trial starts at the skill's canonical approach pose (as a reach at deployment does), or in the
``perturbed`` condition near it, in a layout drawn by its seed, and the skill's success checks judge it.
The conditions:

* ``canonical``: the scene's own layout and random distractors, masked wrist image;
* ``perturbed``: as canonical, the start ``T_approach · exp(ξ^)`` with |v| = 2 cm and |ω| = 5° in a
  random direction drawn from the trial's seed (:class:`runtime.interaction.trials.Perturbation`, the
  perturbed start of ``bench_skills.py``), masked (the paper's perturbation ablation's noisy start);
* ``moved``: the skill's reference object moved first by up to 20 cm (uniform over the disc; kept on
  the table within the arm's reach and clear of every other object), masked (the paper's spatial
  test: 0.80 → 0.75 over its 22 skills);
* ``unmasked``: as canonical, the wrist image not masked;
* ``extra`` / ``extra-unmasked``: ``--extra`` more random distractors than the scene's own, in any
  region of the layout (the task objects' too, wherever they fit), masked / not masked (scenes
  without distractors have no distractor categories: their skills are left out).

    .venv/bin/python benchmarks/bench_learned.py --policy learned --trials 5 --seed 5000 --jobs 2
    .venv/bin/python benchmarks/bench_learned.py --policy embedded:noisy-80 --trials 2 --skills S1,S2

Seeds: trial ``k`` of a skill uses layout seed ``--seed + k`` in every condition (paired trials), and
its perturbed start is drawn from that seed too, so two policies run on the same ``--seed`` see the
same perturbed starts. The demonstrations of ``lilo collect`` use seeds from 100000 up, so every seed
below is a layout the policy never saw in training; report figures on seeds not used while developing.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import sys
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numpy as np

CONDITIONS = ("canonical", "perturbed", "moved", "unmasked", "extra", "extra-unmasked")
MOVE_MAX_M = 0.20
REACH_M = (0.40, 0.75)
"""Radial distances from the robot base (m) an object may be moved to (the arm's comfortable reach)."""
CLEARANCE_M = 0.01
PAPER = {"canonical": 0.80, "moved": 0.75}


@dataclass(frozen=True)
class Unit:
    """One batch of trials: a skill in one condition."""

    skill: str
    condition: str
    policy: str
    trials: int
    seed: int
    extra: int


@dataclass
class Tally:
    """The outcome of one batch."""

    unit: Unit
    successes: int = 0
    ran: int = 0
    failures: Counter[str] = field(default_factory=Counter)
    not_moved: int = 0
    wall_s: float = 0.0
    per_seed: dict[int, bool] = field(default_factory=dict)


_WORLD: dict[tuple[str, int], Any] = {}
_CASES: dict[str, Any] = {}


def _world(scene: str, extra: int) -> Any:
    """The worker's world of a scene, with ``extra`` more distractors; one at a time."""
    from lilo_dsl.worlds import shipped_scene
    from lilo_dsl.yamlio import read_yaml
    from runtime.sim import SimWorld
    from runtime.sim.world import scene_from

    key = (scene, extra)
    if key not in _WORLD:
        for old in _WORLD.values():
            old.close()
        _WORLD.clear()
        path = shipped_scene(scene)
        doc = read_yaml(path)
        manifest = scene_from(doc)
        if extra and manifest.layout is not None:
            d = manifest.layout.distractors
            # Every region of the layout takes them (the distractor regions alone are full with a few).
            more = d.model_copy(
                update={
                    "count": (d.count[0] + extra, d.count[1] + extra),
                    "regions": tuple(manifest.layout.regions),
                }
            )
            layout = manifest.layout.model_copy(update={"distractors": more})
            manifest = manifest.model_copy(update={"layout": layout})
        _WORLD[key] = SimWorld(manifest, file=str(path), doc=doc)
    return _WORLD[key]


def has_distractors(scene: str) -> bool:
    """Whether a shipped scene's layout has random distractors (and so regions to put more in)."""
    from lilo_dsl.worlds import shipped_scene
    from lilo_dsl.yamlio import read_yaml
    from runtime.sim.world import scene_from

    manifest = scene_from(read_yaml(shipped_scene(scene)))
    return manifest.layout is not None and bool(manifest.layout.distractors.regions)


def _movable(world: Any, name: str) -> str:
    """The body to move for ``name``: itself, or for a drawer the cabinet it slides in."""
    e = world.entity(name)
    if e.link < 0:
        return str(name)
    for other in world.object_names():
        o = world.entity(other)
        if o.body_id == e.body_id and o.link < 0:
            return str(other)
    raise ValueError(f"`{name}` moves on a joint of no named body")


def move_reference(world: Any, name: str, rng: np.random.Generator, tries: int = 60) -> bool:
    """Move ``name`` (its cabinet, for a drawer) by up to :data:`MOVE_MAX_M` in the table plane.

    The new place keeps the object's footprint clear of every other object's by :data:`CLEARANCE_M`
    and its centre within :data:`REACH_M` of the robot base; the world then settles. Whether a place
    was found in ``tries`` draws (else nothing moved).
    """
    target = _movable(world, name)
    T0 = world.object_pose(target)
    lo0, hi0 = world.object_aabb(target)
    others = []
    for other in world.object_names():
        if other == target or world.entity(other).body_id == world.entity(target).body_id:
            continue
        lo, hi = world.object_aabb(other)
        if hi[2] > -0.1:  # parked spares lie under the table
            others.append((lo[:2] - CLEARANCE_M, hi[:2] + CLEARANCE_M))
    for _ in range(tries):
        r = MOVE_MAX_M * np.sqrt(rng.uniform())
        a = rng.uniform(0.0, 2.0 * np.pi)
        d = np.array([r * np.cos(a), r * np.sin(a)])
        centre = T0[:2, 3] + d
        if not REACH_M[0] <= float(np.linalg.norm(centre)) <= REACH_M[1]:
            continue
        lo, hi = lo0[:2] + d, hi0[:2] + d
        if any(np.all(lo < o_hi) and np.all(o_lo < hi) for o_lo, o_hi in others):
            continue
        T = T0.copy()
        T[:2, 3] += d
        world.set_object_pose(target, T)
        world.settle(1.0)
        for n in world.object_names():
            world.mark(n)
        return True
    return False


def run_unit(unit: Unit) -> Tally:
    """Run one batch of trials in this process."""
    from runtime.embodied.policies import make_policy
    from runtime.interaction.trials import Perturbation, load_cases, run_trial
    from runtime.sim.layout import LayoutError

    if not _CASES:
        _CASES.update({c.id: c for c in load_cases()})
    case = _CASES[unit.skill]
    extra = unit.extra if unit.condition.startswith("extra") else 0
    world = _world(case.scene, extra)
    tally = Tally(unit)
    start = time.perf_counter()
    for k in range(unit.trials):
        seed = unit.seed + k
        policy, needs_render = make_policy(unit.policy, seed)
        moved: list[bool] = []

        def prepare(w: Any, seed: int = seed, moved: list[bool] = moved) -> None:
            moved.append(move_reference(w, case.step.reference, np.random.default_rng([seed, 20])))

        try:
            outcome = run_trial(
                world,
                case,
                policy,
                seed=seed,
                render=needs_render,
                masking=not unit.condition.endswith("unmasked"),
                perturbation=Perturbation() if unit.condition == "perturbed" else None,
                prepare=prepare if unit.condition == "moved" else None,
            )
        except LayoutError as e:
            tally.failures[f"layout: {e}"[:80]] += 1
            continue
        finally:
            close = getattr(policy, "close", None)
            if callable(close):
                close()
        tally.not_moved += bool(moved) and not moved[-1]
        tally.ran += 1
        tally.successes += outcome.success
        tally.per_seed[seed] = outcome.success
        if outcome.failed is not None:
            tally.failures[outcome.failed] += 1
    tally.wall_s = time.perf_counter() - start
    return tally


def _mean_rate(ts: list[Tally]) -> float:
    """The mean over skills of each skill's success rate (the paper's average skill success)."""
    rates = [t.successes / t.ran for t in ts if t.ran]
    return float(np.mean(rates)) if rates else float("nan")


def table(tallies: list[Tally], titles: dict[str, str], conditions: list[str]) -> str:
    """The per-skill success table with each condition's mean skill success."""
    by = {(t.unit.skill, t.unit.condition): t for t in tallies}
    lines = ["| id | skill | " + " | ".join(conditions) + " |", "|---|---|" + "---|" * len(conditions)]
    for sid, title in titles.items():
        cells = []
        for c in conditions:
            t = by.get((sid, c))
            cells.append("n/a" if t is None else f"{t.successes}/{t.ran}")
        lines.append(f"| {sid} | {title} | " + " | ".join(cells) + " |")
    means = [_mean_rate([t for t in tallies if t.unit.condition == c]) for c in conditions]
    lines.append("| | **mean skill success** | " + " | ".join(f"{m:.2f}" for m in means) + " |")
    paper = [f"{PAPER[c]:.2f}" if c in PAPER else "" for c in conditions]
    lines.append("| | paper (OpenVLA-OFT, 22 skills) | " + " | ".join(paper) + " |")
    return "\n".join(lines)


PAIRS = (
    ("canonical", "perturbed"),
    ("canonical", "moved"),
    ("canonical", "unmasked"),
    ("extra", "extra-unmasked"),
)


def paired(tallies: list[Tally], a: str, b: str) -> tuple[int, int, int] | None:
    """Over the trials both conditions ran (same skill and seed): how many succeeded in ``a`` only, in
    ``b`` only, and in both; None when no trial pairs up."""
    by = {(t.unit.skill, t.unit.condition): t for t in tallies}
    only_a = only_b = both = 0
    seen = False
    for (skill, cond), t in by.items():
        other = by.get((skill, b))
        if cond != a or other is None:
            continue
        for seed, ok in t.per_seed.items():
            if seed in other.per_seed:
                seen = True
                only_a += ok and not other.per_seed[seed]
                only_b += other.per_seed[seed] and not ok
                both += ok and other.per_seed[seed]
    return (only_a, only_b, both) if seen else None


def _run_all(units: list[Unit], jobs: int) -> list[Tally]:
    if jobs <= 1:
        return [run_unit(u) for u in units]
    # Spawned, not forked: the parent has loaded torch (checking --policy), and a forked child of a
    # process with torch's thread pools started can hang in its first forward pass.
    with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
        return list(pool.map(run_unit, units))


def main(argv: list[str] | None = None) -> int:
    """Run the evaluation and print its table; exit 0 (2 on bad arguments)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policy", default="learned", help="skill policy, as `lilo run --policy` (learned)")
    parser.add_argument("--trials", type=int, default=5, help="trials per skill and condition (default 5)")
    parser.add_argument("--skills", default="", help="comma-separated skill ids (default: all)")
    parser.add_argument(
        "--conditions", default=",".join(CONDITIONS), help=f"comma-separated, of {', '.join(CONDITIONS)}"
    )
    parser.add_argument("--extra", type=int, default=3, help="distractors added in the extra conditions (3)")
    parser.add_argument("--seed", type=int, default=5000, help="first layout seed (default 5000)")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--json", help="write the raw tallies to this file")
    args = parser.parse_args(argv)

    from lilo_dsl.errors import LiloError
    from runtime.embodied.policies import make_policy
    from runtime.interaction.trials import load_cases

    cases = {c.id: c for c in load_cases()}
    wanted = [s for s in args.skills.split(",") if s] or list(cases)
    conditions = [c for c in args.conditions.split(",") if c]
    bad = [s for s in wanted if s not in cases] + [c for c in conditions if c not in CONDITIONS]
    if bad or args.trials < 1 or args.jobs < 1 or not 0 <= args.seed < 100_000:
        why = f"unknown {', '.join(bad)}" if bad else "--trials, --jobs >= 1; 0 <= --seed < 100000"
        print(f"bench_learned: {why}", file=sys.stderr)
        return 2
    try:
        close = getattr(make_policy(args.policy, 0)[0], "close", None)
    except LiloError as e:
        print(f"bench_learned: --policy {args.policy}: {e}", file=sys.stderr)
        return 2
    if callable(close):
        close()
    crowded = {s: has_distractors(cases[s].scene) for s in wanted}
    units = [
        Unit(s, c, args.policy, args.trials, args.seed, args.extra)
        for s in wanted
        for c in conditions
        if not (c.startswith("extra") and not crowded[s])
    ]
    start = time.perf_counter()
    tallies = _run_all(units, args.jobs)
    wall = time.perf_counter() - start
    titles = {s: cases[s].title for s in wanted}
    print(f"policy `{args.policy}`, {args.trials} trials per skill and condition, seeds {args.seed}…")
    print()
    print(table(tallies, titles, conditions))
    not_moved = sum(t.not_moved for t in tallies)
    if "moved" in conditions:
        print(f"\nmoved: {not_moved} trials found no free place within {MOVE_MAX_M:.2f} m and ran unmoved")
    for a, b in PAIRS:
        counts = paired(tallies, a, b)
        if counts is not None:
            print(
                f"paired {a} vs {b}: {counts[0]} succeeded only {a}, {counts[1]} only {b}, {counts[2]} both"
            )
    print(f"{sum(t.ran for t in tallies)} trials in {wall:.0f} s with {args.jobs} jobs")
    for c in conditions:
        fails = Counter[str]()
        for t in tallies:
            if t.unit.condition == c:
                fails.update(t.failures)
        if fails:
            print(f"  {c} failures: " + "; ".join(f"{k} ×{v}" for k, v in fails.most_common(4)))
    if args.json:
        raw = [
            {
                "skill": t.unit.skill,
                "condition": t.unit.condition,
                "policy": t.unit.policy,
                "trials": t.unit.trials,
                "ran": t.ran,
                "successes": t.successes,
                "failures": dict(t.failures),
                "not_moved": t.not_moved,
                "seed": t.unit.seed,
                "success_by_seed": {str(k): v for k, v in t.per_seed.items()},
                "wall_s": round(t.wall_s, 1),
                "command": "benchmarks/bench_learned.py " + " ".join(sys.argv[1:] if argv is None else argv),
            }
            for t in tallies
        ]
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(raw, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
