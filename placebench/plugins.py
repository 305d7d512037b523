"""Registries of stage implementations: built-ins by name, entry points, or ``module:Class``.

Each plug-in point (``model_object``, ``stable_pose``, ...) has one :class:`Registry`, made with
its built-ins listed explicitly (``placebench.pipeline.catalog``: importing a plug-in's module
registers nothing). Third parties either expose their class in the entry-point group
``placebench.<stage>`` or are named as ``package.module:ClassName``.

A plug-in with optional dependencies lists their import names in a class attribute
``requires = ("ompl",)`` (and may say how to install them in ``install``): a run that chooses it
where they are missing is refused before its first trial (:meth:`Registry.check_requirements`).
A plug-in module that fails to import (a syntax error, an exception at import time) is a
:class:`PluginError` naming the module and the cause, never a traceback.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import importlib.util
import inspect
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

from placebench.exceptions import InvalidChoiceError, PlacebenchError

T = TypeVar("T")


class PluginError(PlacebenchError):
    """A named plug-in could not be loaded or is not of the stage's type."""


@dataclass(frozen=True)
class Entry(Generic[T]):
    """A registered implementation.

    Attributes:
        name: Name used with ``--algo stage=name``.
        cls: The implementation class.
        description: One line.
    """

    name: str
    cls: type[T]
    description: str


class Registry(Generic[T]):
    """Implementations of one plug-in point.

    Args:
        stage: The stage name (``model_object``, ``stable_pose``, ...).
        base: The abstract base class implementations must subclass.
        builtins: The built-in implementations, the thesis's first.

    Raises:
        PluginError: If a built-in is not a subclass of ``base`` or a name repeats.
    """

    def __init__(self, stage: str, base: type[T], builtins: Sequence[Entry[T]] = ()) -> None:
        self.stage = stage
        self.base = base
        self._entries: dict[str, Entry[T]] = {}
        for entry in builtins:
            if entry.name in self._entries:
                raise PluginError(f"{stage} built-in {entry.name!r} is listed twice")
            self._entries[entry.name] = Entry(
                entry.name, self._check(entry.name, entry.cls), entry.description
            )

    @property
    def group(self) -> str:
        """The entry-point group of this stage."""
        return f"placebench.{self.stage}"

    def builtin_names(self) -> list[str]:
        """The built-in names, in catalog order."""
        return list(self._entries)

    def entries(self) -> list[Entry[T]]:
        """Built-ins and entry-point plug-ins, built-ins first."""
        found = list(self._entries.values())
        for ep in importlib.metadata.entry_points(group=self.group):
            if ep.name not in self._entries:
                try:
                    cls = ep.load()
                except Exception as exc:  # a broken third-party package must not break listing
                    found.append(Entry(ep.name, self.base, f"(failed to load: {exc})"))
                    continue
                found.append(Entry(ep.name, cls, (cls.__doc__ or "").strip().splitlines()[0]))
        return found

    def names(self) -> list[str]:
        """Every available name."""
        return [e.name for e in self.entries()]

    def get(self, name: str) -> type[T]:
        """The implementation class for a name, an entry point or ``module:Class``.

        Raises:
            InvalidChoiceError: If the name is unknown (listing the valid names).
            PluginError: If ``module:Class`` cannot be imported or is not a subclass of the base.
        """
        if name in self._entries:
            return self._entries[name].cls
        if ":" in name:
            module, _, attr = name.partition(":")
            if not module or not attr:
                raise PluginError(f"{self.stage} plug-in {name!r} must be package.module:ClassName")
            loaded = _import(module, f"{self.stage} plug-in {name!r}")
            if not hasattr(loaded, attr):
                public = sorted(
                    n for n in vars(loaded) if isinstance(getattr(loaded, n), type) and n[0] != "_"
                )
                raise PluginError(
                    f"cannot load {self.stage} plug-in {name!r}: module {module!r} has no {attr!r}; "
                    f"its classes: {', '.join(public) or '(none)'}"
                )
            return self._check(name, getattr(loaded, attr))
        for ep in importlib.metadata.entry_points(group=self.group):
            if ep.name == name:
                try:
                    loaded_ep = ep.load()
                except Exception as exc:  # a broken third-party package
                    raise PluginError(
                        f"cannot load {self.stage} plug-in {name!r} (entry point {ep.value}): "
                        f"{type(exc).__name__}: {exc}"
                    ) from None
                return self._check(name, loaded_ep)
        raise InvalidChoiceError(
            f"{self.stage} algorithm", name, [*self.names(), "or package.module:ClassName"]
        )

    def create(self, name: str, **options: Any) -> T:
        """An instance of the named implementation, constructed with ``options``.

        Construction is strict: an option the implementation's constructor does not take is an
        error, never silently dropped (the trial's row would record a choice that was not used).

        Raises:
            PluginError: If the constructor does not take one of ``options``.
        """
        cls = self.get(name)
        if options:
            params = inspect.signature(cls).parameters
            takes_any = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values())
            extra = sorted(k for k in options if k not in params and not takes_any)
            if extra:
                accepted = [
                    k
                    for k in params
                    if k != "self" and params[k].kind is not inspect.Parameter.VAR_POSITIONAL
                ]
                raise PluginError(
                    f"{self.stage} plug-in {name!r} takes no {', '.join(extra)}; its options: "
                    + (", ".join(accepted) or "none")
                )
        return cls(**options)

    def check_requirements(self, name: str) -> None:
        """Checks the optional dependencies a plug-in lists in ``requires`` are installed.

        Raises:
            PluginError: Naming the plug-in, the missing modules and how to install them.
        """
        cls = self.get(name)
        missing = [m for m in getattr(cls, "requires", ()) if importlib.util.find_spec(m) is None]
        if missing:
            how = getattr(cls, "install", "") or f"pip install {' '.join(missing)}"
            raise PluginError(
                f"{self.stage} plug-in {name!r} needs {', '.join(repr(m) for m in missing)}, "
                f"which {'is' if len(missing) == 1 else 'are'} not installed: {how}"
            )

    def takes(self, name: str, option: str) -> bool:
        """Whether the named implementation's constructor takes ``option``."""
        params = inspect.signature(self.get(name)).parameters
        return option in params or any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values())

    def _check(self, name: str, cls: object) -> type[T]:
        if not (isinstance(cls, type) and issubclass(cls, self.base)):
            raise PluginError(f"{self.stage} plug-in {name!r} is not a subclass of {self.base.__name__}")
        return cls


def _import(module: str, what: str) -> Any:
    """Imports a plug-in's module; any failure is a :class:`PluginError` naming the cause."""
    try:
        return importlib.import_module(module)
    except SyntaxError as exc:
        raise PluginError(
            f"cannot load {what}: {exc.filename}, line {exc.lineno}: syntax error: {exc.msg}"
        ) from None
    except ImportError as exc:
        raise PluginError(f"cannot load {what}: {exc}") from None
    except Exception as exc:  # the module raised while it was imported
        raise PluginError(
            f"cannot load {what}: importing {module!r} raised {type(exc).__name__}: {exc}"
        ) from None
