"""Object definition files."""

from __future__ import annotations

from pathlib import Path

import pytest

from placebench.exceptions import InvalidChoiceError
from placebench.scene.object_definition import (
    ObjectClass,
    ObjectDefinitionError,
    load_definition,
    named_object,
    named_objects,
)


def test_named_set_has_enough_simple_and_complex_kinds() -> None:
    library = named_objects()
    simple = [d for d in library.values() if d.object_class is ObjectClass.SIMPLE]
    complex_ = [d for d in library.values() if d.object_class is ObjectClass.COMPLEX]
    assert len(simple) >= 10
    assert len(complex_) >= 12
    assert all(d.generator in ("box", "cylinder") for d in simple)
    assert {d.generator for d in complex_} >= {"mug", "banana", "power_drill", "hammer"}


def test_unknown_object_lists_valid_names() -> None:
    with pytest.raises(InvalidChoiceError, match="wood_cube"):
        named_object("teapot")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('name = "x"\ngenerator = "box"\ncolour = "red"\n', "unknown key"),
        ('name = "x"\ngenerator = "box"\nclass = "medium"\n', "simple, complex"),
        ('name = "x"\n', "exactly one of 'generator' or 'mesh'"),
        ('name = "x"\ngenerator = "box"\ndensity = -3\n', "density must be > 0"),
        ('name = "x"\ngenerator = "box"\n[params]\nq = 1\n', "no parameter 'q'"),
        ('name = "x"\ngenerator = "box\n', "malformed TOML"),
        ('name = "x y"\ngenerator = "box"\n', "identifier"),
    ],
)
def test_malformed_definitions_are_named(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ObjectDefinitionError, match=message) as exc:
        load_definition(path)
    assert "bad.toml" in str(exc.value)
