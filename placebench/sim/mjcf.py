"""Compiling MJCF specs and looking up named elements, with errors that list valid names."""

from __future__ import annotations

import warnings

import mujoco

from placebench.exceptions import MissingElementError, ModelError


def compile_spec(spec: mujoco.MjSpec) -> mujoco.MjModel:
    """Compiles a spec, turning MuJoCo compiler errors and warnings into :class:`ModelError`.

    Args:
        spec: The spec to compile.

    Returns:
        The compiled model.

    Raises:
        ModelError: If compilation fails or emits a warning.
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            model = spec.compile()
        except Exception as exc:  # MuJoCo raises ValueError with the compiler's message.
            raise ModelError(f"MuJoCo could not compile the model: {exc}") from exc
    if caught:
        raise ModelError(
            "MuJoCo compiled the model with warnings: " + "; ".join(str(w.message) for w in caught)
        )
    return model


def element_id(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    """Looks up a named element, with a helpful error listing valid names.

    Args:
        model: The compiled model.
        kind: The element type, e.g. ``mujoco.mjtObj.mjOBJ_JOINT``.
        name: The element's name.

    Returns:
        The element id.

    Raises:
        MissingElementError: If no element of that type has that name.
    """
    idx = mujoco.mj_name2id(model, kind, name)
    if idx < 0:
        count = _element_count(model, kind)
        valid = [mujoco.mj_id2name(model, kind, i) or "" for i in range(count)]
        label = str(kind).split("mjOBJ_")[-1].lower()
        raise MissingElementError(label, name, [v for v in valid if v])
    return int(idx)


def _element_count(model: mujoco.MjModel, kind: mujoco.mjtObj) -> int:
    counts = {
        mujoco.mjtObj.mjOBJ_BODY: model.nbody,
        mujoco.mjtObj.mjOBJ_JOINT: model.njnt,
        mujoco.mjtObj.mjOBJ_GEOM: model.ngeom,
        mujoco.mjtObj.mjOBJ_SITE: model.nsite,
        mujoco.mjtObj.mjOBJ_CAMERA: model.ncam,
        mujoco.mjtObj.mjOBJ_ACTUATOR: model.nu,
        mujoco.mjtObj.mjOBJ_TENDON: model.ntendon,
        mujoco.mjtObj.mjOBJ_SENSOR: model.nsensor,
        mujoco.mjtObj.mjOBJ_EQUALITY: model.neq,
        mujoco.mjtObj.mjOBJ_KEY: model.nkey,
    }
    return int(counts.get(kind, 0))
