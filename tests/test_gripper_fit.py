"""The one gripper-fit rule: what the loader accepts, the scene generator can always grasp."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

from placebench.scene import gripper_fit, object_preparation
from placebench.scene.decomposition import SCAN
from placebench.scene.grasp_sampler import MAX_WIDTH, GraspSamplingError
from placebench.scene.gripper_fit import FIT_TRIES, fit_problem, largest_scale, min_width, trial_grasp
from placebench.scene.object_definition import real_objects
from placebench.scene.object_preparation import prepare_objects
from placebench.scene.user_objects import definition_for, load_user_mesh


def _mug() -> trimesh.Trimesh:
    """The real set's red coffee mug: 9.0 cm across its body, held by its handle or wall."""
    return load_user_mesh(real_objects()["red_coffee_mug"])


def test_an_object_wider_than_the_gripper_everywhere_still_fits_by_a_wall() -> None:
    mug = _mug()
    assert min_width(mug) > MAX_WIDTH
    assert fit_problem(mug) is None
    solid = trimesh.creation.box(extents=[0.2, 0.2, 0.2])
    problem = fit_problem(solid)
    assert problem is not None
    assert "0.200 m wide in every direction" in problem


def test_a_trial_whose_draws_all_miss_gets_the_fit_tests_grasp(monkeypatch: pytest.MonkeyPatch) -> None:
    real = gripper_fit.sample_grasp

    def only_the_fit_test(mesh: trimesh.Trimesh, rng: np.random.Generator, tries: int = 1500, com=None):  # type: ignore[no-untyped-def]
        if tries != FIT_TRIES:
            raise GraspSamplingError("no feasible grasp")
        return real(mesh, rng, tries=tries, com=com)

    monkeypatch.setattr(gripper_fit, "sample_grasp", only_the_fit_test)
    box = trimesh.creation.box(extents=[0.05, 0.06, 0.12])
    grasp = trial_grasp(box, np.random.default_rng(7))
    fit = gripper_fit.fit_grasp(box)
    assert fit is not None
    np.testing.assert_array_equal(grasp.object_in_tool.position, fit.object_in_tool.position)
    np.testing.assert_array_equal(grasp.object_in_tool.quaternion, fit.object_in_tool.quaternion)
    with pytest.raises(GraspSamplingError):
        trial_grasp(trimesh.creation.box(extents=[0.2, 0.2, 0.2]), np.random.default_rng(7))


def test_a_size_variant_never_grows_an_object_past_the_gripper() -> None:
    can = trimesh.creation.cylinder(radius=0.041, height=0.1)
    assert largest_scale(can, 1.1) == pytest.approx(MAX_WIDTH / min_width(can))
    assert largest_scale(can, 0.9) == 0.9
    assert largest_scale(_mug(), 1.1) == 1.0  # held by its wall: never grown, never shrunk


def test_objects_are_prepared_once_before_trials_with_progress(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("PLACEBENCH_CACHE_DIR", str(tmp_path / "cache"))
    ell = trimesh.creation.box(extents=[0.06, 0.03, 0.03]).union(
        trimesh.creation.box(extents=[0.03, 0.03, 0.08]), engine="manifold"
    )
    ell.export(tmp_path / "ell.stl")
    definition = definition_for(tmp_path / "ell.stl")
    lines: list[str] = []
    first = prepare_objects([definition], report=lines.append)
    assert [line.split(":")[1].strip() for line in lines[:2]] == [
        "convex decomposition...",
        "ground-truth stable poses...",
    ]
    assert lines[-1].startswith("prepared object 1/1 ell:")
    assert first[0].computed
    assert first[0].parts >= 1
    assert first[0].poses >= 1
    assert list((tmp_path / "cache" / "decompositions").glob(f"*-{SCAN.name}.npz"))
    again: list[str] = []
    second = prepare_objects([definition], report=again.append)
    assert again == []  # prepared in this process: nothing to look up
    assert not second[0].computed
    object_preparation._PREPARED.clear()  # a new process: the caches, by content
    third = prepare_objects([definition], report=again.append)
    assert again == []
    assert not third[0].computed
    assert third[0].parts == first[0].parts


def test_a_run_prepares_a_new_mesh_before_its_first_trial_and_says_so(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from tests.faults.helpers import cli

    monkeypatch.setenv("PLACEBENCH_CACHE_DIR", str(tmp_path / "cache"))
    meshes = tmp_path / "meshes"
    meshes.mkdir()
    trimesh.creation.box(extents=[0.05, 0.04, 0.1]).union(
        trimesh.creation.box(extents=[0.02, 0.09, 0.02]), engine="manifold"
    ).export(meshes / "tee.stl")
    out = tmp_path / "out"
    argv = ["run", "--suite", "stable-pose", "--trials", "1", "--workers", "1", "--objects", str(meshes)]
    ran = cli(capsys, *argv, "--out", str(out))
    assert ran.code == 0
    before = ran.err.index("prepared object 1/1 tee:")
    assert before < ran.err.index("1/1 trials")  # before the first trial, not inside it
    again = cli(capsys, *argv, "--out", str(tmp_path / "again"))
    assert "preparing object" not in again.err  # cached by content
