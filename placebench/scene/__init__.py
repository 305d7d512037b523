"""Per-trial scenes: objects, their physics and ground truth, furniture, grasps, composition."""
