"""The embodied backend: the pybullet world, the Reaching Module and a skill policy composed into the
interpreter's :class:`~runtime.interpreter.protocols.Backend` (the ``sim`` world of ``lilo run``).

Per step the interpreter perceives (oracle poses), then :class:`PlannedReacher` plans and executes a
collision-free, timed reach to the approach pose, then :class:`PolicyExecutor` hands over to the skill
policy (masked wrist image, object-frame proprioception), then the world's predicates verify.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from lilo_dsl.plan import PlanStep
from lilo_dsl.scene import Scene

from .interpreter.protocols import Backend, FailureKind, FloatArray, Outcome, World, WorldError

if TYPE_CHECKING:
    from .interaction.policy import SkillPolicy
    from .reaching.reacher import Reacher
    from .sim.world import SimWorld

SKILL_STEP_BUDGET = 400
"""Control steps (20 Hz) a skill may take before it counts as failed: 20 s of robot time."""
ARRIVAL_TOLERANCE_M = 0.01
SPOT_GRID_M = 0.01
"""Spacing of the candidate release spots in a container's inner box."""
SPOT_GAP_M = 0.01
"""Least gap between a released object's footprint and an occupant's, or between spots worth packing."""
SPOT_WALL_M = 0.008
"""Least gap between a released object's footprint and the container's inner walls."""
OCCUPANT_SLACK_M = 0.02
"""An object counts as inside a container when its origin lies in the inner box grown by this (xy)."""
SPOT_PREFER_WORLD_XY_M = (0.45, 0.0)
"""Of a free-standing container's equally good release spots, the one nearest this point is taken: the
middle of the arm's comfortable reach in front of its base. A near basket then fills from its far end
and a far one from its near end; the end nearest the base would put a release over the table's near
edge, where the elbow folds and a missed release drops the object off the table. A drawer fills from
the end nearest the base instead: its other end lies under the cabinet."""
SETTLE_AFTER_RELEASE_S = 1.5
"""After a skill that lets an object go, the robot holds still up to this long (simulated) for it to come
to rest before the step is verified (a bowl rocks on a drawer floor for about a second)."""
BACK_OFFS = 2
"""How many times a reach that starts touching something backs 10 cm straight up and plans again."""
RELEASE_OFFSET_EXTRA = "release_offset_m"
"""The policy extra naming the release spot (the scripted policy's ``EXTRA_RELEASE_OFFSET``)."""


@dataclass
class Timings:
    """Where an episode's wall time went, in seconds."""

    reach_plan_s: float = 0.0
    reach_move_s: float = 0.0
    skill_s: float = 0.0
    policy_s: float = 0.0
    reaches: int = 0
    skills: int = 0

    def reset(self) -> None:
        """Start counting from zero (a new episode in a reused world)."""
        self.__init__()  # type: ignore[misc]

    def as_dict(self) -> dict[str, float]:
        """Rounded figures for traces and summaries."""
        return {k: round(float(v), 3) for k, v in self.__dict__.items()}


class SimWorldAdapter:
    """The interpreter's :class:`World` over a :class:`SimWorld` (oracle perception, as in the paper)."""

    def __init__(self, sim: SimWorld) -> None:
        self.sim = sim

    def reset(self, seed: int) -> None:
        """Lay the scene out anew for ``seed``, robot at home."""
        self.sim.reset(seed)

    def perceive(self, name: str) -> FloatArray | Outcome:
        """The ground-truth pose of ``name``; an object that fell off the table is not perceived."""
        T = self.sim.object_pose(name)
        if not np.all(np.isfinite(T)) or T[2, 3] < -0.5:
            return Outcome.fail(FailureKind.NOT_PERCEIVED, f"`{name}` is not in view (it left the table)")
        return T

    def holding(self) -> str | None:
        """The object between the fingers, lifted off its support."""
        return self.sim.holding()

    def release(self) -> None:
        """Open the gripper and retreat."""
        self.sim.release()

    def mark(self, name: str) -> None:
        """Remember ``name``'s height before the skill."""
        self.sim.mark(name)

    def rise_m(self, name: str) -> float:
        """Height of ``name`` above its mark."""
        return self.sim.rise_m(name)

    def evaluate(self, predicate: str, args: Sequence[str]) -> bool:
        """LIBERO-style geometric predicates on the simulated state."""
        return self.sim.evaluate(predicate, args)


def aligned_half_extents(R_c_o: FloatArray, half_footprint_m: Sequence[float]) -> FloatArray:
    """Half extents (2,) along a container's x and y of a footprint turned by ``R_c_o`` (3, 3)."""
    out: FloatArray = np.abs(R_c_o[:2, :2]) @ np.asarray(half_footprint_m, dtype=np.float64)
    return out


