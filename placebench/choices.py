"""Parsing user-given names (CLI flags, TOML values) into Enum members."""

from __future__ import annotations

from enum import Enum
from typing import TypeVar

from placebench.exceptions import InvalidChoiceError

E = TypeVar("E", bound=Enum)


def parse_choice(enum: type[E], value: str | E, kind: str) -> E:
    """The member of ``enum`` whose value is ``value`` (case and surrounding space ignored).

    Args:
        enum: An Enum whose values are strings.
        value: A member, or the name a user gave.
        kind: What is being chosen, for the error message ("side", "grasp mode", ...).

    Raises:
        InvalidChoiceError: Listing the valid values.
    """
    if isinstance(value, enum):
        return value
    key = str(value).strip().lower()
    for member in enum:
        if str(member.value) == key:
            return member
    raise InvalidChoiceError(kind, value, [m.value for m in enum])
