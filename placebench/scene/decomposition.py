"""Convex decomposition of object meshes with CoACD, cached on disk by mesh hash and settings.

Two settings (:class:`DecompositionSettings`): :data:`CLASSIC` for the parametric named set
(unbounded parts, fine resolution: 10-60 s per object, stored as ``<sha256 of the mesh>.npz``),
and :data:`SCAN` for meshes from files (user meshes, the real set): a solid that nearly fills its
convex hull is that hull, a compact solid tries a coarse concavity threshold first, and CoACD runs
at a coarser resolution with a bounded number of parts, so a scan is decomposed in seconds
(``benchmarks/bench_decomposition.py``), stored as ``<sha256>-scan3.npz``. Each file holds one
array of hull vertices per part. Two caches are searched: the decompositions shipped with the
named object set (``objects/generated/decompositions``, read-only data in the repository) and the
user cache (``$PLACEBENCH_CACHE_DIR/decompositions``, by default ``~/.cache/placebench``), where
new ones are written atomically (write to a temporary file, then rename), so concurrent workers
never read a half-written file.
"""

from __future__ import annotations

import hashlib
import logging
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from numpy.typing import NDArray

from placebench.atomic_io import atomic_path
from placebench.exceptions import PlacebenchError

logger = logging.getLogger(__name__)

#: Environment variable of the user cache directory.
CACHE_DIR_ENV = "PLACEBENCH_CACHE_DIR"


@dataclass(frozen=True)
class DecompositionSettings:
    """How CoACD decomposes a mesh.

    Attributes:
        name: Part of the cache file name ("" for the classic settings' bare hash).
        thresholds: CoACD concavity thresholds tried in turn, coarsest first, until the volume is
            within tolerance or a result has used up ``max_parts`` (a finer threshold then only
            cuts more parts that are merged back into the same budget).
        max_parts: Most convex parts (-1: unbounded).
        preprocess_mode: CoACD's manifold pre-processing ("auto", "on" or "off"; the loader
            hands over watertight meshes, and re-meshing a scan costs more than it gives).
        preprocess_resolution: CoACD's manifold pre-processing resolution.
        resolution: CoACD's sampling resolution.
        mcts_iterations: CoACD's tree-search iterations.
        mcts_max_depth: CoACD's tree-search depth.
        hull_fill: A mesh filling at least this share of its convex hull is the hull (one part);
            0 disables the shortcut.
        volume_tolerance: Largest relative excess volume of the union of the hulls over the mesh.
        solid_thresholds: Thresholds tried before ``thresholds`` by a compact solid, one filling
            at least ``solid_fill`` of its hull: its concavities are shallow (rims, grooves), so a
            coarse threshold often comes within the volume tolerance with fewer cuts. A
            thin-walled mesh (bowls, mugs, plates) cannot, so it does not pay for the try.
        solid_fill: Least share of its hull a mesh fills to try ``solid_thresholds``.
    """

    name: str
    thresholds: tuple[float, ...]
    max_parts: int
    preprocess_mode: str
    preprocess_resolution: int
    resolution: int
    mcts_iterations: int
    mcts_max_depth: int
    hull_fill: float
    volume_tolerance: float = 0.045
    solid_thresholds: tuple[float, ...] = ()
    solid_fill: float = 1.0

    def thresholds_for(self, fill: float) -> tuple[float, ...]:
        """The concavity thresholds tried, in turn, on a mesh filling ``fill`` of its hull."""
        return (self.solid_thresholds if fill >= self.solid_fill else ()) + self.thresholds

    def file_name(self, digest: str) -> str:
        """The cache file of a mesh's decomposition."""
        return f"{digest}.npz" if not self.name else f"{digest}-{self.name}.npz"


#: The parametric named set's settings (as shipped since version 1).
CLASSIC = DecompositionSettings("", (0.03, 0.02), -1, "auto", 50, 2000, 100, 3, 0.0)
#: Meshes from files (user meshes, the real set): seconds per object, at most 48 parts. A mesh
#: filling 80 % of its hull tries the concavity threshold 0.08 first; then 0.03; 0.02 only where
#: 0.03 left the volume over tolerance with parts to spare. Version 3 of these settings ("scan3");
#: version 2 ("scan2") had no coarse try, version 1 ("scan") ran 0.02 alone (README, real-object
#: figures: ``benchmarks/bench_decomposition.py``).
SCAN = DecompositionSettings(
    "scan3", (0.03, 0.02), 48, "off", 50, 1000, 60, 2, 0.95, solid_thresholds=(0.08,), solid_fill=0.8
)


class DecompositionError(PlacebenchError):
    """CoACD failed or produced an unusable decomposition."""


@dataclass(frozen=True)
class ConvexDecomposition:
    """Convex parts whose union approximates a mesh.

    Attributes:
        parts: Vertices of each convex hull, each of shape (V_i, 3), metres, object frame.
        mesh_hash: SHA-256 of the decomposed mesh.
    """

    parts: tuple[NDArray[np.float64], ...]
    mesh_hash: str

    def hulls(self) -> list[trimesh.Trimesh]:
        """The parts as convex meshes."""
        return [trimesh.Trimesh(p).convex_hull for p in self.parts]

    def volume(self) -> float:
        """Volume of the union of the parts, m^3."""
        hulls = self.hulls()
        if len(hulls) == 1:
            return float(hulls[0].volume)
        return float(trimesh.boolean.union(hulls, engine="manifold").volume)


