"""The CoACD decomposition cache."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

from placebench.scene import decomposition as dec


def test_hash_is_content_based() -> None:
    a = trimesh.creation.icosphere(subdivisions=1)
    b = trimesh.creation.icosphere(subdivisions=1)
    assert dec.mesh_hash(a) == dec.mesh_hash(b)
    b.apply_translation([0.001, 0.0, 0.0])
    assert dec.mesh_hash(a) != dec.mesh_hash(b)


def test_save_load_round_trip_is_atomic(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(dec.CACHE_DIR_ENV, str(tmp_path))
    mesh = trimesh.creation.box(extents=[0.05, 0.06, 0.07])
    parts = (np.asarray(mesh.vertices) * 0.5, np.asarray(mesh.vertices) * 0.5 + 0.1)
    saved = dec.save(dec.ConvexDecomposition(parts, dec.mesh_hash(mesh)), dec.user_cache_dir())
    assert saved.is_file()
    assert not list(dec.user_cache_dir().glob("*.tmp"))
    found = dec.cached(mesh)
    assert found is not None
    assert len(found.parts) == 2
    np.testing.assert_allclose(found.parts[1], parts[1])


def test_second_decomposition_comes_from_the_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(dec.CACHE_DIR_ENV, str(tmp_path))
    mesh = trimesh.creation.box(extents=[0.05, 0.06, 0.07])
    first = dec.decompose(mesh)  # CoACD on a box: fast
    assert abs(first.volume() / mesh.volume - 1.0) < dec.CLASSIC.volume_tolerance

    import coacd

    def boom(*args: object, **kwargs: object) -> None:
        raise AssertionError("CoACD must not run on a cache hit")

    monkeypatch.setattr(coacd, "run_coacd", boom)
    second = dec.decompose(mesh)
    assert second.mesh_hash == first.mesh_hash


def test_a_corrupt_cache_file_is_ignored(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(dec.CACHE_DIR_ENV, str(tmp_path))
    mesh = trimesh.creation.box(extents=[0.05, 0.05, 0.05])
    dec.user_cache_dir().mkdir(parents=True)
    (dec.user_cache_dir() / f"{dec.mesh_hash(mesh)}.npz").write_bytes(b"not a zip")
    assert dec.cached(mesh) is None


def test_scan_settings_take_a_solid_as_its_hull_and_cache_apart(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv(dec.CACHE_DIR_ENV, str(tmp_path))
    box = trimesh.creation.box(extents=[0.05, 0.06, 0.07])
    scan = dec.decompose(box, settings=dec.SCAN)
    assert len(scan.parts) == 1  # it fills its hull: no CoACD
    assert (tmp_path / "decompositions" / dec.SCAN.file_name(scan.mesh_hash)).is_file()
    assert dec.SCAN.file_name(scan.mesh_hash).endswith("-scan.npz")
    assert dec.cached(box, dec.CLASSIC) is None  # the classic settings' cache is another file
    ell = box.union(trimesh.creation.box(extents=[0.15, 0.02, 0.02]), engine="manifold")
    parts = dec.compute(ell, settings=dec.SCAN).parts
    assert 1 < len(parts) <= dec.SCAN.max_parts
