"""Suites, overrides and command-line numbers: refused before the first trial, culprit named."""

from __future__ import annotations

from pathlib import Path

import pytest

from placebench.config import SurfaceKind, load_suite
from tests.faults.helpers import cli, refused

#: ``--set`` overrides of the basic suite and what the refusal must say.
OVERRIDES = {
    "table 5 m wide": (
        "surfaces.table_size=[5,5]",
        r"with --set surfaces\.table_size=\[5,5\]: surfaces\.table_size",
    ),
    "table 50-60 m wide": (
        "surfaces.table_size=[50,60]",
        r"surfaces\.table_size = \[50\.0, 60\.0\] is not valid",
    ),
    "table 117 m away": ("surfaces.distance=[2.7,117]", r"surfaces\.distance .*both in \[0\.5, 4\] m"),
    "table inside the robot": (
        "surfaces.distance=[0.5,0.6]",
        r"\(1 pieces\) do not fit within surfaces\.distance",
    ),
    "40 tables": ("surfaces.count=[40,40]", r"surfaces\.count = \[40, 40\] is not valid.*\[0, 8\]"),
    "2 tables in a narrow arc": ("surfaces.count=[2,2]", r"\(2 pieces\) do not fit.*as few as 1 fitted"),
    "clutter level 500": (
        "clutter.levels=[500]",
        r"a clutter\.levels entry = 500 is out of range; valid: \[0, 30\]",
    ),
    "no clutter levels": ("clutter.levels=[]", r"clutter\.levels must be a non-empty list"),
    "negative clutter": ("clutter.levels=[-1]", r"clutter\.levels entry = -1 is out of range"),
    "probability 1.5": (
        "surfaces.none_probability=1.5",
        r"surfaces\.none_probability = 1\.5 is out of range",
    ),
    "bearing beyond a turn": ("surfaces.bearing=[-4,4]", r"surfaces\.bearing = \[-4\.0, 4\.0\] is not valid"),
    "min above max": (
        "surfaces.table_height=[0.8,0.7]",
        r"table_height = \[0\.8, 0\.7\] is not valid.*min <= max",
    ),
    "table at ankle height": ("surfaces.table_height=[0.1,0.2]", r"table_height .*both in \[0\.3, 1\.1\] m"),
    "one-number range": ("surfaces.distance=[1.2]", r"surfaces\.distance must be two numbers"),
    "unknown surface kind": (
        "surfaces.kinds=['sofa']",
        r"'sofa' is not valid; valid: table, shelf, cabinet, drum",
    ),
    "non-surface count, no kinds": ("surfaces.non_surface_count=[1,1]", r"surfaces\.non_surfaces is empty"),
    "tiny objects": ("objects.scale=[0.01,0.01]", r"objects\.scale = \[0\.01, 0\.01\] is not valid"),
    "named without names": ("objects.set=named", r"objects\.set = 'named' needs objects\.names"),
    "names without named": ("objects.names=['mug']", r"objects\.names is set but objects\.set = 'simple'"),
    "unknown object name": (
        "objects.set=named objects.names=['unicorn']",
        r"Unknown object 'unicorn'\. Valid",
    ),
    "clutter from a directory": ("clutter.set=directory", r"clutter\.set = 'directory' is not valid"),
    "no sides": ("robot.sides=[]", r"robot\.sides must be a non-empty subset"),
    "a third arm": ("robot.sides=['up']", r"'up' is not valid; valid: left, right"),
    "magnetic grasp": ("robot.grasp_mode=magnetic", r"'magnetic' is not valid; valid: physical, assisted"),
    "flying mode": ("mode=flying", r"'flying' is not valid; valid: robot, robot_free"),
    "trials as a word": ("trials=ten", r"trials: expected an integer, got 'ten'"),
    "negative seed": ("seed=-1", r"seed = -1 is out of range"),
    "unknown key": ("wobble=1", r"unknown key\(s\) \['wobble'\]"),
    "unknown section key": ("surfaces.height=3", r"unknown key\(s\) \['height'\]; valid keys: kinds"),
    "section as a value": ("robot=1", r"\[robot\] must be a table"),
    "not key=value": ("trials", r"override 'trials' must be key=value"),
    "three-level key": ("a.b.c=1", r"must be KEY or SECTION\.KEY"),
    "broken TOML list": ('surfaces.kinds=["table"', r"not valid TOML; quote the whole argument"),
    "a number as text": ("surfaces.none_probability='high'", r"expected a number, got 'high'"),
}

