"""The numeric libraries' one-thread environment of a trial's process (runner/threads.py)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from placebench.runner.threads import SINGLE_THREAD, single_thread_environment


def test_unset_thread_counts_are_set_to_one_and_set_ones_are_kept(monkeypatch: pytest.MonkeyPatch) -> None:
    for key in SINGLE_THREAD:
        monkeypatch.delenv(key, raising=False)
    monkeypatch.setenv("OMP_NUM_THREADS", "3")
    single_thread_environment()
    assert os.environ["OMP_NUM_THREADS"] == "3"
    assert all(os.environ[key] == "1" for key in SINGLE_THREAD if key != "OMP_NUM_THREADS")


def test_the_module_loads_before_numpy() -> None:
    """A benchmark sets the environment before NumPy reads it: importing the module loads no NumPy."""
    code = "import sys, placebench.runner.threads; print('numpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
