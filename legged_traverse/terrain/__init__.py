"""Obstacle courses: obstacle types (one file each under ``obstacles/``) and the per-env course state."""
