"""Benchmark version 2: verdicts that cannot be gamed and do not depend on the machine."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from placebench.config import load_suite
from placebench.constants import BENCHMARK_VERSION
from placebench.evaluation.acceptance import DENOMINATOR_RULE, acceptance_table
from placebench.evaluation.stable_pose_judge import judge_resting, judge_resting_v1
from placebench.evaluation.trial_row import machine_measurements
from placebench.exceptions import VersionMismatchError
from placebench.outcomes import FailureReason, Stage
from placebench.pipeline.algorithms import Algorithms
from placebench.report.compare import compare_table
from placebench.report.regression import changes
from placebench.robot.capture_noise import CaptureNoise
from placebench.runner.isolation import TrialLimits, run_isolated
from placebench.runner.suite_runner import RunOptions, run_suite
from placebench.runner.trial import run_trial
from placebench.runner.trial_spec import TrialSpec
from placebench.scene.physical_object import named_physical

PLUGINS = "tests.plugins.scenarios"
#: Columns that describe the machine or the checkout, not the trial.
STAMPS = ("git_revision", "placebench_version", "mujoco_version", "python_version")


def _spec(suite: str, trial: int, *choices: str, overrides: tuple[str, ...] = ()) -> TrialSpec:
    return TrialSpec(load_suite(suite, list(overrides)), trial, 0, Algorithms().with_choices(list(choices)))


def test_the_benchmark_version_is_2() -> None:
    assert BENCHMARK_VERSION == 2


# -- invalid outputs are a failure, not a verdict ---------------------------------------------------


def test_a_nan_stable_pose_is_an_invalid_output_in_the_robot_free_suite() -> None:
    row = run_trial(_spec("stable-pose", 0, f"stable_pose={PLUGINS}:NanPose")).row
    assert row["stable_pose"] is False
    assert row["failure_reason"] == FailureReason.INVALID_OUTPUT.value
    assert "not finite" in row["message"]
    assert "stable_pose_drift_deg" not in row  # never judged


def test_a_nan_stable_pose_is_an_invalid_output_in_a_full_trial() -> None:
    row = run_trial(_spec("basic", 0, f"stable_pose={PLUGINS}:NanPose")).row
    assert row["failure_stage"] == Stage.STABLE_POSE.value
    assert row["failure_reason"] == FailureReason.INVALID_OUTPUT.value
    assert row["stable_pose"] is False
    assert row["object_model"] is True
    assert row["placing"] is False


# -- denominators count every attempt ---------------------------------------------------------------


def test_a_plug_in_that_raises_on_some_objects_keeps_them_in_the_denominator(tmp_path: Path) -> None:
    overrides = ("objects.set='named'", "objects.names=['wood_cube', 'tomato_soup_can', 'banana']")
    result = run_suite(
        RunOptions(
            "stable-pose",
            tmp_path / "run",
            trials=6,
            workers=1,
            algorithms=(f"stable_pose=thesis,{PLUGINS}:RaisesOnSome",),
            overrides=overrides,
        )
    )
    table = result.table
    raising = table[table["algo_stable_pose"].str.endswith("RaisesOnSome")]
    assert (raising["outcome"] == "error").any()  # it did raise on some objects
    groups = {g["algorithms"]["stable_pose"]: g["metrics"]["stable_pose"] for g in result.summary["groups"]}
    honest, crashing = groups["thesis"], groups[f"{PLUGINS}:RaisesOnSome"]
    assert honest["trials"] == crashing["trials"] == 6  # the crashes stay in the denominator
    assert crashing["successes"] <= honest["successes"]
    assert "denominator" in crashing
    assert DENOMINATOR_RULE in acceptance_table(result.summary)


def test_a_hang_is_charged_to_its_stage_and_keeps_what_was_judged_before() -> None:
    row = run_isolated(_spec("basic", 0, f"stable_pose={PLUGINS}:Hangs"), TrialLimits(time_limit=15.0))
    assert row["failure_reason"] == FailureReason.TIMEOUT.value
    assert row["failure_stage"] == Stage.STABLE_POSE.value
    assert row["object_model"] is True  # judged before the hang, sent before it, kept
    assert row["stable_pose"] is False
    assert row["placing"] is False


def test_a_crash_is_charged_to_its_stage() -> None:
    row = run_isolated(_spec("basic", 0, f"find_surface={PLUGINS}:Segfaults"), TrialLimits(time_limit=120.0))
    assert row["outcome"] == "error"
    assert row["failure_stage"] == Stage.FIND_SURFACE.value
    assert "SIGSEGV" in row["message"]
    assert row["surface_detection"] is False
    assert row["object_model"] is True
    assert "stable_pose" in row  # judged when stage 2 ended, before the crash


def test_a_run_where_every_trial_crashed_is_still_summarized() -> None:
    from placebench.evaluation.acceptance import summarize

    table = pd.DataFrame(
        {"trial": [0, 1], "algo_place": ["thesis"] * 2, "outcome": ["error"] * 2, "placing": [False] * 2}
    )
    metrics = summarize(table, "basic")["groups"][0]["metrics"]
    assert metrics["placing"]["trials"] == 2
    assert metrics["placing"]["successes"] == 0
    assert "placing_simple" not in metrics  # the object class of a trial that never got a scene is unknown
    assert DENOMINATOR_RULE in acceptance_table(summarize(table, "basic"))


# -- a robot-free check that predicts placing -------------------------------------------------------


def test_a_can_on_its_side_passes_version_1_and_fails_version_2() -> None:
    can = named_physical("tomato_soup_can")
    side = np.array([1.0, 0.0, 0.0])  # the object frame's z is the can's axis
    v1 = judge_resting_v1(can, side, np.random.default_rng(0))
    v2 = judge_resting(can, side, np.random.default_rng(0))
    assert v1.success  # set down exactly, it does not roll
    assert not v2.success  # released as a robot releases it, it rolls away
    standing = judge_resting(can, np.array([0.0, 0.0, -1.0]), np.random.default_rng(0))
    assert standing.success
    assert math.degrees(standing.drift) < 10.0


def test_a_plug_in_that_lays_cans_on_their_side_is_marked_wrong() -> None:
    row = run_trial(
        _spec(
            "stable-pose",
            0,
            f"stable_pose={PLUGINS}:OnItsSide",
            overrides=("objects.set='named'", "objects.names=['tomato_soup_can']"),
        )
    ).row
    assert row["stable_pose"] is False
    assert row["failure_reason"] in (
        FailureReason.WRONG_POSE.value,
        FailureReason.UNSTABLE_AFTER_RELEASE.value,
    )


# -- no wall clock in a verdict ---------------------------------------------------------------------


def test_the_same_trials_beside_busy_processes_give_identical_rows(tmp_path: Path) -> None:
    def run(out: Path) -> pd.DataFrame:
        result = run_suite(RunOptions("basic", out, trials=1, workers=1))
        return result.table.sort_values("trial").reset_index(drop=True)

    idle = run(tmp_path / "idle")
    busy = [
        subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(3)
    ]  # more busy processes than cores
    try:
        loaded = run(tmp_path / "loaded")
    finally:
        for p in busy:
            p.kill()
    measured = set(machine_measurements(idle.columns))
    columns = [c for c in idle.columns if c not in measured and not c.startswith(STAMPS)]
    pd.testing.assert_frame_equal(idle[columns], loaded[columns])


# -- common random numbers --------------------------------------------------------------------------


def test_each_capture_draws_its_own_noise() -> None:
    def draws(extra_in_a: int) -> tuple[float, float]:
        noise = CaptureNoise(np.random.SeedSequence(7))
        noise.begin("a")
        first = noise.next().random()
        for _ in range(extra_in_a):
            noise.next()
        noise.begin("b")
        return first, noise.next().random()

    assert draws(0) == draws(5)  # more views in stage a change nothing in stage b
    # A stage run again (Module 1 after a hand-over) draws new noise, not its first run's again.
    noise = CaptureNoise(np.random.SeedSequence(7))
    noise.begin("a")
    once = noise.next().random()
    noise.begin("b")
    noise.begin("a")
    assert noise.next().random() != once


def test_a_change_in_the_placer_leaves_the_other_stages_as_they_were() -> None:
    base = run_trial(_spec("basic", 3)).pipeline
    changed = run_trial(_spec("basic", 3, f"place={PLUGINS}:OneViewPlacer")).pipeline
    assert base is not None
    assert changed is not None
    before = [(r.stage, r.sim_time, r.success) for r in base.records if r.stage is not Stage.PLACE]
    after = [(r.stage, r.sim_time, r.success) for r in changed.records if r.stage is not Stage.PLACE]
    assert before == after


# -- results of different versions are never compared ----------------------------------------------


def _summary(version: int) -> dict:
    metrics = {"placing": {"successes": 5, "trials": 10, "rate": 0.5, "ci_low": 0.2, "ci_high": 0.8}}
    return {
        "benchmark_version": version,
        "suite": "basic",
        "groups": [{"algorithms": {}, "metrics": metrics}],
    }


def test_regressions_refuse_another_version() -> None:
    assert changes(_summary(2), _summary(2)) is not None
    with pytest.raises(VersionMismatchError, match=r"version 1.*version 2"):
        changes(_summary(1), _summary(2))


def test_compare_refuses_rows_of_two_versions() -> None:
    table = pd.DataFrame(
        {"trial": [0, 0], "algo_site": ["a", "b"], "placing": [True, False], "benchmark_version": [1, 2]}
    )
    with pytest.raises(VersionMismatchError):
        compare_table(table, "site")


def test_report_refuses_another_version_with_a_clear_message(tmp_path: Path) -> None:
    dirs = []
    for version in (1, 2):
        d = tmp_path / f"v{version}"
        d.mkdir()
        (d / "summary.json").write_text(json.dumps(_summary(version)))
        pd.DataFrame({"trial": [0], "outcome": ["success"], "placing": [True]}).to_parquet(
            d / "trials.parquet"
        )
        dirs.append(str(d))
    done = subprocess.run(
        [sys.executable, "-m", "placebench", "report", *dirs, "--out", str(tmp_path / "rep")],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2
    assert "different benchmark versions" in done.stderr
    assert "Traceback" not in done.stderr
