"""The robot-free stable-pose benchmark: judge, table and summary."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from placebench.cli import main
from placebench.evaluation.stable_pose_benchmark import InputCondition, run_benchmark, summarize
from placebench.evaluation.stable_pose_judge import face_in_truth, judge_resting
from placebench.evaluation.statistics import wilson
from placebench.scene.ground_truth import stable_poses
from placebench.scene.physical_object import named_physical


def test_wilson_interval() -> None:
    r = wilson(7, 10)
    assert r.rate == pytest.approx(0.7)
    assert r.ci_low == pytest.approx(0.3968, abs=1e-3)
    assert r.ci_high == pytest.approx(0.8922, abs=1e-3)
    assert wilson(0, 5).ci_low == 0.0
    assert math.isnan(wilson(0, 0).rate)
    with pytest.raises(ValueError, match="successes"):
        wilson(6, 5)


def test_the_wilson_interval_holds_its_own_rate_at_none_and_at_every_success() -> None:
    """Rounding put the bounds 6e-17 inside 0 and 1 (``wilson(0, 3)``, ``wilson(10, 10)``)."""
    for n in range(1, 301):
        for k in range(n + 1):
            r = wilson(k, n)
            assert 0.0 <= r.ci_low <= r.rate <= r.ci_high <= 1.0, (k, n)
        assert wilson(0, n).ci_low == 0.0
        assert wilson(n, n).ci_high == 1.0


def test_judge_tells_stable_from_unstable_faces() -> None:
    box = named_physical("sugar_box")  # 38 x 89 x 175 mm
    rng = np.random.default_rng(0)
    assert judge_resting(box, np.array([1.0, 0.0, 0.0]), rng).success  # on a large face
    edge = judge_resting(box, np.array([1.0, 1.0, 0.0]), rng)  # balanced on an edge: falls
    assert not edge.success
    assert edge.drift > np.radians(10.0)
    can = named_physical("tomato_soup_can")
    assert face_in_truth(np.array([0.0, 0.0, -1.0]), stable_poses(can))
    assert not face_in_truth(np.array([1.0, 0.0, 0.0]), stable_poses(can))


def test_benchmark_table_and_summary() -> None:
    # Not the 5 cm wood cube: its 7.75 cm fingers reach past it in most grasps, so whether any
    # face is spared depends on the grasp drawn (`thesis` finds none in 3 of 5 draws).
    table = run_benchmark(["sugar_box", "tomato_soup_can"], ["thesis", "oracle"], [InputCondition.PERFECT])
    assert len(table) == 4
    for col in (
        "object",
        "class",
        "condition",
        "algorithm",
        "success",
        "face_in_truth",
        "time_ms",
        "support_normal_x",
        "support_normal_y",
        "support_normal_z",
    ):
        assert col in table.columns
    assert table["success"].all()
    summary = summarize(table)
    assert summary["suite"] == "stable-pose"
    thesis = next(g for g in summary["groups"] if g["algorithms"]["stable_pose"] == "thesis")
    m = thesis["metrics"]["stable_pose"]
    assert (m["successes"], m["trials"], m["target"], m["met"]) == (2, 2, 0.7, True)
    assert set(thesis["by_class"]) == {"simple"}


def test_a_row_depends_on_neither_the_other_algorithms_nor_the_objects_order() -> None:
    # Each algorithm is judged with the same draws: alone or after another, its rows are equal.
    objects, perfect = ["tuna_can", "sugar_box"], [InputCondition.PERFECT]
    cols = ["object", "success", "drift_deg", "support_normal_x", "support_normal_y", "support_normal_z"]
    alone = run_benchmark(objects, ["tipping"], perfect)
    after = run_benchmark(objects, ["thesis", "tipping"], perfect)
    after = after[after["algorithm"] == "tipping"].reset_index(drop=True)
    assert len(alone) == 2
    assert alone[cols].equals(after[cols])
    # Nor on its place in the list of objects.
    later = run_benchmark(["wood_cube", "sugar_box"], ["tipping"], perfect)
    assert later[cols].iloc[[1]].reset_index(drop=True).equals(alone[cols].iloc[[1]].reset_index(drop=True))


def test_cli_writes_table_and_summary(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(
        [
            "stable-pose",
            "--out",
            str(tmp_path),
            "--objects",
            "wood_cube",
            "--algo",
            "thesis,bbox",
            "--conditions",
            "perfect",
            "-q",
        ]
    )
    assert code == 0
    assert (tmp_path / "stable_pose.parquet").is_file()
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert len(summary["groups"]) == 2
    out = capsys.readouterr().out
    assert "thesis" in out
    assert "95% CI" in out


def test_the_rows_are_the_same_for_any_number_of_workers(tmp_path) -> None:
    tables = []
    for workers in ("1", "2"):
        out = tmp_path / workers
        args = ["stable-pose", "--out", str(out), "--objects", "sugar_box,tuna_can,mug"]
        assert (
            main([*args, "--algo", "thesis,tipping", "--conditions", "perfect", "--workers", workers, "-q"])
            == 0
        )
        tables.append(pd.read_parquet(out / "stable_pose.parquet").drop(columns="time_ms"))
        assert json.loads((out / "summary.json").read_text())["workers"] == int(workers)
    assert len(tables[0]) == 6
    assert list(tables[0]["object"]) == ["sugar_box"] * 2 + ["tuna_can"] * 2 + ["mug"] * 2  # in order
    pd.testing.assert_frame_equal(tables[0], tables[1])


def test_cli_rejects_unknown_algorithms_and_objects(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["stable-pose", "--out", str(tmp_path), "--algo", "magic"]) == 2
    assert "Valid choices" in capsys.readouterr().err
    assert main(["stable-pose", "--out", str(tmp_path), "--objects", "teapot"]) == 2


def test_list_algorithms(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["list", "algorithms"]) == 0
    out = capsys.readouterr().out
    for point in ("model_object", "stable_pose", "find_surface", "approach", "place", "site", "planner"):
        assert f"\n{point}  (subclass placebench." in out
    assert " *thesis " in out  # the default is marked
    assert "ORACLE" in out


def test_a_custom_plugin_is_picked_up_by_module_and_class(
    tmp_path, capsys: pytest.CaptureFixture[str]
) -> None:
    from placebench.pipeline.catalog import STABLE_POSE

    cls = STABLE_POSE.get("tests.plugins.my_poses:LowestCom")
    assert cls.name == "lowest-com"
    code = main(
        [
            "stable-pose",
            "--out",
            str(tmp_path),
            "--objects",
            "sugar_box",
            "--algo",
            "tests.plugins.my_poses:LowestCom",
            "--conditions",
            "perfect",
            "-q",
        ]
    )
    assert code == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    group = summary["groups"][0]
    assert group["algorithms"]["stable_pose"] == "tests.plugins.my_poses:LowestCom"
    assert group["metrics"]["stable_pose"]["successes"] == 1  # the sugar box lies on a large face
