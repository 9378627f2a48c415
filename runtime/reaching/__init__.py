"""The Reaching Module: approach poses, IK, collision checking, path planning and time
parameterisation that bring the gripper to the next skill's approach pose."""

from runtime.reaching.approach import approach_pose, face_down, object_yaw, yaw_twins
from runtime.reaching.collision import CollisionChecker
from runtime.reaching.kinematics import IkConfig, JointLimits, PandaKinematics
from runtime.reaching.planner import PathPlanner, PlannerConfig
from runtime.reaching.reacher import PhaseTimes, Reacher, ReacherConfig, ReachFailure, ReachResult
from runtime.reaching.sampler import perturbation_covariance, sample_perturbed_poses
from runtime.reaching.timing import TimingConfig, Trajectory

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
