"""Shared core of airis: models, kinematics, collision, trajectories, executors, reports."""
