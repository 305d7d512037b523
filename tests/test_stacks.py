"""Named stacks (``stacks/*.toml``): whole algorithm choices by name in run, compare and nightly."""

from __future__ import annotations

from pathlib import Path

import pytest

from placebench.choices import InvalidChoiceError
from placebench.cli import main
from placebench.pipeline.algorithms import Algorithms
from placebench.pipeline.stacks import STACKS_DIR_ENV, StackError, load_stack, stack_names
from placebench.report.nightly import load_nightly
from placebench.runner.run_preparation import algorithm_groups, group_stacks
from placebench.runner.suite_runner import RunOptions, run_suite


def test_the_thesis_stack_is_exactly_the_defaults() -> None:
    assert {"thesis", "clutter-aware", "best"} <= set(stack_names())
    assert load_stack("thesis").algorithms() == Algorithms()
    aware = load_stack("clutter-aware").algorithms()
    assert (aware.approach, aware.site) == ("room", "clearance")


def test_algo_choices_change_a_stage_in_every_stack() -> None:
    groups = algorithm_groups(["site=any-reachable,clearance"], ["thesis", "clutter-aware"])
    assert [(g.approach, g.site) for g in groups] == [
        ("closest-point", "any-reachable"),
        ("closest-point", "clearance"),
        ("room", "any-reachable"),
        ("room", "clearance"),
    ]
    assert group_stacks(["site=any-reachable,clearance"], ["thesis", "clutter-aware"]) == [
        "thesis",
        "thesis",
        "clutter-aware",
        "clutter-aware",
    ]
    assert group_stacks([], []) == [""]


def test_bad_stacks_are_named_with_what_is_valid(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(InvalidChoiceError, match="clutter-aware"):
        load_stack("fastest")
    assert main(["run", "--stack", "fastest", "--trials", "1", "--out", str(tmp_path / "r")]) == 2
    assert "--stack" in capsys.readouterr().err
    monkeypatch.setenv(STACKS_DIR_ENV, str(tmp_path))
    (tmp_path / "typo.toml").write_text('[algorithms]\nstable_pos = "thesis"\n')
    with pytest.raises(StackError, match=r"typo\.toml.*the points are model_object"):
        load_stack("typo")
    (tmp_path / "unknown.toml").write_text('[algorithms]\nstable_pose = "magic"\n')
    with pytest.raises(StackError, match=r"unknown\.toml.*magic"):
        load_stack("unknown")
    (tmp_path / "extra.toml").write_text('planner = "x"\n')
    with pytest.raises(StackError, match="unknown keys"):
        load_stack("extra")


def test_stacks_run_and_compare_on_identical_trials(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    result = run_suite(RunOptions("stable-pose", out, trials=4, workers=2, stacks=("thesis", "best")))
    table = result.table
    assert sorted(set(table["stack"])) == ["best", "thesis"]
    assert set(table[table["stack"] == "best"]["algo_site"]) == {"clearance"}
    assert [g["stack"] for g in result.summary["groups"]] == ["thesis", "best"]
    argv = ["compare", "--suite", "stable-pose", "--trials", "4", "--workers", "2", "--stack", "thesis,best"]
    assert main([*argv, "--metric", "stable_pose", "--out", str(tmp_path / "cmp"), "-q"]) == 0
    text = capsys.readouterr().out
    assert "paired comparison of stable_pose" in text
    assert "thesis" in text
    assert "best" in text
    assert main([*argv, "--algo", "stable_pose=thesis,bbox", "--out", str(tmp_path / "bad")]) == 2


def test_nightly_suites_take_stacks(tmp_path: Path) -> None:
    config = tmp_path / "nightly.toml"
    config.write_text('[[suites]]\nname = "basic"\nstacks = ["thesis", "best"]\n')
    assert load_nightly(config).suites[0].stacks == ("thesis", "best")
    config.write_text('[[suites]]\nname = "basic"\nstacks = ["nope"]\n')
    with pytest.raises(Exception, match="nope"):
        load_nightly(config)