#: Command-line arguments of ``run`` and what the usage error must say.
ARGUMENTS = {
    "--trials 0": (["--trials", "0"], r"argument --trials: '0' is out of range; expected an integer in \[1,"),
    "--trials abc": (["--trials", "abc"], r"argument --trials: 'abc' is not an integer"),
    "--seed -1": (["--seed", "-1"], r"argument --seed: '-1' is out of range"),
    "--workers 0": (["--workers", "0"], r"argument --workers: '0' is out of range"),
    "--workers two": (["--workers", "two"], r"argument --workers: 'two' is not an integer"),
    "--time-limit nan": (
        ["--time-limit", "nan"],
        r"argument --time-limit: 'nan' is out of range; expected a finite",
    ),
    "--time-limit inf": (["--time-limit", "inf"], r"argument --time-limit: 'inf' is out of range"),
    "--time-limit -5": (["--time-limit", "-5"], r"argument --time-limit: '-5' is out of range"),
    "--time-limit 0": (
        ["--time-limit", "0"],
        r"argument --time-limit: '0' is out of range; .*\(0, 86400\] s",
    ),
    "--memory-limit -1": (["--memory-limit", "-1"], r"argument --memory-limit: '-1' is out of range"),
    "--memory-limit nan": (["--memory-limit", "nan"], r"argument --memory-limit: 'nan' is out of range"),
    "--images some": (
        ["--images", "some"],
        r"Unknown --images value 'some'\. Valid choices: none, failures, all",
    ),
    "--executor spark": (["--executor", "spark"], r"Unknown executor 'spark'\. Valid choices: local, ray"),
    "--address without ray": (["--address", "auto"], r"--address is for --executor ray"),
    "unknown stage": (
        ["--algo", "nonsense=thesis"],
        r"Unknown stage 'nonsense'\. Valid choices: model_object",
    ),
    "unknown algorithm": (["--algo", "stable_pose=nonsense"], r"Valid choices: thesis, thesis-margin"),
    "algo without =": (["--algo", "stable_pose"], r"--algo 'stable_pose' must be stage=name"),
    "unknown suite": (["--suite", "kitchen"], r"Unknown suite 'kitchen'\. Valid choices: basic, clutter"),
    "suite as a path": (["--suite", "../../x"], r"--suite takes a suite name from .* use --suite-file PATH"),
    "suite as an absolute path": (["--suite", "/etc/hostname"], r"--suite takes a suite name"),
    "suite with .toml": (["--suite", "basic.toml"], r"--suite takes a suite name"),
    "suite and suite file": (["--suite", "basic", "--suite-file", "x.toml"], r"not allowed with argument"),
    "missing suite file": (["--suite-file", "no/such.toml"], r"no/such\.toml: no such suite file"),
}


