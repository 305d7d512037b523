"""Plug-in registries: built-ins by name, module:Class, clear errors."""

from __future__ import annotations

import abc

import pytest

from placebench.exceptions import InvalidChoiceError
from placebench.perception.multiview import MultiviewModeller, ObjectModeller
from placebench.pipeline.catalog import MODEL_OBJECT
from placebench.plugins import Entry, PluginError, Registry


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
    class Mine(_Base):
        def run(self) -> int:
            return 1

    reg = Registry[_Base]("demo", _Base, [Entry("mine", Mine, "my implementation")])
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


def test_the_catalog_lists_every_built_in() -> None:
    """Every built-in is named in the catalog (nothing registers by import side effect)."""
    from placebench.pipeline.catalog import REGISTRIES

    assert {stage: reg.builtin_names() for stage, reg in REGISTRIES.items()} == {
        "model_object": ["multiview"],
        "stable_pose": [
            "thesis",
            "thesis-margin",
            "thesis-drop",
            "thesis-else-drop",
            "thesis-steady",
            "tipping",
            "quasi-static",
            "ransac-plane",
            "bbox",
            "oracle",
        ],
        "regrasp": ["none", "handover"],
        "find_surface": ["ransac", "ransac-freespace"],
        "approach": ["closest-point", "room"],
        "place": ["thesis"],
        "site": ["any-reachable", "clearance"],
        "planner": ["rrt-connect", "ompl-rrtconnect"],
        "recover": ["none", "pick-up"],
    }


def test_a_built_in_of_the_wrong_kind_is_refused() -> None:
    with pytest.raises(PluginError, match="not a subclass of _Base"):
        Registry[_Base]("demo", _Base, [Entry("bad", NotAStage, "")])  # type: ignore[arg-type]
    with pytest.raises(PluginError, match="listed twice"):
        Registry[_Base]("demo", _Base, [Entry("x", External, ""), Entry("x", External, "")])


class Configurable(_Base):
    """Takes one option."""

    def __init__(self, speed: float = 1.0) -> None:
        self.speed = speed

    def run(self) -> int:
        return int(self.speed)


def test_construction_is_strict() -> None:
    reg = Registry[_Base]("demo", _Base, [Entry("c", Configurable, "")])
    assert reg.create("c", speed=3.0).run() == 3
    assert reg.takes("c", "speed")
    assert not reg.takes("c", "site")
    with pytest.raises(PluginError, match=r"takes no site; its options: speed"):
        reg.create("c", site="clearance")


def test_a_sub_choice_the_placer_does_not_take_is_an_error() -> None:
    from placebench.pipeline.algorithms import NOT_USED, Algorithms
    from placebench.placing.placer import Placer

    class Minimal(Placer):
        def run(self, *args, **kwargs):  # type: ignore[no-untyped-def]
            raise NotImplementedError

    import sys
    import types

    module = types.ModuleType("_siteless_placer")
    module.Minimal = Minimal  # type: ignore[attr-defined]
    sys.modules["_siteless_placer"] = module
    try:
        algos = Algorithms(place="_siteless_placer:Minimal")
        assert algos.validate() is algos  # the defaults are fine: they are simply not used
        assert algos.recorded()["site"] == NOT_USED
        assert algos.recorded()["planner"] == NOT_USED
        assert Algorithms().recorded()["site"] == "any-reachable"
        with pytest.raises(PluginError, match=r"--algo site=clearance has no effect"):
            algos.with_choices(["site=clearance"])
    finally:
        del sys.modules["_siteless_placer"]
