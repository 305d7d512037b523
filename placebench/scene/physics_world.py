"""Physics-only worlds (no robot) with the trial scene's own physics options.

The options live in ``models/pr2_mjcf/scene.xml`` and nowhere else: the ground-truth drops, the
robot-free check and robot-free scenes copy them from there (:func:`physics_only_spec`), so none
of them re-declares a timestep or a solver setting.
"""

from __future__ import annotations

import functools
from typing import Any

import mujoco

from placebench.robot.model import load_scene_spec

#: The ``<option>`` attributes copied from ``scene.xml`` (benchmark version 1: these three).
COPIED_OPTIONS: tuple[str, ...] = ("timestep", "integrator", "cone")


@functools.cache
def _scene_options() -> tuple[tuple[str, Any], ...]:
    base = load_scene_spec().option
    return tuple((name, getattr(base, name)) for name in COPIED_OPTIONS)


def physics_only_spec() -> mujoco.MjSpec:
    """An empty spec whose physics options are the trial scene's (``scene.xml``)."""
    spec = mujoco.MjSpec()
    for name, value in _scene_options():
        setattr(spec.option, name, value)
    return spec
