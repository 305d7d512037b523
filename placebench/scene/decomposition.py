"""Convex decomposition of object meshes with CoACD, cached on disk by mesh hash.

CoACD takes seconds to a minute per object, so every decomposition is stored as
``<sha256 of the mesh>.npz`` (one array of hull vertices per part). Two caches are searched: the
decompositions shipped with the named object set (``objects/generated/decompositions``, read-only
data in the repository) and the user cache (``$PLACEBENCH_CACHE_DIR/decompositions``, by default
``~/.cache/placebench``), where new ones are written atomically (write to a temporary file, then
rename), so concurrent workers never read a half-written file.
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
#: CoACD concavity thresholds tried in turn until the hulls' volume is within tolerance.
THRESHOLDS = (0.03, 0.02)
#: Largest relative excess volume of the union of the hulls over the mesh.
VOLUME_TOLERANCE = 0.045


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


def save(decomposition: ConvexDecomposition, directory: Path) -> Path:
    """Writes a decomposition atomically into ``directory``; returns its path."""
    target = directory / f"{decomposition.mesh_hash}.npz"
    with atomic_path(target) as tmp, open(tmp, "wb") as fh:
        arrays = {f"part_{i}": p for i, p in enumerate(decomposition.parts)}
        np.savez_compressed(fh, **arrays)  # type: ignore[arg-type]
    return target


def cached(mesh: trimesh.Trimesh) -> ConvexDecomposition | None:
    """The cached decomposition of ``mesh``, if any cache has it."""
    digest = mesh_hash(mesh)
    for directory in (shipped_dir(), user_cache_dir()):
        found = _load(directory / f"{digest}.npz", digest)
        if found is not None:
            return found
    return None


def decompose(mesh: trimesh.Trimesh, seed: int = 0) -> ConvexDecomposition:
    """The convex decomposition of a mesh, from a cache or computed with CoACD and cached.

    Args:
        mesh: A watertight mesh in metres.
        seed: CoACD's random seed (decompositions are deterministic for a seed).

    Raises:
        DecompositionError: If CoACD fails or returns nothing.
    """
    found = cached(mesh)
    if found is not None:
        return found
    import coacd  # imported lazily: a cache hit needs no CoACD

    coacd.set_log_level("error")
    digest = mesh_hash(mesh)
    volume = float(mesh.volume)
    best: ConvexDecomposition | None = None
    for threshold in THRESHOLDS:
        logger.info("CoACD decomposition of mesh %s (threshold %.3f)...", digest[:12], threshold)
        try:
            parts = coacd.run_coacd(
                coacd.Mesh(np.asarray(mesh.vertices), np.asarray(mesh.faces)),
                threshold=threshold,
                max_convex_hull=-1,
                preprocess_resolution=50,
                resolution=2000,
                mcts_iterations=100,
                mcts_max_depth=3,
                seed=seed,
            )
        except Exception as exc:  # CoACD raises plain RuntimeErrors from C++
            raise DecompositionError(f"CoACD failed on mesh {digest[:12]}: {exc}") from exc
        if not parts:
            raise DecompositionError(f"CoACD returned no parts for mesh {digest[:12]}")
        best = ConvexDecomposition(tuple(np.asarray(v, dtype=float) for v, _ in parts), digest)
        if best.volume() <= volume * (1.0 + VOLUME_TOLERANCE):
            break
    assert best is not None
    save(best, user_cache_dir())
    return best
