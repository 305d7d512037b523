"""Preparing a run's objects before its first trial: decompositions and ground truth, with progress.

A mesh's convex decomposition (seconds to a minute) and its ground-truth stable poses (drops, tens
of seconds) are computed once per mesh and cached by content; a trial only reads them. The runner
calls :func:`prepare_objects` on every held and clutter object of the suite before the first
trial, so no trial spends its time limit on them, and reports each object it had to prepare.
``scripts/build_real_set.py`` calls it with ``ship=True`` to write the real set's generated data
into ``objects/generated/``.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

from placebench.scene import decomposition as decompositions
from placebench.scene import ground_truth
from placebench.scene.object_definition import ObjectDefinition
from placebench.scene.physical_object import build_physical

logger = logging.getLogger(__name__)

#: What this process has prepared already (a definition and its mesh file's size and time).
_PREPARED: dict[str, PreparedObject] = {}


@dataclass(frozen=True)
class PreparedObject:
    """What preparing one object took.

    Attributes:
        name: The object.
        parts: Convex parts of its collision model (0 for a primitive).
        decomposition_s: Wall seconds to decompose it (0 when cached).
        ground_truth_s: Wall seconds to compute its ground-truth stable poses (0 when cached).
        poses: Its ground-truth stable poses.
    """

    name: str
    parts: int
    decomposition_s: float
    ground_truth_s: float
    poses: int

    @property
    def computed(self) -> bool:
        """Whether anything had to be computed (not all cached)."""
        return self.decomposition_s > 0 or self.ground_truth_s > 0


def prepare_objects(
    definitions: Sequence[ObjectDefinition],
    report: Callable[[str], None] | None = None,
    ship: bool = False,
    truth: bool = True,
) -> list[PreparedObject]:
    """Decomposes every object and computes its ground truth where no cache has them.

    Args:
        definitions: The objects (each once; unscaled).
        report: Called with a line before and after each object that needs work.
        ship: Write new data into the shipped ``objects/generated/`` instead of the user cache.
        truth: Also compute the ground-truth stable poses.

    Returns:
        One record per object, in order.

    Raises:
        PlacebenchError: If an object cannot be built or decomposed.
    """
    say = report or (lambda line: logger.info("%s", line))
    done = []
    total = len(definitions)
    for i, definition in enumerate(definitions, 1):
        key = _key(definition)
        if not ship and key in _PREPARED:  # a second run in this process: nothing to look up
            done.append(replace(_PREPARED[key], decomposition_s=0.0, ground_truth_s=0.0))
            continue
        decomposition_s = ground_truth_s = 0.0
        mesh = None
        if definition.mesh_path is not None:  # files decompose with the scan settings, in seconds
            from placebench.scene.user_objects import load_user_mesh

            mesh = load_user_mesh(definition)
            if ship:  # shipped data: what only the user cache holds is computed again for the repository
                digest = decompositions.mesh_hash(mesh)
                missing = not (decompositions.shipped_dir() / decompositions.SCAN.file_name(digest)).is_file()
            else:
                missing = decompositions.cached(mesh, decompositions.SCAN) is None
            if missing:
                say(f"preparing object {i}/{total} {definition.name}: convex decomposition...")
                t0 = time.perf_counter()
                store = decompositions.shipped_dir() if ship else decompositions.user_cache_dir()
                found = decompositions.compute(mesh, settings=decompositions.SCAN)
                decompositions.save(found, store, decompositions.SCAN)
                decomposition_s = time.perf_counter() - t0
        obj = build_physical(definition, mesh)
        poses = ground_truth.cached_stable_poses(obj, shipped_only=ship) if truth else ()
        if poses is None:
            say(f"preparing object {i}/{total} {definition.name}: ground-truth stable poses...")
            t0 = time.perf_counter()
            poses = ground_truth.compute_and_store(obj, ground_truth.shipped_dir() if ship else None)
            ground_truth_s = time.perf_counter() - t0
        record = PreparedObject(
            definition.name, len(obj.parts), round(decomposition_s, 2), round(ground_truth_s, 2), len(poses)
        )
        if record.computed:
            say(
                f"prepared object {i}/{total} {definition.name}: {record.parts} parts in "
                f"{record.decomposition_s:.1f} s, {record.poses} stable poses in "
                f"{record.ground_truth_s:.1f} s"
            )
        done.append(record)
        _PREPARED[key] = record
    return done


def _key(definition: ObjectDefinition) -> str:
    """A definition and, for a mesh from a file, the file's size and modification time."""
    path = definition.mesh_path
    stat = path.stat() if path is not None and path.is_file() else None
    return repr(definition) + (f"|{stat.st_size}|{stat.st_mtime_ns}" if stat else "")
