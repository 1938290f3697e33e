"""Simulation: pybullet scenes, the depth-sensor model and capture sampling."""
