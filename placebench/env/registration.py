"""Registers placebench's Gymnasium environments (also the ``gymnasium.envs`` entry point)."""

from __future__ import annotations

#: The Gymnasium ids and their classes.
ENVIRONMENTS = {
    "placebench/Place-v0": "placebench.env.gym_env:PlaceEnv",
    "placebench/PlaceDecision-v0": "placebench.env.decision_env:PlaceDecisionEnv",
}


def register_envs() -> None:
    """Registers every environment of :data:`ENVIRONMENTS` with Gymnasium (once)."""
    import gymnasium

    for env_id, entry_point in ENVIRONMENTS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=entry_point)
