"""Error messages name the problem and the valid choices."""

from __future__ import annotations

import pytest

from placebench.exceptions import InvalidChoiceError, PlacebenchError
from placebench.robot.grasp import GraspMode
from placebench.robot.names import Side


def test_invalid_side_lists_valid_sides() -> None:
    with pytest.raises(InvalidChoiceError, match=r"Unknown side 'middle'\. Valid choices: left, right"):
        Side.parse("middle")
    assert Side.parse("r") is Side.RIGHT
    assert Side.parse("LEFT") is Side.LEFT
    assert Side.RIGHT.other is Side.LEFT


def test_invalid_grasp_mode_lists_valid_modes() -> None:
    with pytest.raises(InvalidChoiceError, match="physical, assisted"):
        GraspMode.parse("magnetic")
    assert GraspMode.parse("Assisted") is GraspMode.ASSISTED


def test_hierarchy() -> None:
    err = InvalidChoiceError("suite", "x", ["basic"])
    assert isinstance(err, PlacebenchError)
    assert isinstance(err, ValueError)
