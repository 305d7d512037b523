"""Physics-only worlds (no robot) with the trial scene's own physics options.

The options live in ``models/pr2_mjcf/scene.xml`` and nowhere else: the ground-truth drops, the
robot-free check and robot-free scenes take its ``<option>`` element as it is written there
(:func:`physics_only_spec`: the timestep, integrator, friction cone, ``impratio`` and the
``multiccd`` and ``sleep`` flags alike), so none of them re-declares a solver setting and the
judge's robot-free world behaves as the trial's table does.
"""

from __future__ import annotations

import functools
import hashlib
import xml.etree.ElementTree as ET

import mujoco

from placebench.robot.model import scene_xml


@functools.cache
def _option_xml() -> str:
    option = ET.parse(scene_xml()).getroot().find("option")
    return "" if option is None else ET.tostring(option, encoding="unicode")


def options_digest() -> str:
    """A short hash of ``scene.xml``'s ``<option>`` element: the key of a cache of physics results.

    The element is hashed in canonical form, so attribute order and layout do not count.
    """
    canonical = ET.canonicalize(_option_xml(), strip_text=True)
    return hashlib.sha256(canonical.encode()).hexdigest()[:12]


#: The options benchmark version 1's physics-only worlds took from ``scene.xml``.
V1_OPTIONS: tuple[str, ...] = ("timestep", "integrator", "cone")


def physics_only_spec(v1_world: bool = False) -> mujoco.MjSpec:
    """An empty spec whose ``<option>`` is the trial scene's (``scene.xml``'s, verbatim).

    Args:
        v1_world: Only :data:`V1_OPTIONS` of it, as benchmark version 1 had (its other options
            at MuJoCo's defaults), for measuring how the versions differ.
    """
    spec = mujoco.MjSpec.from_string(f'<mujoco model="physics only">{_option_xml()}</mujoco>')
    if not v1_world:
        return spec
    old = mujoco.MjSpec()
    for name in V1_OPTIONS:
        setattr(old.option, name, getattr(spec.option, name))
    return old
