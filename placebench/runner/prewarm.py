"""What every trial's process would build for itself, built once in the fork server.

The fork server imports this module (:data:`placebench.runner.isolation.PRELOAD`) before it
forks any trial, so each trial's process starts with these per-process caches filled:

- the physical models of the named set's generated objects (:func:`~placebench.scene.
  physical_object.physical`), of which a ``clutter`` trial built one per clutter draw and one for
  its held object (0.08 s of its scene's 0.38 s of CPU);
- each arm's planning template of the robot (:func:`~placebench.motion.planning_world.
  frozen_robot`), about 20 ms each.

Nothing here changes what a trial computes: a kept object is the one the trial would have built.
Scans and user meshes are left to the trial that holds them (one each). A failure here leaves
the caches empty: the trials then build what they need and report their own errors.
"""

from __future__ import annotations

import logging
import time

from placebench.motion.planning_world import frozen_robot
from placebench.robot.names import Side
from placebench.scene.object_definition import named_objects
from placebench.scene.physical_object import physical

logger = logging.getLogger(__name__)


def prewarm() -> float:
    """Fills the per-process caches a trial would fill; returns the seconds it took."""
    t0 = time.perf_counter()
    try:
        for side in Side:
            frozen_robot(side)
        for definition in named_objects().values():
            if definition.mesh_path is None:
                physical(definition)
    except Exception as exc:  # the trials meet and report any real problem themselves
        logger.warning("the fork server's prewarm stopped: %s: %s", type(exc).__name__, exc)
    return time.perf_counter() - t0


prewarm()
