"""Named stacks: a set of algorithm choices in a file, like a suite (``stacks/*.toml``).

A stack file has a ``description`` and an ``[algorithms]`` table of ``point = "name"`` (points
not named keep the thesis's default)::

    description = "thesis stages, clutter-aware approach (room) and sites (clearance)"
    [algorithms]
    approach = "room"
    site = "clearance"

``run --stack NAME[,NAME...]`` runs each stack on the same trials (``--algo`` on top changes a
point in every stack); ``compare --stack A,B`` compares whole stacks. ``thesis`` is the default
and is exactly the thesis's method.
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass
from pathlib import Path

from placebench.choices import InvalidChoiceError
from placebench.exceptions import PlacebenchError
from placebench.pipeline.algorithms import Algorithms

#: Environment variable naming another directory of stack files.
STACKS_DIR_ENV = "PLACEBENCH_STACKS_DIR"
#: The stack that is the thesis's method (the default).
THESIS = "thesis"


class StackError(PlacebenchError):
    """A stack file that cannot be read or holds a bad key or value."""


@dataclass(frozen=True)
class Stack:
    """A named set of algorithm choices.

    Attributes:
        name: The stack's name (its file's stem).
        description: What it is.
        choices: ``point=name`` choices, in the file's order.
    """

    name: str
    description: str
    choices: tuple[str, ...]

    def algorithms(self, extra: tuple[str, ...] = ()) -> Algorithms:
        """The stack's algorithms, with ``extra`` ``point=name`` choices on top."""
        return Algorithms().with_choices([*self.choices, *extra])


def stacks_dir() -> Path:
    """Directory of the stack files (``stacks/`` of the checkout, or ``$PLACEBENCH_STACKS_DIR``)."""
    env = os.environ.get(STACKS_DIR_ENV)
    return Path(env) if env else Path(__file__).resolve().parents[2] / "stacks"


def stack_names() -> list[str]:
    """Names of the stacks in :func:`stacks_dir`, sorted."""
    return sorted(p.stem for p in stacks_dir().glob("*.toml"))


def load_stack(name: str) -> Stack:
    """Reads a stack by name.

    Raises:
        InvalidChoiceError: If there is no such stack (listing the valid names).
        StackError: If its file is not TOML or holds an unknown key, point or plug-in name.
    """
    path = stacks_dir() / f"{name}.toml"
    if not path.is_file():
        raise InvalidChoiceError("--stack", name, stack_names())
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise StackError(f"{path}: cannot read the stack: {exc}") from None
    unknown = sorted(set(data) - {"description", "algorithms"})
    if unknown:
        raise StackError(f"{path}: unknown keys {unknown}; a stack has 'description' and [algorithms]")
    table = data.get("algorithms", {})
    points = list(Algorithms().as_dict())
    if not isinstance(table, dict) or any(
        k not in points or not isinstance(v, str) for k, v in table.items()
    ):
        raise StackError(
            f"{path}: [algorithms] maps plug-in points to names (strings); the points are {', '.join(points)}"
        )
    stack = Stack(name, str(data.get("description", "")), tuple(f"{k}={v}" for k, v in table.items()))
    try:
        stack.algorithms()
    except PlacebenchError as exc:
        raise StackError(f"{path}: {exc}") from None
    return stack
