"""holigrasp: holistic robotic grasping (affordances, grasp semantics, task constraints)."""

__version__ = "0.1.0"
