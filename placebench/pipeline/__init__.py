"""The pipeline: stage plug-in points and their registries."""