def mesh_hash(mesh: trimesh.Trimesh) -> str:
    """A content hash of a mesh (vertices rounded to 0.1 micrometre, and faces)."""
    h = hashlib.sha256()
    h.update(np.round(np.asarray(mesh.vertices, dtype=float), 7).tobytes())
    h.update(np.asarray(mesh.faces, dtype=np.int64).tobytes())
    return h.hexdigest()


def shipped_dir() -> Path:
    """Decompositions shipped with the named object set."""
    return Path(__file__).resolve().parents[2] / "objects" / "generated" / "decompositions"


def user_cache_dir() -> Path:
    """The writable cache of decompositions."""
    root = os.environ.get(CACHE_DIR_ENV)
    base = Path(root) if root else Path.home() / ".cache" / "placebench"
    return base / "decompositions"


def _load(path: Path, digest: str) -> ConvexDecomposition | None:
    if not path.is_file():
        return None
    try:
        with np.load(path) as data:
            keys = sorted(data.files, key=lambda k: int(k.split("_")[1]))
            parts = tuple(np.asarray(data[k], dtype=float) for k in keys)
    except (OSError, ValueError, KeyError, IndexError) as exc:
        logger.warning("ignoring unreadable decomposition cache %s: %s", path, exc)
        return None
    return ConvexDecomposition(parts, digest)


def save(
    decomposition: ConvexDecomposition, directory: Path, settings: DecompositionSettings = CLASSIC
) -> Path:
    """Writes a decomposition atomically into ``directory``; returns its path."""
    target = directory / settings.file_name(decomposition.mesh_hash)
    with atomic_path(target) as tmp, open(tmp, "wb") as fh:
        arrays = {f"part_{i}": p for i, p in enumerate(decomposition.parts)}
        np.savez_compressed(fh, **arrays)  # type: ignore[arg-type]
    return target


def cached(mesh: trimesh.Trimesh, settings: DecompositionSettings = CLASSIC) -> ConvexDecomposition | None:
    """The cached decomposition of ``mesh`` with ``settings``, if any cache has it."""
    digest = mesh_hash(mesh)
    for directory in (shipped_dir(), user_cache_dir()):
        found = _load(directory / settings.file_name(digest), digest)
        if found is not None:
            return found
    return None


def decompose(
    mesh: trimesh.Trimesh,
    seed: int = 0,
    settings: DecompositionSettings = CLASSIC,
) -> ConvexDecomposition:
    """The convex decomposition of a mesh, from a cache or computed with CoACD and cached.

    Args:
        mesh: A watertight mesh in metres.
        seed: CoACD's random seed (decompositions are deterministic for a seed).
        settings: CoACD's settings.

    Raises:
        DecompositionError: If CoACD fails or returns nothing.
    """
    found = cached(mesh, settings)
    if found is not None:
        return found
    best = compute(mesh, seed, settings)
    save(best, user_cache_dir(), settings)
    return best


def compute(
    mesh: trimesh.Trimesh, seed: int = 0, settings: DecompositionSettings = CLASSIC
) -> ConvexDecomposition:
    """Decomposes a mesh (no cache).

    Raises:
        DecompositionError: If CoACD fails or returns nothing.
    """
    digest = mesh_hash(mesh)
    volume = float(mesh.volume)
    hull = mesh.convex_hull
    fill = volume / float(hull.volume)
    if settings.hull_fill > 0 and fill >= settings.hull_fill:
        return ConvexDecomposition((np.asarray(hull.vertices, dtype=float),), digest)
    import coacd  # imported lazily: a cache hit needs no CoACD

    coacd.set_log_level("error")
    best: ConvexDecomposition | None = None
    for threshold in settings.thresholds_for(fill):
        logger.info("CoACD decomposition of mesh %s (threshold %.3f)...", digest[:12], threshold)
        try:
            parts = coacd.run_coacd(
                coacd.Mesh(np.asarray(mesh.vertices), np.asarray(mesh.faces)),
                threshold=threshold,
                max_convex_hull=settings.max_parts,
                preprocess_mode=settings.preprocess_mode,
                preprocess_resolution=settings.preprocess_resolution,
                resolution=settings.resolution,
                mcts_iterations=settings.mcts_iterations,
                mcts_max_depth=settings.mcts_max_depth,
                seed=seed,
            )
        except Exception as exc:  # CoACD raises plain RuntimeErrors from C++
            raise DecompositionError(f"CoACD failed on mesh {digest[:12]}: {exc}") from exc
        if not parts:
            raise DecompositionError(f"CoACD returned no parts for mesh {digest[:12]}")
        best = ConvexDecomposition(tuple(np.asarray(v, dtype=float) for v, _ in parts), digest)
        if 0 < settings.max_parts <= len(best.parts):  # the part budget is spent: finer cuts merge back
            break
        if best.volume() <= volume * (1.0 + settings.volume_tolerance):
            break
    assert best is not None
    return best
