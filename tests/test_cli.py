"""The command line."""

from __future__ import annotations

import subprocess
import sys

import pytest

from placebench.cli import main


def test_demo_runs_and_reports(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "--x", "0.5", "--y", "0.0", "--yaw", "0.0", "--torso", "0.3"]) == 0
    out = capsys.readouterr().out
    for word in ("base", "torso", "head", "arm", "gripper", "done"):
        assert f"\n{word}" in "\n" + out, out
    assert "reached=True" in out


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["version"]) == 0
    assert "MuJoCo" in capsys.readouterr().out


def test_bad_arguments_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "--side", "middle"]) == 2
    assert "invalid choice: 'middle'" in capsys.readouterr().err


def test_driver_errors_become_exit_code_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "--torso", "0.9"]) == 2
    assert "outside its range" in capsys.readouterr().err


def test_console_script_module_entry() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "placebench", "version"], capture_output=True, text=True, check=True
    )
    assert "placebench" in proc.stdout


def test_list_suites_and_objects(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["list", "suites"]) == 0
    out = capsys.readouterr().out
    assert "basic" in out
    assert "clutter" in out
    assert main(["list", "objects"]) == 0
    out = capsys.readouterr().out
    assert "mug" in out
    assert "complex" in out
    assert "procedural-SEED" in out


def test_scene_writes_mjcf_and_image(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    xml = tmp_path / "t.xml"
    png = tmp_path / "t.png"
    code = main(["scene", "--suite", "basic", "--trial", "2", "--out", str(xml), "--image", str(png)])
    assert code == 0
    assert xml.read_text().startswith("<mujoco")
    assert png.stat().st_size > 1000
    import mujoco

    model = mujoco.MjModel.from_xml_path(str(xml))
    assert model.key("start").id >= 0


def test_scene_with_unknown_suite_exits_2(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scene", "--suite", "kitchen", "--trial", "0", "--out", str(tmp_path / "x.xml")]) == 2
    assert "Valid choices: basic" in capsys.readouterr().err
