"""The Reaching Module: approach poses, IK, collision checking, path planning and time
parameterisation that bring the gripper to the next skill's approach pose.

The names below load on first use (PEP 562), so importing one light submodule, such as
``runtime.reaching.approach``, does not pull in torch and pytorch-kinematics with the IK solver.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from runtime.reaching.approach import approach_pose, face_down, object_yaw, yaw_twins
    from runtime.reaching.collision import CollisionChecker
    from runtime.reaching.kinematics import IkConfig, JointLimits, PandaKinematics
    from runtime.reaching.planner import PathPlanner, PlannerConfig
    from runtime.reaching.reacher import PhaseTimes, Reacher, ReacherConfig, ReachFailure, ReachResult
    from runtime.reaching.sampler import perturbation_covariance, sample_perturbed_poses
    from runtime.reaching.timing import TimingConfig, Trajectory

_HOMES = {
    "approach": ("approach_pose", "face_down", "object_yaw", "yaw_twins"),
    "collision": ("CollisionChecker",),
    "kinematics": ("IkConfig", "JointLimits", "PandaKinematics"),
    "planner": ("PathPlanner", "PlannerConfig"),
    "reacher": ("PhaseTimes", "Reacher", "ReacherConfig", "ReachFailure", "ReachResult"),
    "sampler": ("perturbation_covariance", "sample_perturbed_poses"),
    "timing": ("TimingConfig", "Trajectory"),
}
_HOME = {name: module for module, names in _HOMES.items() for name in names}

__all__ = [
    "CollisionChecker",
    "IkConfig",
    "JointLimits",
    "PandaKinematics",
    "PathPlanner",
    "PhaseTimes",
    "PlannerConfig",
    "ReachFailure",
    "ReachResult",
    "Reacher",
    "ReacherConfig",
    "TimingConfig",
    "Trajectory",
    "approach_pose",
    "face_down",
    "object_yaw",
    "perturbation_covariance",
    "sample_perturbed_poses",
    "yaw_twins",
]


def __getattr__(name: str) -> Any:
    module = _HOME.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value
