"""The simulated PR2: model files, names, limits, the driver and the narrow interface stages get."""
