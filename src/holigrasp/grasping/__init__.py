"""Grasping: demonstrations, synthesis, task planning, prototypes and holistic transfer (thesis §5)."""
