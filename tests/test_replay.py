"""Recordings, replay, video, show and rerun of real trials (issue: watch, replay and debug any trial).

One small ``clutter`` run (3 trials, seed 0, every recording kept) is shared by the module: its
trial 1 (an object released onto a clutter item) is the failed trial the tests replay, render,
show and run again. (``basic`` places its first seven trials since the arm servos are damped.)
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import mujoco
import numpy as np
import pytest

from placebench.cli import main
from placebench.outcomes import Stage
from placebench.replay.rerun import compare_rows, rerun
from placebench.replay.run_directory import RunDirectory, RunDirectoryError
from placebench.replay.timeline import release_time, stage_spans
from placebench.replay.trial_summary import describe
from placebench.replay.video import VideoOptions, frame_indices, read_frame_count, write_video
from placebench.runner.suite_runner import RunOptions, run_suite
from placebench.runner.trial_spec import ArtifactPolicy
from placebench.scene.trial_scene import HELD_BODY
from placebench.sim.recording import Recording

#: The failed trial of ``clutter`` seed 0's first three (released, rests on clutter).
FAILED = 1


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("replay") / "clutter"
    result = run_suite(RunOptions("clutter", out, trials=3, workers=2, record=ArtifactPolicy.ALL))
    assert result.table.loc[FAILED, "outcome"] != "success", "the chosen trial must fail"
    return out


def test_every_trial_keeps_a_small_recording_and_a_log(run_dir: Path) -> None:
    run = RunDirectory(run_dir)
    for tid, row in run.rows.items():
        path = run.recording_path(tid)
        assert row["recording"] == f"recordings/{path.name}"
        assert path.stat().st_size == row["recording_bytes"] < 1024**2  # the 1 MB budget
        recording = run.recording(tid)
        # 30 Hz over the whole simulated trial, and the final state.
        assert abs(recording.frames - row["sim_total"] * 30) <= 3
        log = run.log_path(tid).read_text()
        for stage in Stage.PREPARE, Stage.MODEL_OBJECT, Stage.PLACE:
            assert f"{stage.value} started" in log
            assert f"{stage.value} ended" in log
        assert f"outcome {row['outcome']}" in log


def test_a_recorded_trial_replays_to_its_final_pose_within_a_millimetre(run_dir: Path) -> None:
    run = RunDirectory(run_dir)
    for tid, row in run.rows.items():
        recording = run.recording(tid)
        model = run.scene(tid).model  # rebuilt from the trial's seed, not stored
        data = mujoco.MjData(model)
        body = model.body(HELD_BODY).id
        final = np.array([row[f"final_pos_{a}"] for a in "xyz"])
        recording.apply(model, data, -1)
        assert np.linalg.norm(data.xpos[body] - final) < 1e-3
        if row["outcome"] == "success":  # placed, so at rest: the sample before is as close
            recording.apply(model, data, recording.frames - 2)  # as float32 allows (an object
            assert np.linalg.norm(data.xpos[body] - final) < 1e-3  # left in the hand may swing)
        # The object is at its start in the first frame: it moved on the way.
        recording.apply(model, data, 0)
        assert np.linalg.norm(data.xpos[body] - final) > 0.2


def test_the_recording_holds_the_stages_and_their_products(run_dir: Path) -> None:
    run = RunDirectory(run_dir)
    tid = run.trial_id(FAILED)
    recording = run.recording(tid)
    spans = {s.stage: s for s in stage_spans(recording)}
    assert list(spans) == [s.value for s in Stage if s not in (Stage.JUDGE, Stage.TRIAL)]
    assert spans["stable_pose"].facts["candidates"] >= 1
    assert len(spans["stable_pose"].facts["chosen_normal_tool"]) == 3
    assert "surface_height_m" in spans["find_surface"].facts
    assert len(spans["approach"].facts["base_goal"]) == 2
    place = spans["place"].facts
    assert {"site", "roll_deg", "release_time_s"} <= set(place)
    assert release_time(recording) == pytest.approx(place["release_time_s"], abs=1e-3)
    row = recording.meta["row"]
    assert row["failure_reason"] == run.row(tid)["failure_reason"]
    assert [row[f"intended_pos_{a}"] for a in "xyz"] == [run.row(tid)[f"intended_pos_{a}"] for a in "xyz"]
    for a, b in zip(list(spans.values()), list(spans.values())[1:], strict=False):
        assert a.end <= b.start + 1e-6


def test_video_writes_a_playable_mp4_with_the_expected_frames(run_dir: Path, tmp_path: Path) -> None:
    run = RunDirectory(run_dir)
    tid = run.trial_id(FAILED)
    options = VideoOptions(speed=20.0)
    expected = len(frame_indices(run.recording(tid), options))
    path = tmp_path / "trial.mp4"
    assert write_video(run, tid, path, options) == expected
    assert read_frame_count(path) == expected  # decoded back: a playable file
    assert path.read_bytes()[4:8] == b"ftyp"


def test_show_and_rerun_reproduce_a_failed_trial(run_dir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    run = RunDirectory(run_dir)
    tid = run.trial_id(FAILED)
    stored = run.row(tid)
    text = describe(run, tid)
    assert stored["failure_reason"] in text
    assert stored["object"] in text
    assert "stages:" in text
    assert "log (" in text
    assert "outcome failure" in text
    result = rerun(run, tid)
    assert result.reproduced, result.differences
    assert result.row["failure_reason"] == stored["failure_reason"]
    assert result.row["final_pos_x"] == stored["final_pos_x"]  # bit for bit, in this process
    assert main(["show", str(run_dir), "--trial", str(FAILED)]) == 0
    assert stored["failure_reason"] in capsys.readouterr().out
    assert main(["rerun", str(run_dir), "--trial", str(FAILED)]) == 0
    assert "reproduced: every column" in capsys.readouterr().out


def test_show_names_what_the_held_object_struck(run_dir: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    run = RunDirectory(run_dir)
    tid = run.trial_id(FAILED)
    assert isinstance(run.row(tid)["object_struck"], str)  # every row has the column
    row = dict(run.row(tid), object_struck="shelf0")
    monkeypatch.setattr(run, "row", lambda _tid: row)
    assert "the object, while held, touched shelf0" in describe(run, tid)


def test_rerun_with_another_plug_in_lists_what_changed(
    run_dir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run = RunDirectory(run_dir)
    tid = run.trial_id(FAILED)
    result = rerun(run, tid, ["regrasp=handover"])
    changed = {d.column: (d.stored, d.now) for d in result.differences}
    assert changed["algo_regrasp"] == ("none", "handover")
    assert result.row["object"] == run.row(tid)["object"]  # the same scene
    assert main(["rerun", str(run_dir), "--trial", str(FAILED), "--algo", "regrasp=handover"]) == 0
    out = capsys.readouterr().out
    assert "outcome stored: failure" in out
    assert "changed:" in out
    assert "algo_regrasp: stored 'none', now 'handover'" in out
    assert main(["rerun", str(run_dir), "--trial", str(FAILED), "--algo", "regrasp=nonsense"]) == 2
    err = capsys.readouterr().err
    assert "nonsense" in err
    assert "handover" in err  # the valid names
    assert "Traceback" not in err


def test_rerun_names_the_columns_that_differ() -> None:
    stored = {"outcome": "failure", "rotation_deg": 38.3, "time_total": 3.0, "recording": "a"}
    now = {"outcome": "success", "rotation_deg": 38.3, "time_total": 9.0}
    assert [d.column for d in compare_rows(stored, now)] == ["outcome"]


def test_a_column_newer_than_the_stored_row_is_not_a_difference() -> None:
    stored = {"outcome": "success", "rotation_deg": 1.0}
    now = {"outcome": "success", "rotation_deg": 1.0, "object_struck": ""}
    assert [d.column for d in compare_rows(stored, now)] == ["object_struck"]
    assert compare_rows(stored, now, known=set(stored)) == ()
    # A column the run's version wrote, missing from this row only, is still compared.
    assert [d.column for d in compare_rows(stored, now, known={*stored, "object_struck"})] == [
        "object_struck"
    ]


def test_rerun_reproduces_a_stack_run_made_before_a_column_existed(run_dir: Path) -> None:
    run = RunDirectory(run_dir)
    tid = run.trial_id(FAILED)
    # As a run of `--stack thesis` made before the object_struck column: every row names the
    # stack, and none has the column.
    older = {
        t: {k: v for k, v in dict(r, stack="thesis").items() if k != "object_struck"}
        for t, r in run.rows.items()
    }
    run.__dict__["rows"] = older
    assert run.spec(tid).stack == "thesis"
    result = rerun(run, tid)
    assert result.reproduced, result.differences
    assert result.row["stack"] == "thesis"
    assert any("object_struck" in note for note in result.version_notes)


def test_the_commands_answer_missing_trials_and_recordings_clearly(
    run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["show", str(tmp_path), "--trial", "0"]) == 2
    assert "not a placebench run directory" in capsys.readouterr().err
    assert main(["show", str(run_dir), "--trial", "99"]) == 2
    assert "has trials 0 to 2" in capsys.readouterr().err
    copy = tmp_path / "copy"
    shutil.copytree(run_dir, copy)
    (copy / "recordings" / "g000-t000001.npz").unlink()
    assert main(["video", str(copy), "--trial", "1"]) == 2
    assert "--record all" in capsys.readouterr().err
    (copy / "recordings" / "g000-t000002.npz").write_bytes(b"garbage")
    with pytest.raises(RunDirectoryError, match="not a readable recording"):
        RunDirectory(copy).recording(RunDirectory(copy).trial_id(2))
    assert main(["view", str(copy), "--trial", "1"]) == 2  # no recording, whatever the display
    assert "no recording" in capsys.readouterr().err


def test_view_without_a_display_points_to_video(
    run_dir: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["view", str(run_dir), "--trial", str(FAILED)]) == 2
    assert f"placebench video {run_dir} --trial {FAILED}" in capsys.readouterr().err


def test_video_of_every_failure_from_the_command_line(
    run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert (
        main(
            [
                "video",
                str(run_dir),
                "--trials",
                "failures",
                "--out-dir",
                str(tmp_path),
                "--speed",
                "40",
                "--width",
                "160",
            ]
        )
        == 0
    )
    written = sorted(p.name for p in tmp_path.glob("*.mp4"))
    assert written == [f"g000-t{FAILED:06d}.mp4"]
    assert "wrote" in capsys.readouterr().out
    assert main(["video", str(run_dir)]) == 2  # neither --trial nor --trials


def test_a_recording_file_round_trips(run_dir: Path, tmp_path: Path) -> None:
    run = RunDirectory(run_dir)
    recording = run.recording(run.trial_id(0))
    path = tmp_path / "copy.npz"
    recording.save(path)
    again = Recording.load(path)
    assert np.array_equal(again.qpos, recording.qpos)
    assert again.events == recording.events
    assert again.meta == recording.meta


@pytest.mark.skipif(shutil.which("chromium") is None, reason="needs headless Chromium")
def test_the_report_with_clips_renders_in_headless_chromium(run_dir: Path, tmp_path: Path) -> None:
    page = tmp_path / "report"
    assert main(["report", str(run_dir), "--out", str(page)]) == 0
    text = (page / "index.html").read_text()
    assert text.count("<video ") == 1
    assert "data:video/mp4;base64," in text
    assert "Baseline: none" in text
    shot = tmp_path / "shot.png"
    subprocess.run(
        [
            "chromium",
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            f"--screenshot={shot}",
            "--window-size=1200,4000",
            (page / "index.html").as_uri(),
        ],
        check=True,
        capture_output=True,
        timeout=120,
    )
    from PIL import Image

    image = np.asarray(Image.open(shot).convert("RGB"))
    assert image.shape[:2] == (4000, 1200)
    assert image.std() > 20  # a page was drawn, not a blank one
