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
    assert dec.SCAN.file_name(scan.mesh_hash).endswith("-scan3.npz")
    assert dec.cached(box, dec.CLASSIC) is None  # the classic settings' cache is another file
    ell = box.union(trimesh.creation.box(extents=[0.15, 0.02, 0.02]), engine="manifold")
    parts = dec.compute(ell, settings=dec.SCAN).parts
    assert 1 < len(parts) <= dec.SCAN.max_parts


def _fake_coacd(monkeypatch: pytest.MonkeyPatch, parts_per_call: int, scale: float) -> list[float]:
    """Makes CoACD return ``parts_per_call`` copies of a box ``scale`` times the mesh's size."""
    import coacd

    thresholds: list[float] = []
    big = trimesh.creation.box(extents=[scale * 0.1] * 3)

    def run(mesh: object, threshold: float, **kwargs: object) -> list[tuple[np.ndarray, np.ndarray]]:
        thresholds.append(threshold)
        return [(np.asarray(big.vertices), np.asarray(big.faces))] * parts_per_call

    monkeypatch.setattr(coacd, "run_coacd", run)
    return thresholds


def _concave() -> trimesh.Trimesh:
    """An L of two boxes: far from filling its hull, so CoACD runs."""
    return trimesh.creation.box(extents=[0.1, 0.1, 0.02]).union(
        trimesh.creation.box(extents=[0.02, 0.1, 0.1]).apply_translation([0.04, 0.0, 0.04]), engine="manifold"
    )


def _grooved() -> trimesh.Trimesh:
    """A cube with a shallow groove: a compact solid (about 91 % of its hull), not its hull."""
    groove = trimesh.creation.box(extents=[0.11, 0.03, 0.03]).apply_translation([0.0, 0.0, 0.045])
    return trimesh.creation.box(extents=[0.1] * 3).difference(groove, engine="manifold")


def _fill(mesh: trimesh.Trimesh) -> float:
    return float(mesh.volume / mesh.convex_hull.volume)


def test_scan_settings_try_the_finer_threshold_while_parts_are_left(monkeypatch: pytest.MonkeyPatch) -> None:
    assert dec.SCAN.thresholds[0] > dec.SCAN.thresholds[-1]  # coarsest first
    assert _fill(_concave()) < dec.SCAN.solid_fill  # thin-walled enough to skip the coarse try
    calls = _fake_coacd(monkeypatch, parts_per_call=3, scale=1.5)  # far too much volume, 3 parts
    dec.compute(_concave(), settings=dec.SCAN)
    assert calls == list(dec.SCAN.thresholds)


def test_a_compact_solid_tries_the_coarse_threshold_first(monkeypatch: pytest.MonkeyPatch) -> None:
    solid = _grooved()
    assert dec.SCAN.solid_fill <= _fill(solid) < dec.SCAN.hull_fill
    assert min(dec.SCAN.solid_thresholds) > dec.SCAN.thresholds[0]  # coarser than the rest
    calls = _fake_coacd(monkeypatch, parts_per_call=3, scale=1.5)  # over tolerance every time
    dec.compute(solid, settings=dec.SCAN)
    assert calls == [*dec.SCAN.solid_thresholds, *dec.SCAN.thresholds]
    calls = _fake_coacd(monkeypatch, parts_per_call=1, scale=0.5)  # within tolerance at once
    dec.compute(solid, settings=dec.SCAN)
    assert calls == [dec.SCAN.solid_thresholds[0]]


def test_the_coarse_try_stops_within_tolerance_on_a_real_coacd_run(monkeypatch: pytest.MonkeyPatch) -> None:
    """Real CoACD on the grooved cube: the coarse threshold's parts come within tolerance."""
    import coacd

    real = coacd.run_coacd
    calls: list[float] = []

    def spy(mesh: object, threshold: float, **kwargs: object) -> object:
        calls.append(threshold)
        return real(mesh, threshold=threshold, **kwargs)

    monkeypatch.setattr(coacd, "run_coacd", spy)
    solid = _grooved()
    found = dec.compute(solid, settings=dec.SCAN)
    assert calls == [dec.SCAN.solid_thresholds[0]]
    assert found.volume() <= solid.volume * (1.0 + dec.SCAN.volume_tolerance)
    assert 1 < len(found.parts) <= dec.SCAN.max_parts


def test_scan_settings_stop_once_the_part_budget_is_spent(monkeypatch: pytest.MonkeyPatch) -> None:
    calls = _fake_coacd(monkeypatch, parts_per_call=dec.SCAN.max_parts, scale=1.5)
    found = dec.compute(_concave(), settings=dec.SCAN)
    assert calls == [dec.SCAN.thresholds[0]]
    assert len(found.parts) == dec.SCAN.max_parts


def test_scan_settings_stop_once_the_volume_is_within_tolerance(monkeypatch: pytest.MonkeyPatch) -> None:
    calls = _fake_coacd(monkeypatch, parts_per_call=1, scale=0.5)  # a small part: no excess volume
    dec.compute(_concave(), settings=dec.SCAN)
    assert calls == [dec.SCAN.thresholds[0]]


def test_classic_settings_have_no_part_budget_to_stop_at(monkeypatch: pytest.MonkeyPatch) -> None:
    calls = _fake_coacd(monkeypatch, parts_per_call=200, scale=1.5)
    dec.compute(_concave(), settings=dec.CLASSIC)
    assert calls == list(dec.CLASSIC.thresholds)
