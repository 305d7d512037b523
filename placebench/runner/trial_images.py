"""A trial's start and end overview PNGs (``--images``)."""

from __future__ import annotations

import logging
from pathlib import Path

import mujoco

from placebench.runner.trial_spec import TrialSpec
from placebench.scene.trial_scene import START_KEYFRAME, TrialScene
from placebench.sim.simulation import Simulation

logger = logging.getLogger(__name__)


def save_images(spec: TrialSpec, scene: TrialScene, sim: Simulation) -> dict[str, str]:
    """Start and end overview PNGs of a trial (needs an OpenGL context, e.g. ``MUJOCO_GL=egl``)."""
    from placebench.scene.render import render_overview, save_png

    out = Path(spec.image_dir or "images")
    stem = spec.stem
    paths = {"image_start": str(out / f"{stem}-start.png"), "image_end": str(out / f"{stem}-end.png")}
    try:
        start = mujoco.MjData(scene.model)
        mujoco.mj_resetDataKeyframe(scene.model, start, scene.model.key(START_KEYFRAME).id)
        mujoco.mj_forward(scene.model, start)
        out.mkdir(parents=True, exist_ok=True)
        save_png(render_overview(scene.model, start), paths["image_start"])
        save_png(render_overview(scene.model, sim.data), paths["image_end"])
    except Exception as exc:  # no GL context: the trial's result stands without its pictures
        logger.warning("trial %d: no images (%s)", spec.trial, exc)
        return {"image_error": str(exc)[:200]}
    return paths
