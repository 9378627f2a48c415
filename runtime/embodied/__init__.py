"""The embodied backend: the pybullet world, the Reaching Module and a skill policy composed into the
interpreter's :class:`~runtime.interpreter.protocols.Backend` (the ``sim`` world of ``lilo run``).

Per step the interpreter perceives (oracle poses), then :class:`PlannedReacher` plans and executes a
collision-free, timed reach to the approach pose, then :class:`PolicyExecutor` hands over to the skill
policy (a policy server gets the masked wrist image and object-frame proprioception; the embedded
scripted expert gets no image and reads privileged simulator state, see
:mod:`runtime.interaction.scripted`), then the world's predicates verify.

One module per role: ``adapter`` (the World), ``release_spots`` (where a place lets go), ``reachers``,
``executor``, ``policies`` (``--policy`` names), ``backend`` (the assembly), ``recorder`` (video) and
``timings``. Importing the package loads neither pybullet, torch nor the reaching module: they load
when a backend is built.
"""

from .adapter import SimWorldAdapter
from .backend import sim_backend
from .executor import RELEASE_OFFSET_EXTRA, SETTLE_AFTER_RELEASE_S, SKILL_STEP_BUDGET, PolicyExecutor
from .policies import make_policy
from .reachers import ARRIVAL_TOLERANCE_M, BACK_OFFS, PlannedReacher, StayReacher
from .recorder import Recorder
from .release_spots import (
    OCCUPANT_SLACK_M,
    SPOT_GAP_M,
    SPOT_GRID_M,
    SPOT_PREFER_WORLD_XY_M,
    SPOT_WALL_M,
    aligned_half_extents,
    free_release_spot,
)
from .releases import ReleaseSpots
from .timings import Timings

__all__ = [
    "ARRIVAL_TOLERANCE_M",
    "BACK_OFFS",
    "OCCUPANT_SLACK_M",
    "RELEASE_OFFSET_EXTRA",
    "SETTLE_AFTER_RELEASE_S",
    "SKILL_STEP_BUDGET",
    "SPOT_GAP_M",
    "SPOT_GRID_M",
    "SPOT_PREFER_WORLD_XY_M",
    "SPOT_WALL_M",
    "PlannedReacher",
    "PolicyExecutor",
    "Recorder",
    "ReleaseSpots",
    "SimWorldAdapter",
    "StayReacher",
    "Timings",
    "aligned_half_extents",
    "free_release_spot",
    "make_policy",
    "sim_backend",
]
