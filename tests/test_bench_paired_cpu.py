"""benchmarks/bench_paired_cpu.py: one checkout against itself pairs every trial and finds the rows equal."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "benchmarks" / "bench_paired_cpu.py"


def test_a_checkout_against_itself_gives_identical_rows() -> None:
    out = subprocess.run(
        [sys.executable, str(BENCH), str(ROOT), str(ROOT), "--suite", "stable-pose", "--trials", "3"],
        capture_output=True,
        text=True,
        timeout=300,
        check=True,
        env=dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl")),
    )
    report = json.loads(out.stdout.strip().splitlines()[-1])
    assert report["benchmark"] == "paired_cpu"
    assert report["trials"] == 3
    assert report["rows_identical"] is True
    assert report["trials_differing"] == []
    assert report["cpu_s_mean_before"] > 0
    assert report["cpu_s_mean_after"] > 0
    assert out.stderr.count("CPU s") == 3  # one progress line a trial


def test_a_directory_without_a_package_is_refused(tmp_path: Path) -> None:
    out = subprocess.run(
        [sys.executable, str(BENCH), str(tmp_path), str(ROOT), "--trials", "1"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert out.returncode == 2
    assert "holds no placebench package" in out.stderr
    assert "Traceback" not in out.stderr


def test_nan_equals_nan_in_the_row_comparison() -> None:
    sys.path.insert(0, str(BENCH.parent))
    try:
        from bench_paired_cpu import _same
    finally:
        sys.path.remove(str(BENCH.parent))
    assert _same(float("nan"), float("nan"))  # a missing measurement is missing in both
    assert not _same(1.0, 2.0)
    assert _same("a", "a")
