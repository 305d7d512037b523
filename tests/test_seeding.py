"""Trial seeds."""

from __future__ import annotations

import pytest

from placebench.seeding import suite_key, trial_rng, trial_seed


def test_seeds_depend_on_master_suite_and_index_only() -> None:
    assert trial_seed(0, "basic", 3) == trial_seed(0, "basic", 3)
    seeds = {trial_seed(0, "basic", i) for i in range(100)}
    assert len(seeds) == 100
    assert trial_seed(0, "basic", 3) != trial_seed(1, "basic", 3)
    assert trial_seed(0, "basic", 3) != trial_seed(0, "clutter", 3)
    assert trial_rng(5, "x", 2).random() == trial_rng(5, "x", 2).random()


def test_suite_key_is_stable_across_processes() -> None:
    # Python's salted hash() must not be used: another process derives the same seed.
    assert suite_key("basic") != suite_key("clutter")
    import subprocess
    import sys

    code = "from placebench.seeding import trial_seed; print(trial_seed(7, 'basic', 11))"
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    assert int(out) == trial_seed(7, "basic", 11)


def test_negative_seeds_are_refused() -> None:
    with pytest.raises(ValueError, match=">= 0"):
        trial_seed(-1, "basic", 0)
