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


def test_bad_arguments_exit_2() -> None:
    with pytest.raises(SystemExit) as exc:
        main(["demo", "--side", "middle"])
    assert exc.value.code == 2


def test_driver_errors_become_exit_code_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "--torso", "0.9"]) == 2
    assert "outside its range" in capsys.readouterr().err


def test_console_script_module_entry() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "placebench", "version"], capture_output=True, text=True, check=True
    )
    assert "placebench" in proc.stdout
