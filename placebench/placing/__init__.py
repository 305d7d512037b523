"""Module 5, ``place``: from a stable pose and a surface to the object set down."""
