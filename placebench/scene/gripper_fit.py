"""The one gripper-fit rule: whether the PR2's gripper can hold an object, and a grasp when it can.

The loader (user meshes, the real set), the grasp sampler and the scene generator all use this
rule, so a mesh accepted before the run always gets a grasp in its trials:

- **Fit** (:func:`fit_problem`): a grasp exists when the grasp sampler's own test finds one in
  :data:`FIT_TRIES` candidates drawn from the fixed seed :data:`FIT_SEED`. The sampler's test
  looks at every orientation (not axis-aligned extents) and at part of the object too (a mug's
  wall, a bowl's rim), so an object wider than the gripper in every direction may still fit.
- **A trial's grasp** (:func:`trial_grasp`): drawn from the trial's generator; if none of its
  candidates fits, the fit test's own grasp, which exists for every accepted mesh.
- **Scale** (:func:`largest_scale`): a size variant may grow an object only while its narrowest
  width (over every direction, :func:`min_width`) still fits the gripper.
"""

from __future__ import annotations

import numpy as np
import trimesh
from numpy.typing import NDArray

from placebench.scene.grasp_sampler import MAX_WIDTH, Grasp, GraspSamplingError, sample_grasp

#: Seed of the fit test's candidates (the same for every object: the test is deterministic).
FIT_SEED = 0
#: Candidates the fit test tries.
FIT_TRIES = 4000


def min_width(mesh: trimesh.Trimesh) -> float:
    """The object's smallest width over the directions normal to its convex hull's facets, metres.

    Unlike the axis-aligned extents, this is the same however the mesh is turned in its file (a
    17 mm plate tilted by 45 degrees is 17 mm thin, not 95 mm).
    """
    hull = mesh.convex_hull
    normals = np.asarray(hull.facets_normal if len(hull.facets) else hull.face_normals, dtype=float)
    normals = np.vstack([normals, np.asarray(hull.face_normals, dtype=float)])
    proj = np.asarray(hull.vertices, dtype=float) @ normals.T
    return float(np.min(proj.max(axis=0) - proj.min(axis=0)))


def fit_grasp(mesh: trimesh.Trimesh, com: NDArray[np.float64] | None = None) -> Grasp | None:
    """The fit test's grasp of a mesh, or None if the gripper cannot hold it."""
    try:
        return sample_grasp(mesh, np.random.default_rng(FIT_SEED), tries=FIT_TRIES, com=com)
    except GraspSamplingError:
        return None


def fit_problem(mesh: trimesh.Trimesh) -> str | None:
    """Why the gripper cannot hold a mesh, or None if it can."""
    if fit_grasp(mesh) is not None:
        return None
    width = min_width(mesh)
    wide = f"; it is at least {width:.3f} m wide in every direction" if width > MAX_WIDTH else ""
    return (
        f"no grasp of the PR2 gripper fits the object in {FIT_TRIES} candidates (the pads must "
        f"close on at most {MAX_WIDTH} m of it, with the palm clear){wide}"
    )


def trial_grasp(
    mesh: trimesh.Trimesh, rng: np.random.Generator, com: NDArray[np.float64] | None = None
) -> Grasp:
    """A trial's grasp: drawn from ``rng``, else the fit test's grasp.

    Raises:
        GraspSamplingError: Only for a mesh the fit test refuses.
    """
    try:
        return sample_grasp(mesh, rng, com=com)
    except GraspSamplingError:
        found = fit_grasp(mesh, com)
        if found is None:
            raise
        return found


def largest_scale(mesh: trimesh.Trimesh, scale: float) -> float:
    """``scale``, or less where growing the object by it would make it too wide to hold.

    An object already too wide in every direction (held by a part, like a mug's wall) is never
    grown.
    """
    return min(scale, max(1.0, MAX_WIDTH / min_width(mesh)))
