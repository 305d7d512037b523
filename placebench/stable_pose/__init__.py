"""Module 2, ``stable_pose``: how the modelled object can rest on a flat surface."""
