"""Environment interfaces (dm_env) to the placing task."""
