"""The physical plausibility of a user object: mass, density, friction, centre of mass, one piece.

A sidecar value that parses but is physically absurd (a mass of 1e-9 kg or a tonne, a friction of
1e9, a centre of mass 5 m outside the object) would otherwise surface in a trial as "simulation
became unstable" or "no grasp held still", naming neither the file nor the key. Each check here
returns the problems it found as messages naming the file and the key, so one pass over a
directory lists them all.
"""

from __future__ import annotations

from collections.abc import Collection

import numpy as np
import trimesh

from placebench.scene.gripper_fit import fit_problem
from placebench.scene.object_definition import ObjectDefinition
from placebench.suite_checks import Limits

#: Held-object masses, kg: a few grams up to the PR2 arm's 1.8 kg payload.
MASS = Limits(0.005, 1.8, "kg", "up to the PR2 arm's payload")
#: Densities, kg/m^3: from rigid foam to tungsten.
DENSITY = Limits(20.0, 20000.0, "kg/m^3", "rigid foam to tungsten")
#: Sliding friction coefficients (MuJoCo's first friction value).
FRICTION = Limits(0.05, 2.0, "", "ice to rubber")


def physical_problems(
    definition: ObjectDefinition, mesh: trimesh.Trimesh, sidecar_keys: Collection[str] = ()
) -> list[str]:
    """What is implausible about a loaded user object (empty if nothing).

    Args:
        definition: The object's definition (its sidecar's values).
        mesh: Its checked, scaled mesh in metres.
        sidecar_keys: The keys its sidecar sets (to tell a given density from the default).

    Returns:
        One message per problem, each naming the file and the key.
    """
    where = definition.source  # the sidecar where there is one, else the mesh
    problems = []
    parts = mesh.split(only_watertight=False)
    if len(parts) > 1:
        problems.append(
            f"{definition.mesh_path}: the mesh has {len(parts)} disjoint parts; a held object must be "
            "one connected piece (join or delete the extra parts)"
        )
    volume = abs(float(mesh.volume))
    if definition.mass is not None:
        if not MASS.low <= definition.mass <= MASS.high:
            problems.append(
                f"{where}: mass = {definition.mass:g} kg is implausible; valid: {MASS.describe()}"
            )
    else:
        if not DENSITY.low <= definition.density <= DENSITY.high:
            problems.append(
                f"{where}: density = {definition.density:g} kg/m^3 is implausible; "
                f"valid: {DENSITY.describe()}"
            )
        mass = definition.density * volume
        if DENSITY.low <= definition.density <= DENSITY.high and not MASS.low <= mass <= MASS.high:
            given = "density" if "density" in sidecar_keys else "the default density"
            problems.append(
                f"{where}: {given} = {definition.density:g} kg/m^3 makes the object {mass:.3g} kg; "
                f"masses must be in {MASS.describe()} (set 'mass' or another 'density')"
            )
    if not FRICTION.low <= definition.friction <= FRICTION.high:
        problems.append(
            f"{where}: friction = {definition.friction:g} is implausible; valid: {FRICTION.describe()}"
        )
    offset = np.asarray(definition.com_offset, dtype=float)
    if np.any(offset != 0.0):
        com = np.asarray(mesh.center_mass, dtype=float) + offset
        if not bool(mesh.contains(com[None, :])[0]):
            problems.append(
                f"{where}: com_offset = {offset.tolist()} m puts the centre of mass outside the object "
                f"(its extents are {np.round(mesh.extents, 3).tolist()} m)"
            )
    fit = fit_problem(mesh)  # the one gripper-fit rule of the grasp sampler and the scene generator
    if fit is not None:
        problems.append(f"{definition.mesh_path}: {fit}; it cannot be held")
    return problems
