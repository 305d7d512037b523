"""``placebench diff``: two runs of the same trials, paired (gained, lost, McNemar)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from placebench.cli import main
from placebench.report.run_diff import NotPairedError, diff_runs
from placebench.runner.results import ResultStore

CONFIG = "# suite clutter, fully resolved\ntrials = {trials}\nseed = 0\n\n[clutter]\nlevels = [{level}]\n"


def fake_run(
    out: Path,
    placed: list[bool],
    *,
    level: int = 12,
    suite: str = "clutter",
    seed_of: int = 0,
    classes: tuple[str, ...] = ("simple", "complex"),
) -> Path:
    """A run directory of ``len(placed)`` rows, trial k placed where ``placed[k]``."""
    identity = {
        "benchmark_version": 2,
        "config": CONFIG.format(trials=len(placed), level=level),
        "groups": [{"approach": "room"}],
        "master_seed": 0,
        "suite": suite,
        "trials": len(placed),
    }
    out.mkdir(parents=True)
    (out / "run.json").write_text(json.dumps(identity))
    store = ResultStore(out)
    for k, ok in enumerate(placed):
        store.add(
            {
                "group": 0,
                "trial": k,
                "suite": suite,
                "master_seed": 0,
                "seed": 1000 + k + seed_of,
                "object": f"obj{k}",
                "object_class": classes[k % len(classes)],
                "outcome": "success" if ok else "failure",
                "failure_stage": "" if ok else "place",
                "failure_reason": "" if ok else "no_room",
                "placing": ok,
            }
        )
    return out


def test_the_diff_pairs_trials_and_lists_what_was_gained_and_lost(tmp_path: Path) -> None:
    a = fake_run(tmp_path / "a", [True, False, False, True, False, False])
    b = fake_run(tmp_path / "b", [True, True, True, False, False, True])
    diff = diff_runs(a, b, by="object_class")
    c = diff.overall
    assert (c.trials, c.both, c.only_a, c.only_b, c.neither) == (6, 1, 1, 3, 1)
    assert c.difference == pytest.approx(2 / 6)
    assert [t.trial for t in diff.gained] == [1, 2, 5]
    assert [t.trial for t in diff.lost] == [3]
    assert diff.lost[0].before == "success"
    assert diff.lost[0].after == "failure at place: no_room"
    groups = {value: comp for value, comp in diff.comparisons}
    assert groups["simple"].trials + groups["complex"].trials == 6
    assert groups["complex"].only_b == 2  # trials 1 and 5
    assert not diff.worse


def test_only_trials_both_runs_finished_are_paired(tmp_path: Path) -> None:
    a = fake_run(tmp_path / "a", [True, False, True, False])
    b = fake_run(tmp_path / "b", [True, True])  # stopped after two trials
    diff = diff_runs(a, b)
    assert diff.overall.trials == 2
    assert [t.trial for t in diff.gained] == [1]


def test_runs_of_different_trials_are_refused(tmp_path: Path) -> None:
    a = fake_run(tmp_path / "a", [True, False])
    with pytest.raises(NotPairedError, match=r"clutter\.levels \(\[12\] against \[20\]\)"):
        diff_runs(a, fake_run(tmp_path / "level", [True, False], level=20))
    with pytest.raises(NotPairedError, match="suite 'clutter' against 'basic'"):
        diff_runs(a, fake_run(tmp_path / "suite", [True, False], suite="basic"))
    with pytest.raises(NotPairedError, match="trial 0's seed differs"):
        diff_runs(a, fake_run(tmp_path / "seed", [True, False], seed_of=7))


def test_the_command_prints_the_pairs_and_gates_on_a_significant_loss(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    good = fake_run(tmp_path / "good", [True] * 12)
    worse = fake_run(tmp_path / "worse", [True, True] + [False] * 10)
    assert main(["diff", str(good), str(worse), "--json", str(tmp_path / "d.json")]) == 0
    out = capsys.readouterr().out
    assert "lost by B: 10" in out
    assert "trial    2 obj2" in out
    data = json.loads((tmp_path / "d.json").read_text())
    assert data["comparisons"][0]["only_a"] == 10
    assert data["comparisons"][0]["p_value"] == pytest.approx(2 / 1024)  # exact: 2 * 0.5 ** 10
    assert main(["diff", str(good), str(worse), "--fail-if-worse"]) == 1
    assert "B is worse than A" in capsys.readouterr().err
    assert main(["diff", str(worse), str(good), "--fail-if-worse"]) == 0  # better is not a failure


def test_bad_input_is_named_with_exit_status_two(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a = fake_run(tmp_path / "a", [True, False])
    assert main(["diff", str(a), str(tmp_path / "missing")]) == 2
    assert "is not a placebench run directory" in capsys.readouterr().err
    assert main(["diff", str(a), str(a), "--metric", "speed"]) == 2
    assert "Valid choices" in capsys.readouterr().err
    assert main(["diff", str(a), str(a), "--group-b", "3"]) == 2
    assert "has groups 0 to 0" in capsys.readouterr().err
    assert main(["diff", str(a), str(a), "--by", "colour"]) == 2
    err = capsys.readouterr().err
    assert "colour" in err
    assert "object_class" in err
    assert "Traceback" not in err


def test_every_printer_words_an_ending_the_same() -> None:
    import math

    import pandas as pd

    from placebench.outcomes import ending_text

    assert ending_text({"outcome": "success", "failure_stage": "", "failure_reason": ""}) == "success"
    failed = {"outcome": "failure", "failure_stage": "place", "failure_reason": "wrong_pose"}
    assert ending_text(failed) == "failure at place: wrong_pose"
    assert ending_text(pd.Series(failed)) == "failure at place: wrong_pose"
    assert ending_text({"outcome": "error", "failure_stage": math.nan}) == "error at ?: ?"
    assert ending_text({}) == "? at ?: ?"
