"""Reports, regression gates, nightly configurations and the command line's last resorts."""

from __future__ import annotations

import base64
import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from placebench import cli as cli_module
from tests.faults.helpers import cli, copy_run, refused

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("report") / "run"
    assert (
        cli_module.main(
            ["run", "--suite", "stable-pose", "--trials", "2", "--workers", "1", "-q", "--out", str(out)]
        )
        == 0
    )
    return out


def _edit_table(out: Path, **columns: object) -> None:
    table = pd.read_parquet(out / "trials.parquet")
    for key, value in columns.items():
        table[key] = value
    table["outcome"] = "failure"
    table.to_parquet(out / "trials.parquet", index=False)


def test_report_of_a_directory_that_is_not_a_run(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "empty").mkdir()
    refused(
        capsys,
        tmp_path,
        "report",
        str(tmp_path / "empty"),
        "--out",
        str(tmp_path / "r"),
        match="is not a placebench result directory: no trials.parquet, summary.json",
    )
    refused(
        capsys,
        tmp_path,
        "report",
        str(tmp_path / "missing"),
        "--out",
        str(tmp_path / "r"),
        match="missing is not a placebench result directory",
    )


@pytest.mark.parametrize(
    ("text", "match"), [("{", r"summary\.json is damaged"), ("[1, 2]", "is not a placebench summary")]
)
def test_report_of_a_damaged_summary(
    text: str, match: str, run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = copy_run(run_dir, tmp_path)
    (out / "summary.json").write_text(text)
    refused(capsys, tmp_path, "report", str(out), "--out", str(tmp_path / "r"), match=match)


@pytest.mark.parametrize("path", ["/etc/hostname", "../../../../etc/hostname"])
def test_report_never_embeds_a_file_outside_the_run(
    path: str, run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = copy_run(run_dir, tmp_path)
    _edit_table(out, image_start=path)
    assert cli(capsys, "report", str(out), "--out", str(tmp_path / "r")).code == 0
    page = (tmp_path / "r" / "index.html").read_text()
    secret = Path("/etc/hostname").read_bytes() if Path("/etc/hostname").is_file() else b"x"
    assert base64.b64encode(secret).decode() not in page
    assert "image_start not embedded: not a file inside the run directory" in page


def test_report_escapes_what_it_puts_into_html(
    run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = copy_run(run_dir, tmp_path)
    evil = "<script>alert(1)</script>"
    _edit_table(out, object=evil, message=evil)
    summary = json.loads((out / "summary.json").read_text())
    group = summary["groups"][0]
    group["metrics"][evil] = dict(group["metrics"]["stable_pose"])
    group["algorithms"]["stable_pose"] = evil
    (out / "summary.json").write_text(json.dumps(summary))
    assert cli(capsys, "report", str(out), "--out", str(tmp_path / "r")).code == 0
    page = (tmp_path / "r" / "index.html").read_text()
    assert "<script>" not in page
    assert "&lt;script&gt;" in page


def test_the_regression_gate_fails_when_nothing_was_compared(
    run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    ran = cli(capsys, "report", str(run_dir), "--out", str(tmp_path / "r"), "--fail-on-regression")
    assert ran.code == 1
    assert "regression gate FAILED: nothing was compared" in ran.err
    assert cli(capsys, "report", str(run_dir), "--out", str(tmp_path / "r")).code == 0  # no gate, no failure


def test_a_baseline_of_another_benchmark_version_is_refused(
    run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    old = copy_run(run_dir, tmp_path, "old")
    summary = json.loads((old / "summary.json").read_text())
    (old / "summary.json").write_text(json.dumps({**summary, "benchmark_version": 1}))
    refused(
        capsys,
        tmp_path,
        "report",
        str(run_dir),
        "--out",
        str(tmp_path / "r"),
        "--baseline",
        str(old),
        match="cannot compare results of different benchmark versions",
    )


NIGHTLY = {
    "gate as a word": (
        'fail_on_regression = "no"\n[[suites]]\nname = "basic"\n',
        r"fail_on_regression must be true or false, got 'no'",
    ),
    "workers as a word": (
        'workers = "two"\n[[suites]]\nname = "basic"\n',
        r"workers must be an integer >= 1, got 'two'",
    ),
    "no workers": ("workers = 0\n[[suites]]\nname = 'basic'\n", r"workers must be an integer >= 1, got 0"),
    "suite as a path": ('[[suites]]\nname = "../../x"\n', r"--suite takes a suite name"),
    "unknown suite": ('[[suites]]\nname = "kitchen"\n', r"Unknown suite 'kitchen'"),
    "unknown key": ('colour = 1\n[[suites]]\nname = "basic"\n', r"unknown key\(s\) \['colour'\]"),
    "no suites": ('results = "r"\n', r"needs at least one \[\[suites\]\] table"),
    "no trials": ('[[suites]]\nname = "basic"\ntrials = 0\n', r"#1: trials must be an integer >= 1, got 0"),
    "bad algorithm": (
        '[[suites]]\nname = "basic"\nalgo = ["stable_pose=psychic"]\n',
        r"Unknown stable_pose algorithm 'psychic'",
    ),
    "algo as text": (
        '[[suites]]\nname = "basic"\nalgo = "stable_pose=bbox"\n',
        r"algo must be a list of 'stage=name' strings",
    ),
    "a suite twice": ('[[suites]]\nname = "basic"\n[[suites]]\nname = "basic"\n', r"a suite is listed twice"),
    "results as a number": ('results = 5\n[[suites]]\nname = "basic"\n', r"results must be a directory name"),
    "malformed": ("[[suites]\n", r"cannot read the nightly configuration"),
}


@pytest.mark.parametrize("case", list(NIGHTLY))
def test_a_bad_nightly_configuration_is_named_before_any_suite(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text, match = NIGHTLY[case]
    config = tmp_path / "nightly.toml"
    config.write_text(text)
    ran = refused(capsys, tmp_path, "nightly", "--config", str(config), match=match)
    assert str(config) in ran.err or "Unknown" in ran.err
    assert not (tmp_path / "results").exists()


def test_a_missing_nightly_configuration_is_named(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    refused(
        capsys, tmp_path, "nightly", "--config", str(tmp_path / "none.toml"), match=r"none\.toml: cannot read"
    )


def test_rendering_without_opengl_says_how_to_get_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import mujoco

    def no_gl(*args: object, **kwargs: object) -> None:
        raise RuntimeError("invalid value for environment variable MUJOCO_GL: nonsense")

    monkeypatch.setattr(mujoco, "Renderer", no_gl)
    argv = [
        "scene",
        "--suite",
        "basic",
        "--trial",
        "0",
        "--out",
        str(tmp_path / "s.xml"),
        "--image",
        str(tmp_path / "s.png"),
    ]
    ran = refused(capsys, tmp_path, *argv, match=r"rendering needs an OpenGL context.*MUJOCO_GL=egl")
    assert not (tmp_path / "s.png").exists()
    assert ran.err.count("\n") <= 2


def test_an_internal_error_is_one_line_and_a_log_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from placebench.cli import explore

    def bug(args: object) -> int:
        return 1 // 0

    monkeypatch.setattr(explore, "_version", bug)
    monkeypatch.setenv("PLACEBENCH_LOG_DIR", str(tmp_path / "logs"))
    ran = cli(capsys, "version")
    assert ran.code == 3
    assert ran.err.startswith("placebench: internal error: ZeroDivisionError")
    logs = list((tmp_path / "logs").glob("crash-*.log"))
    assert len(logs) == 1
    assert str(logs[0]) in ran.err
    assert "Traceback (most recent call last)" in logs[0].read_text()
    with pytest.raises(ZeroDivisionError):
        cli_module.main(["--debug", "version"])


def test_ctrl_c_in_a_command_is_status_130_without_traceback(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from placebench.cli import explore

    def interrupted(args: object) -> int:
        raise KeyboardInterrupt

    monkeypatch.setattr(explore, "_version", interrupted)
    ran = cli(capsys, "version")
    assert (ran.code, ran.err.strip()) == (130, "placebench: interrupted")


def test_a_closed_pipe_is_not_an_error() -> None:
    shell = f"{sys.executable} -m placebench list algorithms | head -n 1"
    done = subprocess.run(shell, shell=True, cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.stdout.strip().startswith("9 plug-in points")
    assert done.stderr == ""


def test_a_comparison_with_nothing_to_compare_renders_without_nan() -> None:
    from placebench.report.compare import format_comparisons, paired

    empty = pd.Series(dtype=bool)
    text = format_comparisons([("all", paired("thesis", "bbox", empty, empty))], None, "placing")
    assert "no trial has placing" in text
    assert "nan" not in text


def test_a_run_asking_for_images_without_opengl_is_refused_before_any_trial(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import mujoco

    def no_gl(*args: object, **kwargs: object) -> None:
        raise RuntimeError("Failed to initialize EGL")

    monkeypatch.setattr(mujoco, "Renderer", no_gl)
    out = tmp_path / "out"
    argv = ["run", "--suite", "stable-pose", "--trials", "1", "--images", "all", "--out", str(out), "-q"]
    refused(
        capsys,
        out,
        *argv,
        match=r"OpenGL context, which could not be made \(RuntimeError: Failed to initialize EGL\)",
    )


def test_a_baseline_measured_with_another_depth_backend_is_refused(
    run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    current, old = copy_run(run_dir, tmp_path, "current"), copy_run(run_dir, tmp_path, "old")
    for path, backend in ((current, "render"), (old, "raycast")):
        summary = json.loads((path / "summary.json").read_text())
        (path / "summary.json").write_text(json.dumps({**summary, "depth_backend": [backend]}))
    argv = ["report", str(current), "--out", str(tmp_path / "r"), "--baseline", str(old)]
    refused(capsys, tmp_path, *argv, match=r"different depth backends \(current: render, old: raycast\)")
