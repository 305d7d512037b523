"""The versions stored with every row: the package, MuJoCo, Python and the checkout's commit."""

from __future__ import annotations

import platform
import subprocess
from pathlib import Path

import mujoco

from placebench import __version__


def git_revision() -> str:
    """The checkout's git revision (with ``-dirty`` for local changes), or "" outside git."""
    root = Path(__file__).resolve().parents[1]
    try:
        rev = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "--short=12", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
        )
        if rev.returncode != 0:
            return ""
        dirty = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=5,
        )
        return rev.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return ""


def versions() -> dict[str, str]:
    """Versions stored with every row."""
    return {
        "placebench_version": __version__,
        "mujoco_version": mujoco.__version__,
        "python_version": platform.python_version(),
        "git_revision": git_revision(),
    }
