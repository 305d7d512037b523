"""Plug-in registries: built-ins by name, module:Class, clear errors."""

from __future__ import annotations

import abc

import pytest

from placebench.exceptions import InvalidChoiceError
from placebench.perception.multiview import MODEL_OBJECT, MultiviewModeller, ObjectModeller
from placebench.pipeline.registry import PluginError, Registry


class _Base(abc.ABC):
    @abc.abstractmethod
    def run(self) -> int: ...


class External(_Base):
    """An external implementation."""

    def run(self) -> int:
        return 7


class NotAStage:
    pass


def test_built_in_and_module_class_lookup() -> None:
    reg = Registry[_Base]("demo", _Base)

    @reg.register("mine", "my implementation")
    class Mine(_Base):
        def run(self) -> int:
            return 1

    assert reg.get("mine") is Mine
    assert reg.create("mine").run() == 1
    assert reg.get(f"{__name__}:External") is External
    assert [e.name for e in reg.entries()] == ["mine"]
    assert reg.group == "placebench.demo"


def test_errors_name_the_problem() -> None:
    reg = Registry[_Base]("demo", _Base)
    with pytest.raises(InvalidChoiceError, match="Unknown demo algorithm 'nope'"):
        reg.get("nope")
    with pytest.raises(PluginError, match="cannot load"):
        reg.get("no.such.module:Thing")
    with pytest.raises(PluginError, match="not a subclass of _Base"):
        reg.get(f"{__name__}:NotAStage")


def test_model_object_has_the_thesis_multiview() -> None:
    assert MODEL_OBJECT.get("multiview") is MultiviewModeller
    assert issubclass(MultiviewModeller, ObjectModeller)
    assert "multiview" in MODEL_OBJECT.names()
