"""Locating, loading and checking the PR2 MJCF model (models/pr2_mjcf)."""

from __future__ import annotations

import os
from pathlib import Path

import mujoco

from placebench.exceptions import ModelError
from placebench.sim.mjcf import compile_spec

#: Environment variable that overrides where the MJCF models live.
MODEL_DIR_ENV = "PLACEBENCH_MODEL_DIR"


def model_dir() -> Path:
    """Returns the directory holding ``pr2_mjcf/``.

    ``$PLACEBENCH_MODEL_DIR`` wins; otherwise the ``models/`` folder of the source checkout that this
    package was installed from (placebench is installed editable, ``pip install -e .``).

    Raises:
        ModelError: If the directory does not exist.
    """
    env = os.environ.get(MODEL_DIR_ENV)
    path = Path(env) if env else Path(__file__).resolve().parents[2] / "models"
    if not (path / "pr2_mjcf" / "pr2.xml").is_file():
        raise ModelError(
            f"PR2 model not found under {path}: expected {path / 'pr2_mjcf' / 'pr2.xml'}. "
            f"Install placebench from its checkout with 'pip install -e .' or set ${MODEL_DIR_ENV}."
        )
    return path


def pr2_xml() -> Path:
    """Path of the robot-only model, ``models/pr2_mjcf/pr2.xml``."""
    return model_dir() / "pr2_mjcf" / "pr2.xml"


def scene_xml() -> Path:
    """Path of the scene with floor and light, ``models/pr2_mjcf/scene.xml``."""
    return model_dir() / "pr2_mjcf" / "scene.xml"


def load_scene_spec() -> mujoco.MjSpec:
    """Loads ``scene.xml`` as an :class:`mujoco.MjSpec`, ready for adding per-trial bodies."""
    return mujoco.MjSpec.from_file(str(scene_xml()))


def load_scene_model() -> mujoco.MjModel:
    """Compiles ``scene.xml`` (robot, floor, light) into a model."""
    return compile_spec(load_scene_spec())