def free_release_spot(
    inner_lo_m: FloatArray,
    inner_hi_m: FloatArray,
    held_half_m: FloatArray,
    occupants: Sequence[tuple[FloatArray, FloatArray]],
    prefer_xy_m: FloatArray | None = None,
) -> FloatArray:
    """Where in a container to let an object go: a spot (3,) in the container frame, z = 0.

    Candidates are a grid (symmetric about the middle, reaching the bounds) over the part of the
    inner box where the held footprint keeps :data:`SPOT_WALL_M` from the walls. A candidate is free
    when its footprint keeps :data:`SPOT_GAP_M` from every occupant's (axis-aligned rectangles in the
    container frame). Of the free ones, the spot nearest the walls along every axis with room for
    another object of this size, and nearest the middle along the others, is taken: a container fills
    from its ends and a lone large object goes in the middle (ties: the spot nearest
    ``prefer_xy_m``). When none is free, the spot farthest from the occupants.

    Args:
        inner_lo_m: (3,) the inner box's lower corner in the container frame.
        inner_hi_m: (3,) its upper corner.
        held_half_m: (2,) the held object's half extents along the container's x and y.
        occupants: (centre (2,), half extents (2,)) of every object already inside, container frame.
        prefer_xy_m: (2,) a point in the container frame that breaks ties (:data:`SPOT_PREFER_WORLD_XY_M`).
    """
    lo, hi = np.asarray(inner_lo_m, dtype=np.float64)[:2], np.asarray(inner_hi_m, dtype=np.float64)[:2]
    mid = (lo + hi) / 2.0
    a = np.minimum(lo + held_half_m + SPOT_WALL_M, mid)
    b = np.maximum(hi - held_half_m - SPOT_WALL_M, mid)
    axes = []
    for k in (0, 1):
        n = int((b[k] - mid[k]) // SPOT_GRID_M)
        axes.append(np.unique(np.r_[mid[k] + SPOT_GRID_M * np.arange(-n, n + 1), a[k], b[k]]))
    xx, yy = np.meshgrid(axes[0], axes[1], indexing="ij")
    spots = np.stack([xx.ravel(), yy.ravel()], axis=1)
    clearance = np.full(len(spots), np.inf)
    for centre, half in occupants:
        apart = np.abs(spots - centre) - (held_half_m + half)
        clearance = np.minimum(clearance, apart.max(axis=1))
    room = (b - a) >= 2.0 * held_half_m + SPOT_GAP_M
    span = np.maximum((b - a) / 2.0, 1e-9)
    toward_walls = np.abs(spots - mid) / span
    score = np.where(room, toward_walls, -toward_walls).sum(axis=1)
    toward = mid if prefer_xy_m is None else np.asarray(prefer_xy_m, dtype=np.float64)
    score = score - 1e-6 * np.linalg.norm(spots - toward, axis=1)
    free = clearance >= SPOT_GAP_M
    best = int(np.argmax(np.where(free, score, -np.inf))) if free.any() else int(np.argmax(clearance))
    return np.array([spots[best, 0], spots[best, 1], 0.0])


class ReleaseSpots:
    """Chooses where a ``place ... in`` lets go, from the oracle poses of what the container holds.

    The reacher asks first (it shifts the approach pose over the spot); the executor then takes the
    same spot for the step and hands it to the policy as ``extras["release_offset_m"]``.
    """

    def __init__(self, sim: SimWorld) -> None:
        self.sim = sim
        self._last: tuple[int, FloatArray | None] | None = None

    def plan(self, step: PlanStep, R_world_ee_at_release: FloatArray | None = None) -> FloatArray | None:
        """The release spot (3,) for ``step`` in its reference's frame; None where none applies.

        Args:
            step: the plan step (a ``place`` with relation ``in`` into a container gets a spot).
            R_world_ee_at_release: (3, 3) the gripper orientation the release will have, to turn the held
                object's footprint; None takes the gripper as it is now.
        """
        spot = self._compute(step, R_world_ee_at_release)
        self._last = (step.index, spot)
        return spot

    def take(self, step: PlanStep) -> FloatArray | None:
        """The spot planned for ``step`` by the reach before it, else one planned now."""
        if self._last is not None and self._last[0] == step.index:
            return self._last[1]
        return self.plan(step)

    def _compute(self, step: PlanStep, R_world_ee_at_release: FloatArray | None) -> FloatArray | None:
        sim, container, held = self.sim, step.reference, self.sim.holding()
        if step.skill != "place" or step.params.get("relation") != "in" or container is None or held is None:
            return None
        holder = sim.entity(container)
        box = holder.model.inner_box_m
        if box is None:
            return None
        lo, hi = np.asarray(box[0]), np.asarray(box[1])
        # A drawer offers only the part pulled out of its cabinet; objects anywhere in it are occupants.
        sliding = holder.link >= 0
        spot_box = holder.model.open_inner_box(sim.joint_state(container)) if sliding else box
        assert spot_box is not None
        T_c_world = np.linalg.inv(sim.object_pose(container))
        T_world_ee = sim.ee_pose()
        R_ee_held = T_world_ee[:3, :3].T @ sim.object_pose(held)[:3, :3]
        R_world_ee = T_world_ee[:3, :3] if R_world_ee_at_release is None else R_world_ee_at_release
        held_half = aligned_half_extents(
            T_c_world[:3, :3] @ R_world_ee @ R_ee_held, sim.entity(held).model.half_footprint_m
        )
        occupants: list[tuple[FloatArray, FloatArray]] = []
        for name in sim.object_names():
            entity = sim.entity(name)
            if name in (container, held) or entity.link >= 0 or entity.model.mass_kg == 0.0:
                continue
            T_c_o = T_c_world @ sim.object_pose(name)
            p = T_c_o[:3, 3]
            inside_xy = np.all(p[:2] >= lo[:2] - OCCUPANT_SLACK_M) and np.all(
                p[:2] <= hi[:2] + OCCUPANT_SLACK_M
            )
            if inside_xy and lo[2] - 0.03 <= p[2] <= hi[2] + 0.05:
                occupants.append(
                    (p[:2].copy(), aligned_half_extents(T_c_o[:3, :3], entity.model.half_footprint_m))
                )
        toward = (0.0, 0.0) if sliding else SPOT_PREFER_WORLD_XY_M
        prefer = T_c_world @ np.array([*toward, 0.0, 1.0])
        return free_release_spot(
            np.asarray(spot_box[0]),
            np.asarray(spot_box[1]),
            held_half,
            occupants,
            prefer[:2].astype(np.float64),
        )


class PlannedReacher:
    """Reaching Module: IK → direct segment or RRT-Connect → TOPP-RA/ruckig, executed in the world."""

    def __init__(
        self, sim: SimWorld, reacher: Reacher, timings: Timings, spots: ReleaseSpots | None = None
    ) -> None:
        self.sim = sim
        self.reacher = reacher
        self.timings = timings
        self.spots = spots or ReleaseSpots(sim)

    def reach(self, world: World, T_world_obj: FloatArray, step: PlanStep) -> Outcome:
        """Plan from the current configuration to the step's approach pose and track the trajectory.

        A ``place ... in`` a container that already holds something approaches over a free spot in it.
        """
        from .reaching.approach import approach_pose
        from .reaching.reacher import ReachFailure

        T_world_target = approach_pose(T_world_obj, step.approach_offset_m)
        spot = self.spots.plan(step, T_world_target[:3, :3])
        if spot is not None:
            T_world_target = approach_pose(T_world_obj, tuple(np.asarray(step.approach_offset_m) + spot))
        t0 = time.perf_counter()
        if self.sim.holding() is None and self.sim.finger_contacts():
            # A failed grasp can leave the object against (or wedged between) the open fingers: lift
            # straight off it first, or the reach drags it along (off the table, at worst).
            self.sim.release()
        result = self.reacher.reach(self.sim.joint_positions(), T_world_target, held=self.sim.holding())
        for _ in range(BACK_OFFS):
            if result.ok or self.sim.holding() is not None or not self._in_contact():
                break
            # A failed grasp or place can leave the fingers touching the object: back straight off
            # (again, while something still touches), and plan again.
            self.sim.release()
            result = self.reacher.reach(self.sim.joint_positions(), T_world_target, held=None)
        self.timings.reach_plan_s += time.perf_counter() - t0
        self.timings.reaches += 1
        if not result.ok or result.trajectory is None:
            kind = {
                ReachFailure.UNREACHABLE: FailureKind.UNREACHABLE,
                ReachFailure.TIMED_OUT: FailureKind.TIMED_OUT,
            }.get(result.failure or ReachFailure.NO_PATH, FailureKind.NO_PATH)
            return Outcome.fail(kind, result.message, "reach")
        t1 = time.perf_counter()
        traj = result.trajectory
        if len(traj.t_s) > 1:
            self.sim.execute_joint_trajectory(traj.t_s, traj.q_rad)
        self.timings.reach_move_s += time.perf_counter() - t1
        error = float(np.linalg.norm(self.sim.ee_pose()[:3, 3] - T_world_target[:3, 3]))
        if error > ARRIVAL_TOLERANCE_M:
            if self._in_contact():
                self.sim.release()
                why = f"the arm was stopped {error * 100:.1f} cm short by a contact"
            else:
                why = f"the arm stopped {error * 100:.1f} cm short of the approach pose"
            return Outcome.fail(FailureKind.NO_PATH, why, "reach")
        return Outcome.success("reach", result.message)

    def _in_contact(self) -> bool:
        """Whether the arm, as it stands, touches something (the collision checker's view)."""
        return self.reacher.checker.explain(self.sim.joint_positions()) is not None


class StayReacher:
    """The ``no-reaching`` ablation: the policy starts wherever the previous skill ended."""

    def reach(self, world: World, T_world_obj: FloatArray, step: PlanStep) -> Outcome:
        """Do not move."""
        return Outcome.success("reach", "reaching disabled (ablation)")


@dataclass
class PolicyExecutor:
    """Runs a step's skill with a skill policy from the approach pose (the Interaction Module)."""

    sim: SimWorld
    policy: SkillPolicy
    timings: Timings
    masking: bool = True
    render: bool = False
    max_steps: int = SKILL_STEP_BUDGET
    spots: ReleaseSpots | None = None
    cameras: tuple[str, ...] = ()
    """Cameras besides the wrist one rendered into every observation (``agentview``), for policies
    that ask for them (a stock checkpoint's third-person image)."""

    def run(self, world: World, step: PlanStep) -> Outcome:
        """Drive the policy until it says done or the step budget runs out; verification follows.

        Raises:
            WorldError: the policy broke: a policy server did not answer in time, answered an error or
                something malformed, or could not be reached (a world fault: recovery cannot help).
        """
        from .interaction.remote.errors import PolicyError as RemotePolicyError
        from .interaction.runner import PolicyError, StopReason, run_skill
        from .interaction.trials import skill_extras

        if step.reference is None:
            return Outcome.fail(FailureKind.SKILL_FAILED, "the skill names no reference object", "interact")
        held = self.sim.holding()
        extras: dict[str, Any] = {"offset_m": step.approach_offset_m, **skill_extras(self.sim, step, held)}
        spot = (self.spots or ReleaseSpots(self.sim)).take(step)
        if spot is not None:
            extras[RELEASE_OFFSET_EXTRA] = tuple(float(v) for v in spot)
        budget = self.max_steps
        if step.timeout_s is not None:
            budget = min(budget, max(1, int(step.timeout_s * 20)))
        try:
            result = run_skill(
                self.sim,
                self.policy,
                skill=step.skill,
                reference=step.reference,
                category=self.sim.category(step.reference),
                target_objects=[held] if held else [],
                instruction=step.instruction,
                max_steps=budget,
                masking=self.masking,
                render=self.render,
                extras=extras,
                cameras=self.cameras,
            )
        except (PolicyError, RemotePolicyError) as e:
            # No action of a failed exchange was executed; the run ends as a world fault (exit 4).
            raise WorldError(f"policy server: {e}") from e
        settle_s = 0.0
        if result.stopped is StopReason.DONE and held is not None and step.hand_after is None:
            t0 = time.perf_counter()
            self.sim.settle(SETTLE_AFTER_RELEASE_S)
            settle_s = time.perf_counter() - t0
        self.timings.skill_s += result.wall_s + settle_s
        self.timings.policy_s += result.policy_s
        self.timings.skills += 1
        if result.stopped is StopReason.BUDGET:
            kind = FailureKind.TIMED_OUT if step.timeout_s is not None else FailureKind.SKILL_FAILED
            return Outcome.fail(kind, f"the policy did not finish within {budget} control steps", "interact")
        return Outcome.success("interact", f"{result.steps} control steps")


def make_policy(spec: str, seed: int) -> tuple[SkillPolicy, bool]:
    """The skill policy named by ``--policy``, and whether it needs the wrist image rendered.

    ``embedded`` is the clean scripted policy; ``embedded:LEVEL`` adds the imperfection of a learned
    policy (``embedded:noisy-80``: each skill calibrated to about 80% success); ``openpi://HOST:PORT``
    and ``http://HOST:PORT`` reach an openpi or OpenVLA-OFT server.
    """
    from .interaction.embedded import PolicyNameError, embedded_policy

    if spec == "embedded" or spec.startswith("embedded:"):
        try:
            return embedded_policy(spec, seed), False
        except PolicyNameError as e:
            from .worlds import WorldUnavailable

            raise WorldUnavailable(str(e)) from e
    from .interaction.remote.factory import remote_policy

    return remote_policy(spec), True


def sim_backend(
    scene: Scene | Path,
    *,
    seed: int = 0,
    policy: str = "embedded",
    gui: bool = False,
    ablation: str | None = None,
) -> tuple[Backend, Timings, SimWorld]:
    """Build the embodied backend for a scene manifest: world, reacher, policy executor."""
    from .reaching.reacher import Reacher
    from .sim.world import SimWorld

    skill_policy, needs_pixels = make_policy(policy, seed)  # a bad name fails before pybullet loads
    sim = (
        SimWorld.from_manifest(scene, seed=seed, gui=gui)
        if isinstance(scene, Path)
        else SimWorld(scene, seed=seed, gui=gui)
    )
    timings = Timings()
    spots = ReleaseSpots(sim)
    reacher = (
        StayReacher()
        if ablation == "no-reaching"
        else PlannedReacher(sim, Reacher.from_world(sim, seed=seed), timings, spots)
    )
    executor = PolicyExecutor(
        sim,
        skill_policy,
        timings,
        masking=ablation != "no-masking",
        render=needs_pixels,
        spots=spots,
        cameras=tuple(getattr(skill_policy, "cameras", ())),
    )
    return Backend(SimWorldAdapter(sim), reacher, executor), timings, sim


class Recorder:
    """Writes the third-person and wrist views side by side to a GIF or MP4 as the world steps.

    Frames are taken every ``1 / fps`` seconds of simulated time and streamed to the file, so a long
    run does not hold its video in memory.
    """

    def __init__(self, path: Path, fps: float = 10.0, scale: int = 2) -> None:
        suffix = path.suffix.lower()
        if suffix not in (".gif", ".mp4"):
            from .worlds import WorldUnavailable

            raise WorldUnavailable(f"--record writes .gif or .mp4 files, not `{path.name}`")
        self.path = path
        self.fps = fps
        self.scale = scale
        self.frames = 0
        self._next_s = 0.0
        self._suffix = suffix
        self._writer: Any = self._open()  # an unwritable path fails now, before the run

    def _open(self) -> Any:
        """The GIF writer (imageio), or None for an MP4, whose OpenCV writer needs the first frame's
        size; either way the path is opened for writing now."""
        from .worlds import WorldUnavailable

        try:
            if self._suffix == ".gif":
                import imageio.v2 as imageio

                return imageio.get_writer(self.path, mode="I", duration=1000.0 / self.fps, loop=0)
            with open(self.path, "wb"):
                pass
            return None
        except (ImportError, ValueError, OSError) as e:
            raise WorldUnavailable(f"cannot write `{self.path}`: {e}") from e

    def _mp4(self, frame: Any) -> Any:
        """An OpenCV MP4 writer sized for ``frame`` (OpenCV is part of the install; no ffmpeg needed)."""
        import cv2

        height, width = frame.shape[:2]
        fourcc = cv2.VideoWriter.fourcc(*"mp4v")
        writer = cv2.VideoWriter(str(self.path), fourcc, self.fps, (width, height))
        if not writer.isOpened():
            from .worlds import WorldUnavailable

            raise WorldUnavailable(f"cannot write `{self.path}`: OpenCV could not open an MP4 writer")
        return writer

    def __call__(self, sim: SimWorld) -> None:
        if sim.simulated_time_s + 1e-9 < self._next_s:
            return
        self._next_s = sim.simulated_time_s + 1.0 / self.fps
        import cv2

        views = [sim.render("agentview").rgb, sim.render("wrist").rgb]
        frame = np.concatenate(views, axis=1)
        if self.scale > 1:
            frame = np.asarray(
                cv2.resize(frame, None, fx=self.scale, fy=self.scale, interpolation=cv2.INTER_NEAREST),
                dtype=np.uint8,
            )
        if self._suffix == ".mp4":
            if self._writer is None:
                self._writer = self._mp4(frame)
            self._writer.write(cv2.cvtColor(frame, cv2.COLOR_RGB2BGR))
        elif self._writer is not None:
            self._writer.append_data(frame)
        self.frames += 1

    def close(self) -> None:
        """Finish the file."""
        if self._writer is not None:
            if self._suffix == ".mp4":
                self._writer.release()
            else:
                self._writer.close()
            self._writer = None
