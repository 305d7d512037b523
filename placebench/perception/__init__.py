"""Perception: the head Kinect, the self-filter and Module 1 (modelling the held object)."""
