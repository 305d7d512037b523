"""Motion: the planning world, mink IK, RRT-Connect planning and trajectory timing."""
