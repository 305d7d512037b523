"""Running the command line in-process and checking what a user sees."""

from __future__ import annotations

import re
import shutil
from dataclasses import dataclass
from pathlib import Path

import pytest
import trimesh

from placebench.cli import main

#: The stable-pose plug-ins that misbehave (importable in the trial processes).
FAULTY = "tests.plugins.faulty"
CRASHING = "tests.plugins.crashing"


@dataclass(frozen=True)
class Ran:
    """What one command printed and returned."""

    code: int
    out: str
    err: str


def cli(capsys: pytest.CaptureFixture[str], *argv: str) -> Ran:
    """Runs ``placebench ARGV`` in this process; fails on a traceback in its output."""
    code = main(list(argv))
    captured = capsys.readouterr()
    assert "Traceback (most recent call last)" not in captured.err + captured.out
    return Ran(code, captured.out, captured.err)


def refused(capsys: pytest.CaptureFixture[str], out: Path, *argv: str, match: str) -> Ran:
    """Runs a command that must be refused before its first trial: exit 2, ``match`` in stderr."""
    ran = cli(capsys, *argv)
    assert ran.code == 2, (ran.code, ran.err)
    assert re.search(match, ran.err), ran.err
    assert ran.err.startswith(("placebench: error:", "usage:")), ran.err
    assert not (out / "rows").exists()
    return ran


def write_mesh(mesh: trimesh.Trimesh, path: Path) -> Path:
    """Exports a mesh (the format from the suffix)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    mesh.export(path)
    return path


def good_box(path: Path, extents: tuple[float, float, float] = (0.05, 0.06, 0.1)) -> Path:
    """A box the gripper can hold, in metres."""
    return write_mesh(trimesh.creation.box(extents=extents), path)


def copy_run(run: Path, parent: Path, name: str = "run") -> Path:
    """A copy of a result directory under ``parent`` (for tests that damage it)."""
    return Path(shutil.copytree(run, parent / name))
