"""Suite files and overrides."""

from __future__ import annotations

from pathlib import Path

import pytest

from placebench.config import (
    ConfigError,
    NonSurfaceKind,
    SceneMode,
    SurfaceKind,
    load_suite,
    load_suite_file,
    suite_names,
)
from placebench.exceptions import InvalidChoiceError


def test_the_five_suites_load() -> None:
    names = suite_names()
    assert {"basic", "surfaces", "clutter", "stable-pose", "full"} <= set(names)
    for name in names:
        cfg = load_suite(name)
        assert cfg.name == name
        assert cfg.trials >= 1
    assert load_suite("stable-pose").mode is SceneMode.ROBOT_FREE
    surfaces = load_suite("surfaces").surfaces
    assert set(surfaces.kinds) == set(SurfaceKind)
    assert set(surfaces.non_surfaces) == set(NonSurfaceKind)
    assert load_suite("clutter").clutter.levels[0] == 0


def test_overrides() -> None:
    cfg = load_suite("basic", ["trials=7", "clutter.levels=[1, 3]", "surfaces.kinds=['cabinet']"])
    assert cfg.trials == 7
    assert cfg.clutter.levels == (1, 3)
    assert cfg.surfaces.kinds == (SurfaceKind.CABINET,)


def test_unknown_suite_lists_valid_suites() -> None:
    with pytest.raises(InvalidChoiceError, match="basic, clutter"):
        load_suite("kitchen")


@pytest.mark.parametrize(
    ("text", "overrides", "message"),
    [
        ("trials = 5\nwobble = 1\n", [], r"unknown key\(s\) \['wobble'\]; valid keys"),
        ("[surfaces]\nheight = 3\n", [], r"unknown key\(s\) \['height'\]; valid keys: kinds"),
        ("[surfaces]\nkinds = ['sofa']\n", [], "'sofa' is not valid; valid: table, shelf, cabinet, drum"),
        ("trials = 'many'\n", [], "expected an integer"),
        ("trials = 0\n", [], r"trials = 0 is out of range; valid: \[1, 10000000\]"),
        (
            "[surfaces]\ndistance = [3.0, 1.0]\n",
            [],
            r"surfaces.distance = \[3.0, 1.0\] is not valid; expected \[min, max\]",
        ),
        ("trials = [\n", [], "malformed TOML"),
        ("", ["trials"], "must be key=value"),
        ("", ["a.b.c=1"], "must be KEY or SECTION.KEY"),
        ("[robot]\ngrasp_mode = 'magnetic'\n", [], "valid: physical, assisted"),
    ],
)
def test_malformed_suites_are_named(tmp_path: Path, text: str, overrides: list[str], message: str) -> None:
    path = tmp_path / "mine.toml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=message):
        load_suite_file(path, overrides)