@pytest.mark.parametrize("case", list(OVERRIDES))
def test_a_bad_override_is_named_before_any_trial(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    overrides, match = OVERRIDES[case]
    sets = [word for item in overrides.split(" ") for word in ("--set", item)]
    out = tmp_path / "out"
    argv = ["run", "--suite", "basic", *sets, "--trials", "1", "--out", str(out), "-q"]
    refused(capsys, out, *argv, match=match)


@pytest.mark.parametrize("case", list(ARGUMENTS))
def test_a_bad_argument_is_named_before_any_trial(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv, match = ARGUMENTS[case]
    out = tmp_path / "out"
    trials = [] if "--trials" in argv else ["--trials", "1"]
    refused(capsys, out, "run", *argv, *trials, "--out", str(out), "-q", match=match)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("trials = [\n", r"mine\.toml: malformed TOML"),
        ("[surfaces]\ntable_size = [5, 5]\n", r"mine\.toml: surfaces\.table_size = \[5\.0, 5\.0\]"),
        ("[objects]\nset = 'everything'\n", r"mine\.toml: \[objects\]\.set: 'everything' is not valid"),
        ("\xff\xfe", r"mine\.toml: (cannot read the suite file|malformed TOML)"),
    ],
)
def test_a_bad_suite_file_is_named(
    text: str, match: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "mine.toml"
    path.write_bytes(text.encode("latin-1"))
    out = tmp_path / "out"
    refused(
        capsys, out, "run", "--suite-file", str(path), "--trials", "1", "--out", str(out), "-q", match=match
    )


def test_a_broken_file_in_tasks_is_named_when_listing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "good.toml").write_text("trials = 3\n")
    (tmp_path / "bad.toml").write_text("trials = 'three'\n")
    monkeypatch.setenv("PLACEBENCH_TASKS_DIR", str(tmp_path))
    ran = cli(capsys, "list", "suites")
    assert ran.code == 2
    assert "bad.toml: trials: expected an integer, got 'three'" in ran.err


def test_a_shell_stripped_list_of_words_is_read_as_meant() -> None:
    """``--set surfaces.kinds=['cabinet']`` unquoted reaches placebench as ``[cabinet]``."""
    cfg = load_suite("surfaces", ["surfaces.kinds=[cabinet, table]"])
    assert cfg.surfaces.kinds == (SurfaceKind.CABINET, SurfaceKind.TABLE)


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (
            ["demo", "--x", "1e9"],
            r"argument --x: '1e9' is out of range; expected a finite number in \[-5, 5\] m",
        ),
        (["demo", "--yaw", "nan"], r"argument --yaw: 'nan' is out of range"),
        (["scene", "--suite", "basic", "--trial", "-1", "--out", "x.xml"], r"argument --trial: '-1' is out"),
        (
            ["scene", "--suite", "basic", "--trial", "0", "--out", "x.xml", "--set", "clutter.levels=[99]"],
            r"= 99",
        ),
        (
            ["stable-pose", "--out", "x", "--conditions", "blurry"],
            r"Unknown input condition 'blurry'\. Valid",
        ),
        (["stable-pose", "--out", "x", "--algo", "psychic"], r"Unknown stable_pose algorithm 'psychic'"),
        (["stable-pose", "--out", "x", "--objects", "unicorn"], r"Unknown object 'unicorn'\. Valid choices"),
        (["compare", "--algo", "stable_pose=thesis"], r"compare needs exactly one --algo STAGE=A,B"),
        (
            ["compare", "--algo", "stable_pose=thesis,bbox", "--metric", "speed"],
            r"Unknown --metric 'speed'\. Valid",
        ),
        (["compare", "--algo", "stable_pose=thesis,bbox", "--by", "colour"], r"Unknown --by column 'colour'"),
    ],
)
def test_other_commands_refuse_bad_values(
    argv: list[str],
    match: str,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(tmp_path)
    refused(capsys, tmp_path / "x", *argv, match=match)
    assert not (tmp_path / "results").exists()


def test_a_forced_render_backend_without_opengl_is_refused_before_any_trial(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from placebench.robot import depth_render

    monkeypatch.setattr(depth_render, "_GL_AVAILABLE", False)
    out = tmp_path / "out"
    argv = ["run", "--set", "sensors.depth=render", "--trials", "1", "--out", str(out), "-q"]
    refused(capsys, out, *argv, match=r"sensors\.depth = 'render' needs an OpenGL context")
    refused(
        capsys,
        out,
        "run",
        "--set",
        "sensors.depth=lidar",
        "--out",
        str(out),
        "-q",
        match=r"'lidar' is not valid; valid: auto, render, raycast",
    )
