"""Soft batoid (stingray) robot: flapper actuator, fin thrust map and 3-DOF surface body model."""
