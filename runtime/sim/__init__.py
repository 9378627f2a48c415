"""The embedded simulated world of ``lilo run``: pybullet, a Franka Panda, the scenes' objects and predicates.

Only this package imports pybullet. Entry point: :class:`SimWorld` (``SimWorld.from_manifest(path)``).
"""

from .camera import CAMERAS, CameraConfig, RenderedView
from .entities import Entity
from .layout import Layout, parse_layout, sample_placements
from .models import MODELS, ObjectModel, model
from .predicates import PREDICATES
from .world import CONTROL_HZ, PHYSICS_HZ, SimWorld

__all__ = [
    "CAMERAS",
    "CONTROL_HZ",
    "MODELS",
    "PHYSICS_HZ",
    "PREDICATES",
    "CameraConfig",
    "Entity",
    "Layout",
    "ObjectModel",
    "RenderedView",
    "SimWorld",
    "model",
    "parse_layout",
    "sample_placements",
]
